// Reading triangle meshes from files (OBJ, OFF, PLY ascii/binary, STL ascii/binary, and
// whatever else Assimp reads).
#pragma once

#include <cstdint>
#include <string>

#include "medial/mesh/triangle_mesh.h"

namespace medial {

struct ReadMeshOptions {
  // Merge vertices with bit-identical coordinates. STL files and triangle soups store
  // every triangle's corners separately; without welding they read as open.
  bool weld_duplicate_vertices = true;
};

struct ReadMeshResult {
  TriangleMesh mesh;
  int64_t welded_vertices = 0;      // vertices merged into an earlier identical one
  int64_t skipped_primitives = 0;   // points and line segments in the file, ignored
  std::string format;               // file extension as read, lower case ("obj", "stl", ...)
};

// Reads every triangle of every mesh in the file, concatenated, in file order.
// Polygons are triangulated. Coordinates pass through Assimp, which Debian builds in
// single precision: they are exact to float (relative 6e-8).
// Throws IoError (with the path) when the file is missing, unreadable, empty, truncated,
// not a mesh format, or contains no triangle.
ReadMeshResult read_mesh(const std::string& path, const ReadMeshOptions& options = {});

}  // namespace medial
