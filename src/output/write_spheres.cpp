#include "medial/output/write_spheres.h"

#include <algorithm>
#include <cctype>
#include <iomanip>
#include <locale>

#include "medial/output/atomic_file.h"

namespace medial {

SphereFormat sphere_format_from_path(const std::string& path) {
  std::string tail = path.size() >= 3 ? path.substr(path.size() - 3) : path;
  std::transform(tail.begin(), tail.end(), tail.begin(), [](unsigned char c) { return std::tolower(c); });
  return tail == ".ma" ? SphereFormat::Ma : SphereFormat::Xyzr;
}

void write_spheres(std::ostream& out, const MedialPoints& points, const std::vector<uint8_t>& mask,
                   SphereFormat format) {
  auto kept = [&](size_t n) { return mask.empty() || mask[n] != 0; };
  size_t count = 0;
  for (size_t n = 0; n < points.size(); ++n) count += kept(n) ? 1 : 0;
  const std::streamsize old_precision = out.precision();
  const std::locale old_locale = out.imbue(std::locale::classic());  // '.' decimals whatever the global locale
  out << std::setprecision(17);
  if (format == SphereFormat::Ma) {
    out << count << " 0 0\n";
  } else {
    out << "# medial spheres: " << count << " balls, x y z r per line, model units\n";
  }
  const char* prefix = format == SphereFormat::Ma ? "v " : "";
  for (size_t n = 0; n < points.size(); ++n) {
    if (!kept(n)) continue;
    const Vec3& x = points.position[n];
    out << prefix << x.x << ' ' << x.y << ' ' << x.z << ' ' << points.radius[n] << '\n';
  }
  out.precision(old_precision);
  out.imbue(old_locale);
}

void write_spheres(const std::string& path, const MedialPoints& points, const std::vector<uint8_t>& mask,
                   SphereFormat format) {
  write_file_atomically(path, [&](std::ostream& out) { write_spheres(out, points, mask, format); });
}

}  // namespace medial
