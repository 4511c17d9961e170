// Little-endian binary output for the PLY writers: byte order written explicitly, so a file
// is the same on any host.
#pragma once

#include <cstdint>
#include <cstring>
#include <limits>
#include <ostream>

namespace medial::detail {

inline void write_le(std::ostream& out, double v) {
  static_assert(std::numeric_limits<double>::is_iec559, "PLY double is IEEE 754");
  uint64_t bits;
  std::memcpy(&bits, &v, 8);
  unsigned char bytes[8];
  for (int i = 0; i < 8; ++i) bytes[i] = static_cast<unsigned char>(bits >> (8 * i));
  out.write(reinterpret_cast<const char*>(bytes), 8);
}

inline void write_le(std::ostream& out, int32_t v) {
  const auto bits = static_cast<uint32_t>(v);
  unsigned char bytes[4];
  for (int i = 0; i < 4; ++i) bytes[i] = static_cast<unsigned char>(bits >> (8 * i));
  out.write(reinterpret_cast<const char*>(bytes), 4);
}

inline void write_le(std::ostream& out, uint8_t v) { out.put(static_cast<char>(v)); }

}  // namespace medial::detail
