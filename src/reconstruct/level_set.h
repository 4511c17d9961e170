// Narrow-band level sets for the union of spheres, behind a module boundary.
//
// Why a module: OpenVDB is built with eager binding, and its 68,876 symbol relocations cost
// every process that links it about 66 ms at start (measured: an empty program linked with
// Embree, TBB and Assimp starts in 17 ms, 83 ms with OpenVDB too). Only the union of spheres
// needs it, so its calls live in libmedial_level_set.so, which level_set_backend() loads on
// first use; `medial points` and `medial curvature` never load OpenVDB.
//
// The interface is this header only: the module is built with the library from the same
// sources and checks kLevelSetAbi, so plain C++ types may cross (std::vector, unique_ptr,
// exceptions derived from std::exception). Every policy (validation, radius filter, the
// quad split, orientation) stays in sphere_union.cpp; the module only wraps OpenVDB calls.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "medial/mesh/triangle_mesh.h"
#include "medial/reconstruct/sphere_union.h"
#include "reconstruct/ball_union_band.h"

namespace medial::detail {

// Raised with every change to the classes below.
constexpr int kLevelSetAbi = 3;

// A narrow-band signed distance grid in model units, negative inside.
class LevelSetGrid {
 public:
  virtual ~LevelSetGrid() = default;
  virtual int64_t active_voxels() const = 0;
  // Volume of the interior (tools::levelSetVolume, world space); 0 for a grid without
  // active voxels, where OpenVDB would throw.
  virtual double volume() const = 0;
  // CSG intersection of this and `other` (same transform), leaving both untouched.
  virtual std::unique_ptr<LevelSetGrid> intersection(const LevelSetGrid& other) const = 0;
  // The zero level set by dual contouring at adaptivity 0, in the tree's leaf order (which
  // depends on the grid only, not on the thread schedule). Quads are left unsplit.
  struct Contour {
    std::vector<std::array<float, 3>> points;
    std::vector<std::array<uint32_t, 3>> triangles;
    std::vector<std::array<uint32_t, 4>> quads;
  };
  virtual Contour contour() const = 0;
  // Empty when `other` has this grid's topology, values and active states; else the first
  // difference and how many voxels or tiles differ (for tests).
  virtual std::string difference(const LevelSetGrid& other) const = 0;
};

class LevelSetBackend {
 public:
  virtual ~LevelSetBackend() = default;
  // The grid of a union's band (ball_union_band): its leaves, its inside blocks as tiles of
  // -background, outside +background; pruned as pruneLevelSet leaves a level set.
  virtual std::unique_ptr<LevelSetGrid> union_of_balls(const BallUnionBand& band, double voxel_size,
                                                       double half_width_voxels) const = 0;
  // The same union by OpenVDB's ParticlesToLevelSet (radius limits off), pruned: the test
  // oracle of ball_union_band. `dropped` counts the balls it skipped all the same.
  virtual std::unique_ptr<LevelSetGrid> particles_union_of_balls(const std::vector<Sphere>& balls,
                                                                 double voxel_size, double half_width_voxels,
                                                                 int64_t& dropped) const = 0;
  // The solid bounded by a closed mesh (tools::meshToLevelSet, float coordinates).
  virtual std::unique_ptr<LevelSetGrid> solid(const TriangleMesh& mesh, double voxel_size,
                                              double half_width_voxels) const = 0;
};

// The module's one exported symbol: its backend, or null when `abi` is not the module's.
using LevelSetEntry = const LevelSetBackend* (*)(int abi);
inline constexpr const char* kLevelSetEntryName = "medial_level_set_backend";
inline constexpr const char* kLevelSetModuleName = "libmedial_level_set.so";

// Loads the module once per process and returns its backend. Looks in $MEDIAL_LEVEL_SET_MODULE
// (a path) when set, else beside the library's own file (build tree and install alike), else
// the loader's search path. Throws std::runtime_error naming each place tried and why.
// Thread-safe.
const LevelSetBackend& level_set_backend();

}  // namespace medial::detail
