#include "medial/detect/sphere_directions.h"

#include <cmath>

#include "medial/errors.h"

namespace medial {

std::vector<Vec3> sphere_directions(int m) {
  if (m < 2 || m % 2 != 0) throw InvalidInputError("samples per sphere must be even and >= 2");
  const int half = m / 2;
  const double golden_angle = M_PI * (3.0 - std::sqrt(5.0));
  std::vector<Vec3> dirs;
  dirs.reserve(static_cast<size_t>(m));
  for (int i = 0; i < half; ++i) {
    // Equal-area bands on the upper hemisphere: z in (0, 1).
    const double z = 1.0 - (i + 0.5) / half;
    const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden_angle * i;
    const Vec3 d{s * std::cos(phi), s * std::sin(phi), z};
    dirs.push_back(d);
    dirs.push_back(-d);
  }
  return dirs;
}

}  // namespace medial
