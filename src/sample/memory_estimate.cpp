// The memory model: a fixed process size, a cost per triangle, and costs per flagged finest
// voxel and per medial point, with the two counts predicted from the mesh.
//
// What find_medial_points() keeps grows with two counts (docs/performance.md):
// - flagged finest voxels F (the octree's tasks, the block level's feet, each flagged voxel's
//   centre foot and flags, the sort orders; about 230 bytes each at the peak). They lie in a
//   shell along the surface and in bands around the medial sheets, so F grows like an area
//   over h^2, not like the interior's volume / h^3 (the interior is only counted). We take
//   F = a0 P / h^2 s, with P = sum over triangles of area x (|n_x| + |n_y| + |n_z|), the
//   number of finest voxels the surface crosses per h^-2 (up to the shell's thickness in
//   voxels). Measured F / (P / h^2) on the shared meshes: 1.6 (dragon at 128) to 4.7 (venus
//   at 128); a thickness term (volume / area) and a resolution exponent were tried and fit
//   no better over 128-256.
// - medial points N (MedialPoints' arrays, the sampler's hits before the per-voxel choice,
//   the fill's merged copy, the sheets; about 750 bytes each). N ~ p0 A / h^2: measured
//   0.37 (spot) to 1.0 (fandisk) x A / h^2 on the shared meshes. s = (128 h / L)^0.25: the
//   per-item share of the peak falls slowly with the resolution (below).
// a0, p0 and the exponent minimise the largest ratio estimate / peak (or its inverse) over
// bunny, armadillo, dragon, fandisk, max_planck_head and spot at 128, 256 and 512 and venus
// at 128, two threads (1.36); bench/memory_estimate.py re-measures them (docs/performance.md).
#include "medial/sample/memory_estimate.h"

#include <sys/resource.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <cmath>
#include <string>

#include "medial/errors.h"
#include "medial/grid/voxel_grid.h"

namespace medial {

namespace {

// The process before any grid work: libraries, TBB's threads, the allocator's arenas
// (refitted with the per-flagged bytes below when the lattice sampler stopped filling the
// octree's result, and with the per-triangle bytes when the lanes were kept once:
// docs/performance.md, "Memory estimate").
constexpr double kFixedBytes = 24.0e6;
// Per triangle: the mesh, the BVH, the triangle lanes and the prepared tables (with their
// vertex share).
constexpr double kBytesPerTriangle = 330.0;
// Flagged finest voxels: F = a0 P / h^2.
constexpr double kFlaggedPerProjectedArea = 4.25;
// The sphere sampler keeps every searched voxel's sphere state (and the octree's finest
// tasks) where the lattice sampler keeps blocks.
constexpr double kBytesPerFlaggedLattice = 215.0;
constexpr double kBytesPerFlaggedSphere = 230.0;
// Medial points: N = p0 A / h^2 (theta_0 / min_object_angle)^k, theta_0 = 0.3 the default:
// the curvature command's 0.2 keeps 1.0-1.9 times as many points (1.4 on average: k = 0.83).
constexpr double kPointsPerArea = 0.45;
// The voxels' and points' share of the peak grows like (L / h)^(2 - e), not (L / h)^2: from
// 256 to 512 the shared meshes' peaks grew 2.6-2.9x, not 4x (batches and sort orders that
// are transient, and the allocator's slack, weigh less). Both counts are scaled by
// (128 h / L)^e, 1 at resolution 128.
constexpr double kResolutionExponent = 0.25;
constexpr double kPointsReferenceAngle = 0.3;
constexpr double kPointsAngleExponent = 0.83;
constexpr double kPointsSmallestAngle = 0.05;  // below it the count is taken as at 0.05
constexpr double kBytesPerPoint = 750.0;
// Spheres: the OpenVDB module once loaded, then two narrow-band level sets (the union and
// the solid) and the union's boundary mesh, per unit of surface area over the union voxel
// squared (measured 11-34 MB over `points` at 128 on spot, bunny, fandisk and dragon).
constexpr double kUnionFixedBytes = 12.0e6;
constexpr double kUnionBytesPerAreaVoxel = 2000.0;
// Curvature: both sides' shape operators, the spoke jets and the map to the mesh, per point
// (80-520 bytes measured).
constexpr double kCurvatureBytesPerPoint = 300.0;

struct MeshMeasures {
  double area = 0.0;       // A, model units^2
  double projected = 0.0;  // P = sum area (|n_x| + |n_y| + |n_z|), model units^2
  BoundingBox box;
};

MeshMeasures measure(const TriangleMesh& mesh) {
  MeshMeasures m;
  for (const auto& t : mesh.triangles) {
    const Vec3& a = mesh.vertices[static_cast<size_t>(t[0])];
    const Vec3& b = mesh.vertices[static_cast<size_t>(t[1])];
    const Vec3& c = mesh.vertices[static_cast<size_t>(t[2])];
    const Vec3 n = cross(b - a, c - a);  // 2 x area x unit normal
    m.area += 0.5 * norm(n);
    m.projected += 0.5 * (std::abs(n.x) + std::abs(n.y) + std::abs(n.z));
  }
  m.box = bounding_box(mesh);
  return m;
}

MemoryEstimate estimate_from(const MeshMeasures& m, size_t triangles, const MemoryEstimateOptions& options) {
  MemoryEstimate e;
  const MedialPointsOptions& p = options.points;
  const VoxelGrid grid = p.voxel_size ? make_voxel_grid_with_size(m.box, *p.voxel_size)
                                      : make_voxel_grid(m.box, p.resolution);
  const double h = grid.voxel_size;
  e.voxel_size = h;
  const double scale = std::pow(128.0 * h / m.box.longest_side(), kResolutionExponent);
  e.flagged_voxels = kFlaggedPerProjectedArea * m.projected / (h * h) * scale;
  const double angle = std::max(p.min_object_angle, kPointsSmallestAngle);
  e.medial_points =
      kPointsPerArea * m.area / (h * h) * scale * std::pow(kPointsReferenceAngle / angle, kPointsAngleExponent);

  const double per_flagged = p.sampler == Sampler::SphereRays ? kBytesPerFlaggedSphere : kBytesPerFlaggedLattice;
  double stage = 0.0;
  if (options.command == MemoryCommand::Spheres) {
    const double hu = options.union_voxel_size ? *options.union_voxel_size : 2.0 * h;
    stage = kUnionFixedBytes + kUnionBytesPerAreaVoxel * m.area / (hu * hu);
  } else if (options.command == MemoryCommand::Curvature) {
    stage = kCurvatureBytesPerPoint * e.medial_points;
  }
  // Doubles first: at a silly resolution the products pass int64's range.
  auto bytes = [](double x) { return static_cast<int64_t>(std::min(x, 9.0e18)); };
  e.fixed_bytes = bytes(kFixedBytes);
  e.mesh_bytes = bytes(kBytesPerTriangle * static_cast<double>(triangles));
  e.voxel_bytes = bytes(per_flagged * e.flagged_voxels);
  e.point_bytes = bytes(kBytesPerPoint * e.medial_points);
  e.stage_bytes = bytes(stage);
  e.total_bytes = bytes(static_cast<double>(e.fixed_bytes) + static_cast<double>(e.mesh_bytes) +
                        static_cast<double>(e.voxel_bytes) + static_cast<double>(e.point_bytes) +
                        static_cast<double>(e.stage_bytes));
  return e;
}

}  // namespace

void MemoryEstimateOptions::validate() const {
  points.validate();
  if (union_voxel_size && !(*union_voxel_size > 0.0 && std::isfinite(*union_voxel_size))) {
    throw InvalidInputError("union_voxel_size must be a positive number of model units");
  }
}

MemoryEstimate estimate_memory(const TriangleMesh& mesh, const MemoryEstimateOptions& options) {
  options.validate();
  if (mesh.triangles.empty()) throw InvalidInputError("estimate_memory: the mesh has no triangles");
  return estimate_from(measure(mesh), mesh.triangles.size(), options);
}

int32_t largest_resolution_within(const TriangleMesh& mesh, const MemoryEstimateOptions& options,
                                  int64_t limit_bytes) {
  options.validate();
  if (mesh.triangles.empty()) throw InvalidInputError("largest_resolution_within: the mesh has no triangles");
  const MeshMeasures m = measure(mesh);
  // A union voxel given in model units stays; one derived from h follows it.
  auto fits = [&](int32_t resolution) {
    MemoryEstimateOptions o = options;
    o.points.voxel_size.reset();
    o.points.resolution = resolution;
    return estimate_from(m, mesh.triangles.size(), o).total_bytes <= limit_bytes;
  };
  // The estimate grows with the resolution: bisect.
  int32_t lo = 4, hi = 8192;
  if (!fits(lo)) return 0;
  if (fits(hi)) return hi;
  while (hi - lo > 1) {
    const int32_t mid = lo + (hi - lo) / 2;
    (fits(mid) ? lo : hi) = mid;
  }
  return lo;
}

int64_t peak_memory_bytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<int64_t>(usage.ru_maxrss) * 1024;  // Linux reports KiB
}

int64_t parse_byte_count(const std::string& text, const std::string& option) {
  const auto bad = [&] {
    return InvalidInputError(option + ": expected a byte count such as 512M or 8G, got '" + text + "'");
  };
  const char* begin = text.c_str();
  char* end = nullptr;
  const double value = std::strtod(begin, &end);
  if (end == begin || !std::isfinite(value) || value < 0.0) throw bad();
  std::string suffix(end);
  for (char& c : suffix) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  double scale = 1.0;
  if (!suffix.empty() && std::string("KMGT").find(suffix[0]) != std::string::npos) {
    scale = std::pow(1024.0, static_cast<double>(std::string("KMGT").find(suffix[0]) + 1));
    suffix.erase(0, 1);
  }
  if (!(suffix.empty() || suffix == "B" || suffix == "IB")) throw bad();
  const double bytes = value * scale;
  if (bytes < 1024.0 * 1024.0) throw InvalidInputError(option + " must be at least 1M, got '" + text + "'");
  if (bytes > 9.0e18) throw bad();
  return static_cast<int64_t>(bytes);
}

namespace {
// The first number in `path`, or 0 ("max", missing, unreadable).
int64_t read_limit(const char* path) {
  std::ifstream in(path);
  int64_t value = 0;
  if (!(in >> value)) return 0;
  return value;
}
}  // namespace

int64_t available_memory_bytes() {
  int64_t available = 0;
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  int64_t kib = 0;
  std::string unit;
  while (meminfo >> key >> kib) {
    std::getline(meminfo, unit);
    if (key == "MemAvailable:") {
      available = kib * 1024;
      break;
    }
  }
  // A cgroup limit of "max" reads as 0; v1 reports "no limit" as a huge number, which min() drops.
  for (const char* path : {"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"}) {
    const int64_t limit = read_limit(path);
    if (limit > 0) available = available > 0 ? std::min(available, limit) : limit;
  }
  return available;
}

std::string format_bytes(int64_t bytes) {
  char text[32];
  const double b = static_cast<double>(bytes);
  if (b >= 1024.0 * 1024.0 * 1024.0) {
    std::snprintf(text, sizeof text, "%.2f GiB", b / (1024.0 * 1024.0 * 1024.0));
  } else {
    std::snprintf(text, sizeof text, "%.0f MiB", b / (1024.0 * 1024.0));
  }
  return text;
}

}  // namespace medial
