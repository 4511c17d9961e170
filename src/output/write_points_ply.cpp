#include "medial/output/write_points_ply.h"

#include <cstdint>
#include <cstring>
#include <iomanip>
#include <limits>

#include "medial/output/atomic_file.h"
#include "medial/sheets/segment_sheets.h"

namespace medial {

namespace {

void write_le(std::ostream& out, double v) {
  static_assert(std::numeric_limits<double>::is_iec559, "PLY double is IEEE 754");
  unsigned char bytes[8];
  uint64_t bits;
  std::memcpy(&bits, &v, 8);
  for (int i = 0; i < 8; ++i) bytes[i] = static_cast<unsigned char>(bits >> (8 * i));
  out.write(reinterpret_cast<const char*>(bytes), 8);
}

void write_le(std::ostream& out, int32_t v) {
  unsigned char bytes[4];
  const auto bits = static_cast<uint32_t>(v);
  for (int i = 0; i < 4; ++i) bytes[i] = static_cast<unsigned char>(bits >> (8 * i));
  out.write(reinterpret_cast<const char*>(bytes), 4);
}

}  // namespace

void write_points_ply(std::ostream& out, const MedialPoints& points, PlyEncoding encoding) {
  const bool ascii = encoding == PlyEncoding::Ascii;
  out << "ply\n"
      << (ascii ? "format ascii 1.0\n" : "format binary_little_endian 1.0\n")
      << "comment medial points: x within epsilon of the medial surface, spokes ua ub to the boundary\n"
      << "element vertex " << points.size() << "\n";
  for (const char* name : {"x", "y", "z", "radius", "object_angle", "ua_x", "ua_y", "ua_z", "ub_x", "ub_y", "ub_z"}) {
    out << "property double " << name << "\n";
  }
  for (const char* name : {"vi", "vj", "vk"}) out << "property int " << name << "\n";
  const bool sheets = points.sheet.size() == points.size() && points.normal.size() == points.size();
  if (sheets) {
    for (const char* name : {"nx", "ny", "nz"}) out << "property double " << name << "\n";
    out << "property int sheet\n";
    for (const char* name : {"red", "green", "blue"}) out << "property uchar " << name << "\n";
  }
  out << "end_header\n";
  // 17 significant digits round-trip every double; the caller's precision is restored.
  const std::streamsize old_precision = out.precision();
  if (ascii) out << std::setprecision(17);
  for (size_t n = 0; n < points.size(); ++n) {
    const Vec3& x = points.position[n];
    const Vec3& ua = points.spoke_a[n];
    const Vec3& ub = points.spoke_b[n];
    const double values[11] = {x.x, x.y, x.z, points.radius[n], points.object_angle[n],
                               ua.x, ua.y, ua.z, ub.x, ub.y, ub.z};
    const VoxelIndex& v = points.voxel[n];
    if (ascii) {
      for (double value : values) out << value << ' ';
      out << v[0] << ' ' << v[1] << ' ' << v[2];
    } else {
      for (double value : values) write_le(out, value);
      for (int32_t index : v) write_le(out, index);
    }
    if (sheets) {
      const Vec3& N = points.normal[n];
      const int32_t sheet = points.sheet[n];
      const std::array<uint8_t, 3> rgb = sheet_colour(sheet);
      if (ascii) {
        out << ' ' << N.x << ' ' << N.y << ' ' << N.z << ' ' << sheet << ' ' << int{rgb[0]} << ' ' << int{rgb[1]}
            << ' ' << int{rgb[2]};
      } else {
        for (double value : {N.x, N.y, N.z}) write_le(out, value);
        write_le(out, sheet);
        out.write(reinterpret_cast<const char*>(rgb.data()), 3);
      }
    }
    if (ascii) out << '\n';
  }
  out.precision(old_precision);
}

void write_points_ply(const std::string& path, const MedialPoints& points, PlyEncoding encoding) {
  write_file_atomically(path, [&](std::ostream& out) { write_points_ply(out, points, encoding); });
}

}  // namespace medial
