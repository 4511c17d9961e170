// The level-set module (libmedial_level_set.so): LevelSetBackend over OpenVDB.
//
// Union of balls: the band ball_union_band computed (leaves and inside blocks) becomes the
// grid's leaves and tiles. ParticlesToLevelSet, which writes the same values but visits every
// voxel of every ball's cube, is kept as that code's test oracle. Volume: tools::levelSetVolume integrates
// delta(phi) x . grad(phi) over the band (divergence theorem), so it is accurate to O(h^2) for
// smooth boundaries without ever filling the interior. Contour: tools::volumeToMesh (dual
// contouring, one vertex per surface voxel) at isovalue 0.
//
// Only this file includes OpenVDB; see level_set.h for why it is a separate module.
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "reconstruct/level_set.h"

// OpenVDB is found as a system include (an imported target), so its own warnings stay out.
#include <openvdb/openvdb.h>
#include <openvdb/tools/Composite.h>
#include <openvdb/tools/LevelSetMeasure.h>
#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tools/ParticlesToLevelSet.h>
#include <openvdb/tools/Prune.h>
#include <openvdb/tools/VolumeToMesh.h>

namespace medial::detail {
namespace {

// The particle-list interface ParticlesToLevelSet expects.
class BallList {
 public:
  using PosType = openvdb::Vec3R;
  explicit BallList(const std::vector<Sphere>& balls) : balls_(balls) {}
  size_t size() const { return balls_.size(); }
  void getPos(size_t n, openvdb::Vec3R& xyz) const {
    const Vec3& c = balls_[n].center;
    xyz = openvdb::Vec3R(c.x, c.y, c.z);
  }
  void getPosRad(size_t n, openvdb::Vec3R& xyz, openvdb::Real& radius) const {
    getPos(n, xyz);
    radius = balls_[n].radius;
  }

 private:
  const std::vector<Sphere>& balls_;
};

openvdb::FloatGrid::Ptr empty_level_set(double voxel_size, double half_width_voxels) {
  openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(static_cast<float>(half_width_voxels * voxel_size));
  grid->setTransform(openvdb::math::Transform::createLinearTransform(voxel_size));
  grid->setGridClass(openvdb::GRID_LEVEL_SET);
  return grid;
}

class OpenVdbGrid final : public LevelSetGrid {
 public:
  explicit OpenVdbGrid(openvdb::FloatGrid::Ptr grid) : grid_(std::move(grid)) {}

  int64_t active_voxels() const override { return static_cast<int64_t>(grid_->activeVoxelCount()); }

  double volume() const override {
    if (grid_->activeVoxelCount() == 0) return 0.0;
    return static_cast<double>(openvdb::tools::levelSetVolume(*grid_, /*useWorldSpace=*/true));
  }

  std::unique_ptr<LevelSetGrid> intersection(const LevelSetGrid& other) const override {
    // The Copy variant leaves both inputs untouched (csgIntersection steals from its second
    // argument and rewrites the first).
    const auto& b = static_cast<const OpenVdbGrid&>(other);
    return std::make_unique<OpenVdbGrid>(openvdb::tools::csgIntersectionCopy(*grid_, *b.grid_));
  }

  Contour contour() const override {
    Contour c;
    if (grid_->activeVoxelCount() == 0) return c;
    std::vector<openvdb::Vec3s> points;
    std::vector<openvdb::Vec3I> triangles;
    std::vector<openvdb::Vec4I> quads;
    openvdb::tools::volumeToMesh(*grid_, points, triangles, quads, /*isovalue=*/0.0, /*adaptivity=*/0.0);
    c.points.reserve(points.size());
    for (const openvdb::Vec3s& p : points) c.points.push_back({p[0], p[1], p[2]});
    c.triangles.reserve(triangles.size());
    for (const openvdb::Vec3I& t : triangles) c.triangles.push_back({t[0], t[1], t[2]});
    c.quads.reserve(quads.size());
    for (const openvdb::Vec4I& q : quads) c.quads.push_back({q[0], q[1], q[2], q[3]});
    return c;
  }

  std::string difference(const LevelSetGrid& other) const override {
    const openvdb::FloatTree& a = grid_->tree();
    const openvdb::FloatTree& b = static_cast<const OpenVdbGrid&>(other).grid_->tree();
    if (!a.hasSameTopology(b)) {
      return "topology: " + std::to_string(a.leafCount()) + " leaves, " + std::to_string(a.activeVoxelCount()) +
             " active voxels, " + std::to_string(a.activeTileCount()) + " active tiles vs " +
             std::to_string(b.leafCount()) + ", " + std::to_string(b.activeVoxelCount()) + ", " +
             std::to_string(b.activeTileCount());
    }
    openvdb::tree::ValueAccessor<const openvdb::FloatTree> other_values(b);
    std::string first;
    int64_t differ = 0;
    for (auto it = a.cbeginValueAll(); it; ++it) {
      const openvdb::Coord c = it.getCoord();
      const float v = other_values.getValue(c);
      if (v == *it && other_values.isValueOn(c) == it.isValueOn()) continue;
      if (differ++ == 0) {
        first = "at (" + std::to_string(c.x()) + ", " + std::to_string(c.y()) + ", " + std::to_string(c.z()) +
                "), depth " + std::to_string(it.getDepth()) + ": " + std::to_string(*it) +
                (it.isValueOn() ? " on" : " off") + " vs " + std::to_string(v) +
                (other_values.isValueOn(c) ? " on" : " off");
      }
    }
    return differ == 0 ? std::string() : std::to_string(differ) + " values differ, first " + first;
  }

 private:
  openvdb::FloatGrid::Ptr grid_;
};

class OpenVdbBackend final : public LevelSetBackend {
 public:
  OpenVdbBackend() { openvdb::initialize(); }

  std::unique_ptr<LevelSetGrid> union_of_balls(const BallUnionBand& band, double voxel_size,
                                               double half_width_voxels) const override {
    openvdb::FloatGrid::Ptr grid = empty_level_set(voxel_size, half_width_voxels);
    openvdb::FloatTree& tree = grid->tree();
    const float background = grid->background();
    using Leaf = openvdb::FloatTree::LeafNodeType;
    static_assert(Leaf::SIZE == 512, "ball_union_band writes leaves of 8^3 voxels");
    for (const BandLeaf& from : band.leaves) {
      auto* leaf = new Leaf(openvdb::Coord(from.origin[0], from.origin[1], from.origin[2]), background, false);
      for (openvdb::Index k = 0; k < Leaf::SIZE; ++k) {
        leaf->setValueOnly(k, from.value[k]);
        if ((from.active[k >> 6] >> (k & 63)) & 1u) leaf->setValueOn(k);
      }
      tree.addLeaf(leaf);  // the tree owns it
    }
    for (const InsideCube& cube : band.inside) {
      // Level 1 holds tiles of 8^3 voxels, level 2 tiles of 128^3 (Tree4<float, 5, 4, 3>).
      const int32_t step = cube.edge >= 128 ? 128 : 8;
      const openvdb::Index level = cube.edge >= 128 ? 2 : 1;
      for (int32_t x = 0; x < cube.edge; x += step) {
        for (int32_t y = 0; y < cube.edge; y += step) {
          for (int32_t z = 0; z < cube.edge; z += step) {
            const openvdb::Coord c(cube.origin[0] + x, cube.origin[1] + y, cube.origin[2] + z);
            tree.addTile(level, c, -background, /*active=*/false);
          }
        }
      }
    }
    openvdb::tools::pruneLevelSet(tree);
    return std::make_unique<OpenVdbGrid>(std::move(grid));
  }

  std::unique_ptr<LevelSetGrid> particles_union_of_balls(const std::vector<Sphere>& balls, double voxel_size,
                                                         double half_width_voxels,
                                                         int64_t& dropped) const override {
    openvdb::FloatGrid::Ptr grid = empty_level_set(voxel_size, half_width_voxels);
    dropped = 0;
    if (!balls.empty()) {
      openvdb::tools::ParticlesToLevelSet<openvdb::FloatGrid> raster(*grid);
      raster.setRmin(0.0);
      // The default Rmax of 100 voxels would silently drop large medial balls.
      raster.setRmax(std::numeric_limits<openvdb::Real>::max());
      raster.rasterizeSpheres(BallList(balls));
      raster.finalize(/*prune=*/false);
      dropped = static_cast<int64_t>(raster.getMinCount()) + static_cast<int64_t>(raster.getMaxCount());
      // Interior voxels are written one by one; collapse them into tiles.
      openvdb::tools::pruneLevelSet(grid->tree());
    }
    return std::make_unique<OpenVdbGrid>(std::move(grid));
  }

  std::unique_ptr<LevelSetGrid> solid(const TriangleMesh& mesh, double voxel_size,
                                      double half_width_voxels) const override {
    std::vector<openvdb::Vec3s> points;
    points.reserve(mesh.vertices.size());
    for (const Vec3& v : mesh.vertices) {
      points.emplace_back(static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z));
    }
    std::vector<openvdb::Vec3I> triangles;
    triangles.reserve(mesh.triangles.size());
    for (const auto& t : mesh.triangles) {
      triangles.emplace_back(static_cast<openvdb::Index32>(t[0]), static_cast<openvdb::Index32>(t[1]),
                             static_cast<openvdb::Index32>(t[2]));
    }
    openvdb::FloatGrid::Ptr grid = openvdb::tools::meshToLevelSet<openvdb::FloatGrid>(
        *openvdb::math::Transform::createLinearTransform(voxel_size), points, triangles,
        static_cast<float>(half_width_voxels));
    grid->setGridClass(openvdb::GRID_LEVEL_SET);
    return std::make_unique<OpenVdbGrid>(std::move(grid));
  }
};

}  // namespace
}  // namespace medial::detail

extern "C" const medial::detail::LevelSetBackend* medial_level_set_backend(int abi) {
  if (abi != medial::detail::kLevelSetAbi) return nullptr;
  static const medial::detail::OpenVdbBackend backend;
  return &backend;
}
