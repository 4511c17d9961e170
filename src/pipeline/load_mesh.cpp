#include "medial/pipeline/load_mesh.h"

#include <limits.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <utility>

#include "medial/errors.h"
#include "util/malloc_thresholds.h"

namespace medial {

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

void check_input_path(const std::string& path) {
  if (path.size() >= PATH_MAX) {
    throw IoError(path, "path too long: " + std::to_string(path.size()) + " bytes, the system allows " +
                            std::to_string(PATH_MAX - 1));
  }
  for (const std::filesystem::path& part : std::filesystem::path(path)) {
    if (part.native().size() > NAME_MAX) {
      throw IoError(path, "file name too long: " + std::to_string(part.native().size()) +
                              " bytes, the file system allows " + std::to_string(NAME_MAX));
    }
  }
}

LoadedMesh load_mesh(const std::string& path, const PrepareOptions& prepare, const MeshNoticesCallback& notices) {
  check_input_path(path);
  detail::raise_malloc_thresholds_once();
  const auto t0 = std::chrono::steady_clock::now();
  ReadMeshResult read = read_mesh(path);
  const double read_s = seconds_since(t0);
  auto tell = [&notices](const std::vector<MeshNotice>& found) {
    if (notices && !found.empty()) notices(found);
  };
  tell(read_notices(read));
  LoadedMesh loaded = load_mesh(std::move(read), prepare, read_s);
  tell(load_notices(loaded));
  return loaded;
}

LoadedMesh load_mesh(ReadMeshResult read, const PrepareOptions& prepare, double read_s) {
  LoadedMesh loaded;
  loaded.read_s = read_s;
  loaded.format = read.format;
  loaded.faces = read.faces;
  loaded.welded_vertices = read.welded_vertices;
  loaded.skipped_primitives = read.skipped_primitives;
  loaded.unreferenced_vertices = read.unreferenced_vertices;
  loaded.polygons = read.polygons;
  const auto t0 = std::chrono::steady_clock::now();
  loaded.prepared = prepare_mesh(std::move(read.mesh), prepare, &read.numbering);
  loaded.prepare_s = seconds_since(t0);
  const PreparedMesh& prepared = loaded.prepared;
  // file vertex -> welded vertex -> prepared vertex.
  std::vector<int32_t> prepared_of_welded(read.numbering.vertex_of_mesh.size(), -1);
  for (size_t v = 0; v < prepared.source_vertex.size(); ++v) {
    prepared_of_welded[prepared.source_vertex[v]] = static_cast<int32_t>(v);
  }
  loaded.prepared_vertex_of_file.resize(read.file_vertices.size());
  for (size_t f = 0; f < read.file_vertices.size(); ++f) {
    loaded.prepared_vertex_of_file[f] = prepared_of_welded[read.mesh_vertex_of_file[f]];
  }
  loaded.file_vertices = std::move(read.file_vertices);
  loaded.file_triangles = std::move(read.file_triangles);
  loaded.numbering = std::move(read.numbering);
  return loaded;
}

std::vector<MeshNotice> read_notices(const ReadMeshResult& read) {
  using Level = MeshNotice::Level;
  std::vector<MeshNotice> notices;
  // STL stores every facet's corners separately, so welding is routine there; in the
  // indexed formats a duplicate vertex is worth a note.
  if (read.format != "stl" && read.welded_vertices > 0) {
    notices.push_back({Level::Note, "welded " + std::to_string(read.welded_vertices) +
                                        " duplicate vertices (identical coordinates)"});
  }
  if (read.skipped_primitives > 0) {
    notices.push_back({Level::Note, "ignored " + std::to_string(read.skipped_primitives) + " point and line primitives"});
  }
  return notices;
}

std::vector<MeshNotice> load_notices(const LoadedMesh& loaded) {
  using Level = MeshNotice::Level;
  std::vector<MeshNotice> notices;
  if (loaded.unreferenced_vertices > 0) {
    notices.push_back({Level::Note, std::to_string(loaded.unreferenced_vertices) +
                                        " unreferenced vertices in the file (not used by the pipeline; NaN in "
                                        "per-vertex outputs)"});
  }
  const PreparedMesh& prepared = loaded.prepared;
  if (prepared.report.self_intersecting_pairs > 0) {
    notices.push_back({Level::Warning, std::to_string(prepared.report.self_intersecting_pairs) +
                                           " self-intersecting triangle pairs allowed; inside is decided by the nearest "
                                           "surface, so the medial points are those of that solid, not of the union "
                                           "(docs/validation.md)"});
  }
  if (prepared.flipped) {
    char volume[32];
    std::snprintf(volume, sizeof volume, "%g", prepared.report.signed_volume);
    notices.push_back({Level::Note, std::string("the mesh was inside-out (signed volume ") + volume +
                                        "); every triangle was reversed"});
  }
  return notices;
}

}  // namespace medial
