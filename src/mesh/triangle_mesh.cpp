#include "medial/mesh/triangle_mesh.h"

#include <algorithm>
#include <cstddef>

namespace medial {

namespace {
bool is_empty(const BoundingBox& box) {
  return !(box.min.x <= box.max.x && box.min.y <= box.max.y && box.min.z <= box.max.z);
}
}  // namespace

double BoundingBox::longest_side() const {
  if (is_empty(*this)) return 0.0;
  const Vec3 e = extent();
  return std::max({e.x, e.y, e.z});
}

double BoundingBox::diagonal() const {
  if (is_empty(*this)) return 0.0;
  return norm(extent());
}

void BoundingBox::extend(const Vec3& p) {
  for (int axis = 0; axis < 3; ++axis) {
    min[axis] = std::min(min[axis], p[axis]);
    max[axis] = std::max(max[axis], p[axis]);
  }
}

BoundingBox bounding_box(const TriangleMesh& mesh) {
  // Visit each referenced vertex once: meshes share most vertices between six triangles.
  std::vector<bool> seen(mesh.vertices.size(), false);
  const auto vertex_count = static_cast<int64_t>(mesh.vertices.size());
  BoundingBox box;
  for (const auto& triangle : mesh.triangles) {
    for (const int32_t v : triangle) {
      if (v < 0 || v >= vertex_count || seen[static_cast<size_t>(v)]) continue;
      seen[static_cast<size_t>(v)] = true;
      const Vec3& p = mesh.vertices[static_cast<size_t>(v)];
      if (is_finite(p)) box.extend(p);
    }
  }
  return box;
}

double median_edge_length(const TriangleMesh& mesh) {
  std::vector<double> lengths;
  lengths.reserve(3 * mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    for (int c = 0; c < 3; ++c) lengths.push_back(distance(mesh.vertices[t[c]], mesh.vertices[t[(c + 1) % 3]]));
  }
  if (lengths.empty()) return 0.0;
  const auto middle = lengths.begin() + static_cast<std::ptrdiff_t>(lengths.size() / 2);
  std::nth_element(lengths.begin(), middle, lengths.end());
  return *middle;
}

}  // namespace medial
