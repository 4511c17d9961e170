// Writing the medial point cloud as PLY.
#pragma once

#include <ostream>
#include <string>

#include "medial/sample/medial_points.h"

namespace medial {

enum class PlyEncoding : uint8_t { BinaryLittleEndian = 0, Ascii };

// One `vertex` element per point with properties, in this order:
//   double x y z radius object_angle ua_x ua_y ua_z ub_x ub_y ub_z
//   int vi vj vk
// and, once the points are segmented (segment_sheets), also
//   double nx ny nz   int sheet   uchar red green blue
// (N with ua on its + side; sheet -1 for points in no sheet; one colour per sheet).
// Loads in MeshLab, ParaView, Open3D, plyfile and numpy (see docs/file-formats.md).
void write_points_ply(std::ostream& out, const MedialPoints& points, PlyEncoding encoding);

// Writes to `path` through a temporary file in the same folder, renamed on success, so a
// failed run never leaves a half-written file. Throws IoError.
void write_points_ply(const std::string& path, const MedialPoints& points, PlyEncoding encoding);

}  // namespace medial
