// Little-endian binary output for the PLY writers: byte order written explicitly, so a file
// is the same on any host.
#pragma once

#include <cstddef>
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

// The same bytes, gathered in a 64 KB buffer and written in large blocks: one
// ostream::write per value took 0.03-0.05 s of serial time per 70 k PLY points. flush()
// writes what is left (call it once at the end).
class LittleEndianWriter {
 public:
  explicit LittleEndianWriter(std::ostream& out) : out_(out) {}
  void put(double v) {
    static_assert(std::numeric_limits<double>::is_iec559, "PLY double is IEEE 754");
    uint64_t bits;
    std::memcpy(&bits, &v, 8);
    put_bits(bits, 8);
  }
  void put(int32_t v) { put_bits(static_cast<uint32_t>(v), 4); }
  void put_bytes(const void* data, size_t n) {
    reserve(n);
    std::memcpy(buffer_ + size_, data, n);
    size_ += n;
  }
  void flush() {
    out_.write(buffer_, static_cast<std::streamsize>(size_));
    size_ = 0;
  }

 private:
  static constexpr size_t kCapacity = 1 << 16;
  void reserve(size_t n) {
    if (size_ + n > kCapacity) flush();
  }
  void put_bits(uint64_t bits, size_t n) {
    reserve(n);
    for (size_t i = 0; i < n; ++i) buffer_[size_ + i] = static_cast<char>(static_cast<unsigned char>(bits >> (8 * i)));
    size_ += n;
  }
  std::ostream& out_;
  size_t size_ = 0;
  char buffer_[kCapacity];
};

}  // namespace medial::detail
