// medial.curvature: per-vertex boundary curvature from the medial points (Damon's radial
// shape operator) or from the mesh alone (Rusinkiewicz), in the file's vertex order
// (docs/python.md, "Curvature").
#include <pybind11/stl.h>

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "bind_mesh.h"
#include "bind_points.h"
#include "medial/curvature/boundary_curvature.h"
#include "medial/curvature/rusinkiewicz_curvature.h"
#include "medial/pipeline/file_order_curvature.h"

namespace medial::python {

namespace {

py::dict curvature_dict(FileOrderCurvature&& c) {
  std::vector<int32_t> source(c.source.size());
  for (size_t v = 0; v < source.size(); ++v) source[v] = static_cast<int32_t>(c.source[v]);
  py::dict out;
  out["k1"] = owned(std::move(c.curvature.k1));
  out["k2"] = owned(std::move(c.curvature.k2));
  out["d1"] = owned(std::move(c.curvature.d1));
  out["d2"] = owned(std::move(c.curvature.d2));
  out["normal"] = owned(std::move(c.curvature.normal));
  out["source"] = py::array_t<int32_t>(static_cast<py::ssize_t>(source.size()), source.data());
  return out;
}

}  // namespace

void bind_curvature(py::module_& m) {
  m.attr("_curvature_min_object_angle") = kCurvatureMinObjectAngle;
  m.def(
      "_curvature_medial",
      [](const Mesh& mesh, const Points& points, std::optional<int> threads, const py::object& progress) {
        if (!points.run) {
          throw py::value_error(
              "points must come from medial.points() on this mesh (read, re-segmented or simplified points "
              "have no run to take the curvature from)");
        }
        const MedialRun& run = *points.run;
        const LoadedMesh& loaded = *run.loaded;
        if (loaded.file_vertices.size() != mesh.read->file_vertices.size() ||
            loaded.file_triangles != mesh.read->file_triangles ||
            !std::equal(loaded.file_vertices.begin(), loaded.file_vertices.end(), mesh.read->file_vertices.begin(),
                        [](const Vec3& a, const Vec3& b) { return a.x == b.x && a.y == b.y && a.z == b.z; })) {
          throw py::value_error("points were found on another mesh: pass the mesh medial.points() ran on");
        }
        FileOrderCurvature file_order;
        run_interruptible(
            [&](const ProgressCallback&) {
              const BoundaryCurvature boundary = boundary_curvature(run.query(), run.result, run.sheets, {});
              file_order = in_file_order(*run.loaded, boundary.mapped.curvature, boundary.mapped.source);
            },
            progress, threads);
        return curvature_dict(std::move(file_order));
      },
      py::arg("mesh"), py::arg("points"), py::arg("threads"), py::arg("progress"));
  m.def(
      "_curvature_rusinkiewicz",
      [](const Mesh& mesh, bool allow_self_intersections) {
        const std::shared_ptr<const LoadedMesh> loaded = mesh.prepared(allow_self_intersections);
        FileOrderCurvature file_order;
        {
          py::gil_scoped_release release;
          const VertexCurvature c = rusinkiewicz_curvature(loaded->prepared.mesh);
          file_order = in_file_order(*loaded, c, std::vector<CurvatureSource>(c.size(), CurvatureSource::Measured));
        }
        return curvature_dict(std::move(file_order));
      },
      py::arg("mesh"), py::arg("allow_self_intersections"));
}

}  // namespace medial::python
