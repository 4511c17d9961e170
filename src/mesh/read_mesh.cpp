// Mesh import through Assimp, with the checks Assimp does not make.
//
// Assimp parses every format, but it is lenient in ways that would either crash this
// process or hand back a plausible-looking wrong mesh (all found with Debian's 5.2.5):
//   - binary PLY: a truncated file or a list count past the end is read out of bounds
//     (segfault or garbage indices); a header claiming 1e9 vertices allocates until the
//     machine swaps;
//   - ascii PLY: a missing line repeats the previous record, a short line reads 0 for the
//     missing values, all records on one line trips an ai_assert in the Triangulate step
//     (Debian builds with asserts on, so the process aborts);
//   - OFF: out-of-range indices are clamped to the last vertex, faces with more than 9 or
//     zero corners are dropped, counts are allocated before the data is looked at, lines
//     of 4096 characters or more overflow a stack buffer by one byte;
//   - STL: a truncated binary file whose 80-byte header starts with "solid" is read as an
//     empty ascii STL, and a cut ascii STL as the facets before the cut;
//   - OBJ: two-corner faces (`f 1 2`) are stored without the LINE primitive flag, which
//     ValidateDataStructure then rejects;
//   - OBJ and STL expand every face corner into its own vertex; OBJ drops unreferenced
//     vertices. Vertex numbers therefore follow first use in the faces, not the file.
// So PLY, OFF and STL files get a structural pre-check (counts against the data actually
// present, index ranges for OFF), every face is checked and its primitive flags recomputed
// before Assimp's ValidateDataStructure and Triangulate steps run, and every face index is
// range-checked again on the way out. The pre-checks never build geometry: coordinates
// and faces come from Assimp.
//
// Assimp in Debian is built with ai_real = float, so coordinates are exact to float.
#include "medial/mesh/read_mesh.h"

#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <string_view>
#include <unordered_map>

#include "medial/errors.h"

namespace medial {

namespace {

namespace fs = std::filesystem;

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  if (!ext.empty() && ext[0] == '.') ext.erase(0, 1);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// Rejects what is not a readable, non-empty regular file, with the reason.
void check_file(const std::string& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status)) throw IoError(path, "no such file");
  if (fs::is_directory(status)) throw IoError(path, "is a directory, not a mesh file");
  if (!fs::is_regular_file(status)) throw IoError(path, "not a regular file");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw IoError(path, "cannot read the file size: " + ec.message());
  std::ifstream probe(path, std::ios::binary);
  if (!probe) throw IoError(path, std::string("cannot be opened for reading: ") + std::strerror(errno));
  if (size == 0) throw IoError(path, "empty file (0 bytes)");
}

std::string read_bytes(const std::string& path, size_t max_bytes) {
  std::ifstream in(path, std::ios::binary);
  std::string bytes(max_bytes, '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(max_bytes));
  if (in.bad()) throw IoError(path, "read error");
  bytes.resize(static_cast<size_t>(in.gcount()));
  return bytes;
}

// The last n bytes (or all) of a file of the given size.
std::string read_tail(const std::string& path, std::uintmax_t size, size_t n) {
  std::ifstream in(path, std::ios::binary);
  const std::uintmax_t skip = size > n ? size - n : 0;
  in.seekg(static_cast<std::streamoff>(skip));
  std::string bytes(static_cast<size_t>(size - skip), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (in.bad()) throw IoError(path, "read error");
  bytes.resize(static_cast<size_t>(in.gcount()));
  return bytes;
}

std::string read_all(const std::string& path) {
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw IoError(path, "cannot read the file size: " + ec.message());
  std::string bytes = read_bytes(path, static_cast<size_t>(size));
  if (bytes.size() != size) throw IoError(path, "file changed size while being read");
  return bytes;
}

// ---------------------------------------------------------------------------------------
// Text helpers for the pre-checks.

// Splits a line at ASCII white space.
std::vector<std::string_view> split_tokens(std::string_view line) {
  std::vector<std::string_view> tokens;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    const size_t begin = i;
    while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    if (i > begin) tokens.push_back(line.substr(begin, i - begin));
  }
  return tokens;
}

// A decimal integer with no sign, fitting in 63 bits.
std::optional<uint64_t> parse_count(std::string_view token) {
  if (token.empty() || token.size() > 18) return std::nullopt;
  uint64_t value = 0;
  for (const char c : token) {
    if (c < '0' || c > '9') return std::nullopt;
    value = value * 10 + static_cast<uint64_t>(c - '0');
  }
  return value;
}

// Steps through lines of a text buffer. A line ends at '\n' or '\r' (or both).
class LineReader {
 public:
  explicit LineReader(std::string_view text, size_t pos = 0) : text_(text), pos_(pos) {}
  // The next line, std::nullopt at the end of the text.
  std::optional<std::string_view> next() {
    if (pos_ >= text_.size()) return std::nullopt;
    const size_t end = text_.find_first_of("\r\n", pos_);
    const size_t stop = end == std::string_view::npos ? text_.size() : end;
    std::string_view line = text_.substr(pos_, stop - pos_);
    pos_ = stop;
    if (pos_ < text_.size() && text_[pos_] == '\r') ++pos_;
    if (pos_ < text_.size() && text_[pos_] == '\n') ++pos_;
    ++number_;
    return line;
  }
  int64_t line_number() const { return number_; }  // of the line last returned, 1-based
  size_t position() const { return pos_; }

 private:
  std::string_view text_;
  size_t pos_ = 0;
  int64_t number_ = 0;
};

// ---------------------------------------------------------------------------------------
// PLY: the header is parsed here (it is small and Assimp's reading of it is sound); the
// data is walked to make sure every declared record is present, without decoding values.

struct PlyProperty {
  std::string name;
  bool is_list = false;
  int size = 0;        // bytes of the scalar, or of each list item
  int count_size = 0;  // bytes of the list length (lists only)
  bool count_signed = false;
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

enum class PlyFormat { Ascii, BinaryLittleEndian, BinaryBigEndian };

// Size in bytes of a PLY scalar type, 0 when unknown; sets is_signed.
int ply_type_size(std::string_view type, bool* is_signed) {
  struct Type {
    const char* name;
    int size;
    bool is_signed;
  };
  static constexpr Type kTypes[] = {
      {"char", 1, true},    {"int8", 1, true},     {"uchar", 1, false},  {"uint8", 1, false},
      {"short", 2, true},   {"int16", 2, true},    {"ushort", 2, false}, {"uint16", 2, false},
      {"int", 4, true},     {"int32", 4, true},    {"uint", 4, false},   {"uint32", 4, false},
      {"float", 4, true},   {"float32", 4, true},  {"double", 8, true},  {"float64", 8, true}};
  for (const Type& t : kTypes) {
    if (type == t.name) {
      if (is_signed != nullptr) *is_signed = t.is_signed;
      return t.size;
    }
  }
  return 0;
}

// Reads an unsigned-or-signed list length of `size` bytes; negative lengths come back as
// std::nullopt.
std::optional<uint64_t> ply_list_length(const unsigned char* p, int size, bool is_signed,
                                        bool big_endian) {
  uint64_t raw = 0;
  for (int i = 0; i < size; ++i) {
    const int shift = 8 * (big_endian ? size - 1 - i : i);
    raw |= static_cast<uint64_t>(p[i]) << shift;
  }
  if (is_signed && (raw >> (8 * size - 1)) != 0) return std::nullopt;
  return raw;
}

void check_ply(const std::string& path, const std::string& bytes) {
  LineReader lines(bytes);
  const auto magic = lines.next();
  const auto magic_tokens = magic ? split_tokens(*magic) : std::vector<std::string_view>{};
  if (magic_tokens.size() != 1 || (magic_tokens[0] != "ply" && magic_tokens[0] != "PLY")) {
    throw IoError(path, "not a PLY file (no 'ply' magic line)");
  }
  std::optional<PlyFormat> format;
  std::vector<PlyElement> elements;
  bool ended = false;
  while (const auto line = lines.next()) {
    const std::vector<std::string_view> t = split_tokens(*line);
    const std::string where = "PLY header line " + std::to_string(lines.line_number()) + ": ";
    if (t.empty() || t[0] == "comment" || t[0] == "obj_info") continue;
    if (t[0] == "end_header") {
      ended = true;
      break;
    }
    if (t[0] == "format") {
      if (t.size() < 2) throw IoError(path, where + "format without a value");
      if (t[1] == "ascii") {
        format = PlyFormat::Ascii;
      } else if (t[1] == "binary_little_endian") {
        format = PlyFormat::BinaryLittleEndian;
      } else if (t[1] == "binary_big_endian") {
        format = PlyFormat::BinaryBigEndian;
      } else {
        throw IoError(path, where + "unknown format '" + std::string(t[1]) + "'");
      }
    } else if (t[0] == "element") {
      const auto count = t.size() == 3 ? parse_count(t[2]) : std::nullopt;
      if (!count) throw IoError(path, where + "expected 'element NAME COUNT'");
      elements.push_back({std::string(t[1]), *count, {}});
    } else if (t[0] == "property") {
      if (elements.empty()) throw IoError(path, where + "property before any element");
      PlyProperty p;
      if (t.size() == 5 && t[1] == "list") {
        p.is_list = true;
        p.count_size = ply_type_size(t[2], &p.count_signed);
        p.size = ply_type_size(t[3], nullptr);
        p.name = std::string(t[4]);
        if (p.count_size == 0 || p.count_size == 8 || p.size == 0 || t[2] == "float" ||
            t[2] == "float32") {
          throw IoError(path, where + "unsupported list types '" + std::string(t[2]) + " " +
                                  std::string(t[3]) + "'");
        }
      } else if (t.size() == 3) {
        p.size = ply_type_size(t[1], nullptr);
        p.name = std::string(t[2]);
        if (p.size == 0) throw IoError(path, where + "unknown type '" + std::string(t[1]) + "'");
      } else {
        throw IoError(path, where + "malformed property line");
      }
      elements.back().properties.push_back(p);
    } else {
      throw IoError(path, where + "unexpected keyword '" + std::string(t[0]) + "'");
    }
  }
  if (!ended) throw IoError(path, "truncated PLY header (no end_header line)");
  if (!format) throw IoError(path, "PLY header has no format line");
  for (const PlyElement& e : elements) {
    if (e.name != "vertex") continue;
    for (const char* axis : {"x", "y", "z"}) {
      const bool found = std::any_of(e.properties.begin(), e.properties.end(),
                                     [axis](const PlyProperty& p) { return p.name == axis && !p.is_list; });
      if (!found) throw IoError(path, std::string("PLY vertex element has no '") + axis + "' property");
    }
  }

  const auto truncated = [&path](const PlyElement& e, uint64_t record) {
    return IoError(path, "truncated PLY data: the header declares " + std::to_string(e.count) +
                             " '" + e.name + "' records, the file ends in record " +
                             std::to_string(record));
  };

  if (*format == PlyFormat::Ascii) {
    // Assimp reads one record per line and skips empty lines only.
    for (const PlyElement& e : elements) {
      for (uint64_t record = 0; record < e.count; ++record) {
        std::optional<std::string_view> line;
        do {
          line = lines.next();
        } while (line && line->empty());
        if (!line) throw truncated(e, record);
        if (line->find('\0') != std::string_view::npos) {
          throw IoError(path, "binary data in ascii PLY, line " + std::to_string(lines.line_number()));
        }
        const std::vector<std::string_view> tokens = split_tokens(*line);
        size_t needed = 0;
        for (const PlyProperty& p : e.properties) {
          if (!p.is_list) {
            ++needed;
            continue;
          }
          const auto n = needed < tokens.size() ? parse_count(tokens[needed]) : std::nullopt;
          if (!n) {
            throw IoError(path, "PLY line " + std::to_string(lines.line_number()) +
                                    ": expected a list length for '" + p.name + "'");
          }
          needed += 1 + static_cast<size_t>(std::min<uint64_t>(*n, tokens.size()));
        }
        if (tokens.size() < needed) {
          throw IoError(path, "PLY line " + std::to_string(lines.line_number()) + ": " +
                                  std::to_string(tokens.size()) + " values, the '" + e.name +
                                  "' record needs " + std::to_string(needed));
        }
      }
    }
    return;
  }

  const bool big_endian = *format == PlyFormat::BinaryBigEndian;
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  uint64_t pos = lines.position();
  const uint64_t end = bytes.size();
  for (const PlyElement& e : elements) {
    const bool fixed = std::none_of(e.properties.begin(), e.properties.end(),
                                    [](const PlyProperty& p) { return p.is_list; });
    if (fixed) {
      uint64_t record_size = 0;
      for (const PlyProperty& p : e.properties) record_size += static_cast<uint64_t>(p.size);
      if (record_size == 0) continue;
      const uint64_t available = (end - pos) / record_size;
      if (available < e.count) throw truncated(e, available);
      pos += e.count * record_size;
      continue;
    }
    // Each record holds at least one list length, so this loop ends within the file.
    for (uint64_t record = 0; record < e.count; ++record) {
      for (const PlyProperty& p : e.properties) {
        if (!p.is_list) {
          if (end - pos < static_cast<uint64_t>(p.size)) throw truncated(e, record);
          pos += static_cast<uint64_t>(p.size);
          continue;
        }
        if (end - pos < static_cast<uint64_t>(p.count_size)) throw truncated(e, record);
        const auto n = ply_list_length(data + pos, p.count_size, p.count_signed, big_endian);
        if (!n) {
          throw IoError(path, "PLY '" + e.name + "' record " + std::to_string(record) +
                                  ": negative list length");
        }
        pos += static_cast<uint64_t>(p.count_size);
        if ((end - pos) / static_cast<uint64_t>(p.size) < *n) throw truncated(e, record);
        pos += *n * static_cast<uint64_t>(p.size);
      }
    }
  }
}

// ---------------------------------------------------------------------------------------
// OFF: Assimp reads the header as tokens (skipping '#' comment lines), then exactly one
// vertex per line and one face per line, skipping empty lines only. This mirrors that
// reading and checks what Assimp would silently change.

void check_off(const std::string& path, const std::string& bytes) {
  // Assimp's text buffer ends at the first NUL.
  const std::string_view text(bytes.data(), std::min(bytes.size(), bytes.find('\0')));
  size_t pos = 0;
  // Next header token, skipping white space and comment lines.
  const auto next_token = [&text, &pos]() -> std::string_view {
    while (pos < text.size()) {
      const char c = text[pos];
      if (c == '#') {
        pos = std::min(text.size(), text.find_first_of("\r\n", pos));
      } else if (std::isspace(static_cast<unsigned char>(c))) {
        ++pos;
      } else {
        break;
      }
    }
    const size_t begin = pos;
    while (pos < text.size() && !std::isspace(static_cast<unsigned char>(text[pos])) &&
           text[pos] != '#') {
      ++pos;
    }
    return text.substr(begin, pos - begin);
  };

  std::string_view token = next_token();
  int per_vertex = 3;  // tokens Assimp reads from each vertex line
  bool keyword = false;
  if (token.size() >= 3 && token.substr(token.size() - 3) == "OFF") {
    keyword = true;
    std::string_view prefix = token.substr(0, token.size() - 3);
    const auto take = [&prefix](std::string_view p) {
      if (prefix.substr(0, p.size()) != p) return false;
      prefix.remove_prefix(p.size());
      return true;
    };
    if (take("ST")) per_vertex += 2;
    take("C");  // colours are optional per line
    if (take("N")) per_vertex += 3;
    if (take("4")) per_vertex += 1;
    if (take("n")) {
      const auto dimension = parse_count(next_token());
      if (!dimension || *dimension > 3) throw IoError(path, "OFF: unsupported vertex dimension");
      per_vertex += static_cast<int>(*dimension) - 3;
    }
    if (!prefix.empty()) throw IoError(path, "OFF: unknown header keyword '" + std::string(token) + "'");
    token = next_token();
  }
  const auto vertex_count = parse_count(token);
  const auto face_count = parse_count(next_token());
  const auto edge_count = parse_count(next_token());
  if (!vertex_count || !face_count || !edge_count) {
    throw IoError(path, keyword ? "OFF: expected vertex, face and edge counts after 'OFF'"
                                : "not an OFF file (no 'OFF' keyword or counts)");
  }
  if (*vertex_count == 0 || *face_count == 0) throw IoError(path, "contains no triangles");
  if (*vertex_count > static_cast<uint64_t>(std::numeric_limits<int32_t>::max())) {
    throw IoError(path, "OFF: too many vertices (" + std::to_string(*vertex_count) + ")");
  }
  // Assimp starts the first vertex line at the next token, past any comment lines.
  while (pos < text.size() && (std::isspace(static_cast<unsigned char>(text[pos])) || text[pos] == '#')) {
    if (text[pos] == '#') {
      pos = std::min(text.size(), text.find_first_of("\r\n", pos));
    } else {
      ++pos;
    }
  }

  // Assimp copies each line into a 4096-byte buffer, writing its terminator one past the
  // end for a line of 4096 characters or more.
  constexpr size_t kMaxLine = 4095;
  LineReader lines(text, pos);
  int64_t line_number = 0;
  const auto next_line = [&]() -> std::string_view {
    std::optional<std::string_view> line;
    do {
      line = lines.next();
    } while (line && line->empty());
    ++line_number;
    if (!line) {
      throw IoError(path, "truncated OFF data: the header declares " + std::to_string(*vertex_count) +
                              " vertices and " + std::to_string(*face_count) +
                              " faces, the file ends after " + std::to_string(line_number - 1) +
                              " of them");
    }
    if (line->size() > kMaxLine) {
      throw IoError(path, "OFF data line " + std::to_string(line_number) + " is longer than " +
                              std::to_string(kMaxLine) + " characters");
    }
    return *line;
  };
  for (uint64_t v = 0; v < *vertex_count; ++v) {
    const std::string_view line = next_line();
    const auto tokens = split_tokens(line);
    if (tokens.size() < static_cast<size_t>(per_vertex) || tokens[0][0] == '#') {
      throw IoError(path, "OFF vertex " + std::to_string(v) + ": expected " +
                              std::to_string(per_vertex) + " values on its line, found '" +
                              std::string(line.substr(0, 80)) + "'");
    }
  }
  for (uint64_t f = 0; f < *face_count; ++f) {
    const auto tokens = split_tokens(next_line());
    const std::string where = "OFF face " + std::to_string(f) + ": ";
    if (tokens.empty()) throw IoError(path, where + "expected a corner count");
    const std::optional<uint64_t> corners = parse_count(tokens[0]);
    if (!corners) throw IoError(path, where + "expected a corner count");
    if (*corners == 0 || *corners > 9) {
      // Assimp drops such faces without an error.
      throw IoError(path, where + std::to_string(*corners) +
                              " corners (the reader supports 1 to 9 per face)");
    }
    if (tokens.size() < 1 + *corners) throw IoError(path, where + "fewer indices than corners");
    for (uint64_t k = 1; k <= *corners; ++k) {
      const auto index = parse_count(tokens[k]);
      if (!index || *index >= *vertex_count) {
        throw IoError(path, where + "vertex index '" + std::string(tokens[k]) +
                                "' is not in [0, " + std::to_string(*vertex_count) + ")");
      }
    }
  }
}

// ---------------------------------------------------------------------------------------
// STL: Assimp reads a file as binary only when its size is exactly 84 + 50 * (the
// triangle count at byte 80); anything else it parses as ascii, and an ascii parse of a
// cut file returns the facets before the cut without an error. So: a text file starting
// with "solid" must end with "endsolid"; anything else must be a binary STL of exactly
// the size its header declares.

// Binary STL data nearly always holds a NUL or another control character; ascii never.
bool looks_binary(std::string_view bytes) {
  return std::any_of(bytes.begin(), bytes.end(), [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return u < 0x09 || (u > 0x0d && u < 0x20);
  });
}

void check_stl(const std::string& path) {
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(path, ec);
  const std::string head = read_bytes(path, 4096);
  const bool binary = looks_binary(head);
  const size_t start = head.find_first_not_of(" \t\r\n");
  if (!binary && start != std::string::npos && head.compare(start, 5, "solid") == 0) {
    const std::string tail = read_tail(path, size, 1024);
    const size_t last = tail.rfind("endsolid");
    if (last == std::string::npos || tail.find("facet", last) != std::string::npos) {
      throw IoError(path, "truncated ascii STL (it does not end with 'endsolid')");
    }
    return;
  }
  const char* const kind = binary ? "binary STL" : "STL file (not ascii: no 'solid'; as binary";
  const char* const close = binary ? "" : ")";
  if (size < 84) {
    throw IoError(path, std::string(binary ? "truncated " : "not an ") + kind + ": " + std::to_string(size) +
                            " bytes, shorter than the 84-byte header" + close);
  }
  uint64_t count = 0;
  for (int i = 0; i < 4; ++i) {
    count |= static_cast<uint64_t>(static_cast<unsigned char>(head[80 + i])) << (8 * i);
  }
  const uint64_t expected = 84 + 50 * count;
  if (size != expected) {
    throw IoError(path, std::string(binary ? (size < expected ? "truncated or corrupt " : "corrupt ") : "not an ") +
                            kind + ": the header declares " + std::to_string(count) + " triangles, which take " +
                            std::to_string(expected) + " bytes, but the file has " + std::to_string(size) + close);
  }
}

bool looks_like_ply(std::string_view head) {
  return head.substr(0, 3) == "ply" || head.substr(0, 3) == "PLY";
}

// An OFF keyword ([ST][C][N][4][n]OFF) as the first token, past comment lines.
bool looks_like_off(std::string_view head) {
  size_t pos = 0;
  while (pos < head.size()) {
    if (head[pos] == '#') {
      pos = head.find_first_of("\r\n", pos);
      if (pos == std::string_view::npos) return false;
    } else if (std::isspace(static_cast<unsigned char>(head[pos]))) {
      ++pos;
    } else {
      break;
    }
  }
  const std::string_view rest = head.substr(std::min(pos, head.size()));
  const size_t end = rest.find_first_of(" \t\r\n");
  const std::string_view token = rest.substr(0, end);
  return token.size() >= 3 && token.size() <= 9 && token.substr(token.size() - 3) == "OFF";
}

// OBJ is text; random binary data can otherwise parse as a handful of stray lines.
void check_text(const std::string& path, const char* format) {
  const std::string head = read_bytes(path, 65536);
  if (head.find('\0') != std::string::npos) {
    throw IoError(path, std::string("binary data in a text ") + format + " file");
  }
}

// ---------------------------------------------------------------------------------------
// Scene -> TriangleMesh.

// Checks every face of the freshly imported scene and recomputes each mesh's primitive
// type flags from its faces. The flags are Assimp's bookkeeping, not geometry, but the OBJ
// reader leaves LINE unset for two-corner faces (ValidateDataStructure then rejects a valid
// file), and Triangulate aborts the process on an ai_assert when POLYGON is set without a
// polygon face, or when a face has no index (both seen from the ascii PLY reader).
void check_faces(const std::string& path, const aiScene& scene) {
  for (unsigned m = 0; m < scene.mNumMeshes; ++m) {
    aiMesh& mesh = *scene.mMeshes[m];
    if (mesh.mNumVertices > 0 && mesh.mVertices == nullptr) {
      throw IoError(path, "mesh without vertex positions");
    }
    unsigned types = 0;
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices == 0 || face.mIndices == nullptr) {
        throw IoError(path, "invalid mesh data: face " + std::to_string(f) + " has no vertices");
      }
      for (unsigned k = 0; k < face.mNumIndices; ++k) {
        if (face.mIndices[k] >= mesh.mNumVertices) {
          throw IoError(path, "invalid mesh data: face " + std::to_string(f) +
                                  " has a vertex index out of range");
        }
      }
      types |= face.mNumIndices == 1   ? aiPrimitiveType_POINT
               : face.mNumIndices == 2 ? aiPrimitiveType_LINE
               : face.mNumIndices == 3 ? aiPrimitiveType_TRIANGLE
                                       : aiPrimitiveType_POLYGON;
    }
    mesh.mPrimitiveTypes = types;
  }
}

bool is_identity(const aiMatrix4x4& m) {
  return m.IsIdentity();
}

struct Collected {
  std::vector<Vec3> vertices;
  std::vector<std::array<int32_t, 3>> triangles;
  int64_t skipped = 0;
};

void append_mesh(const std::string& path, const aiMesh& mesh, const aiMatrix4x4& transform,
                 Collected& out) {
  int64_t triangle_faces = 0;
  for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
    const unsigned n = mesh.mFaces[f].mNumIndices;
    if (n == 3) {
      ++triangle_faces;
    } else if (n < 3) {
      ++out.skipped;
    } else {
      throw IoError(path, "a polygon with " + std::to_string(n) + " corners was not triangulated");
    }
  }
  if (triangle_faces == 0) return;

  const size_t base = out.vertices.size();
  if (base + mesh.mNumVertices > static_cast<size_t>(std::numeric_limits<int32_t>::max())) {
    throw IoError(path, "too many vertices for 32-bit indices");
  }
  const bool identity = is_identity(transform);
  double m[3][4];
  for (unsigned r = 0; r < 3; ++r) {
    for (unsigned c = 0; c < 4; ++c) m[r][c] = static_cast<double>(transform[r][c]);
  }
  for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
    const aiVector3D& p = mesh.mVertices[v];
    const Vec3 q{static_cast<double>(p.x), static_cast<double>(p.y), static_cast<double>(p.z)};
    if (identity) {
      out.vertices.push_back(q);
    } else {
      out.vertices.push_back({m[0][0] * q.x + m[0][1] * q.y + m[0][2] * q.z + m[0][3],
                              m[1][0] * q.x + m[1][1] * q.y + m[1][2] * q.z + m[1][3],
                              m[2][0] * q.x + m[2][1] * q.y + m[2][2] * q.z + m[2][3]});
    }
  }
  // A mirroring node transform turns outward normals inward; undo it on the winding.
  const bool mirrored = !identity && transform.Determinant() < 0;
  for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
    const aiFace& face = mesh.mFaces[f];
    if (face.mNumIndices != 3) continue;
    std::array<int32_t, 3> tri{};
    for (int k = 0; k < 3; ++k) {
      const unsigned index = face.mIndices[k];
      if (index >= mesh.mNumVertices) throw IoError(path, "face index out of range");
      tri[k] = static_cast<int32_t>(base + index);
    }
    if (mirrored) std::swap(tri[1], tri[2]);
    out.triangles.push_back(tri);
  }
}

// Every mesh instance of the node graph, depth first in file order, with its transform.
// Meshes that no node references (possible in a few formats) are taken untransformed.
Collected collect(const std::string& path, const aiScene& scene) {
  Collected out;
  std::vector<bool> used(scene.mNumMeshes, false);
  if (scene.mRootNode != nullptr) {
    struct Item {
      const aiNode* node;
      aiMatrix4x4 transform;
    };
    std::vector<Item> stack = {{scene.mRootNode, scene.mRootNode->mTransformation}};
    while (!stack.empty()) {
      const Item item = stack.back();
      stack.pop_back();
      for (unsigned i = 0; i < item.node->mNumMeshes; ++i) {
        const unsigned index = item.node->mMeshes[i];
        if (index >= scene.mNumMeshes) throw IoError(path, "node references a missing mesh");
        used[index] = true;
        append_mesh(path, *scene.mMeshes[index], item.transform, out);
      }
      // Pushed in reverse so that children come off the stack in order.
      for (unsigned i = item.node->mNumChildren; i-- > 0;) {
        const aiNode* child = item.node->mChildren[i];
        stack.push_back({child, item.transform * child->mTransformation});
      }
    }
  }
  for (unsigned i = 0; i < scene.mNumMeshes; ++i) {
    if (!used[i]) append_mesh(path, *scene.mMeshes[i], aiMatrix4x4(), out);
  }
  return out;
}

// Exact-coordinate welding. -0.0 and 0.0 compare equal and are merged; non-finite
// vertices are never merged (NaN equals nothing), so validate_mesh still sees them.
struct CoordinateKey {
  double x, y, z;
  bool operator==(const CoordinateKey& o) const { return x == o.x && y == o.y && z == o.z; }
};

struct CoordinateHash {
  size_t operator()(const CoordinateKey& k) const {
    const auto bits = [](double d) {
      uint64_t u;
      std::memcpy(&u, &d, sizeof u);
      return u;
    };
    uint64_t h = bits(k.x) * 0x9E3779B97F4A7C15ull;
    h ^= bits(k.y) + 0x7F4A7C159E3779B9ull + (h << 6) + (h >> 2);
    h ^= bits(k.z) + 0x94D049BB133111EBull + (h << 6) + (h >> 2);
    return static_cast<size_t>(h ^ (h >> 31));
  }
};

int64_t weld(TriangleMesh& mesh) {
  std::unordered_map<CoordinateKey, int32_t, CoordinateHash> first;
  first.reserve(mesh.vertices.size());
  std::vector<int32_t> remap(mesh.vertices.size());
  std::vector<Vec3> kept;
  kept.reserve(mesh.vertices.size());
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    const Vec3& p = mesh.vertices[v];
    const auto next = static_cast<int32_t>(kept.size());
    if (!is_finite(p)) {
      remap[v] = next;
      kept.push_back(p);
      continue;
    }
    // Adding +0.0 turns -0.0 into +0.0, so both hash alike.
    const auto [it, inserted] = first.try_emplace({p.x + 0.0, p.y + 0.0, p.z + 0.0}, next);
    remap[v] = it->second;
    if (inserted) kept.push_back(p);
  }
  const auto welded = static_cast<int64_t>(mesh.vertices.size() - kept.size());
  for (auto& tri : mesh.triangles) {
    for (int32_t& v : tri) v = remap[v];
  }
  mesh.vertices = std::move(kept);
  return welded;
}

}  // namespace

ReadMeshResult read_mesh(const std::string& path, const ReadMeshOptions& options) {
  check_file(path);
  ReadMeshResult result;
  result.format = lower_extension(path);
  if (result.format == "ply") {
    check_ply(path, read_all(path));
  } else if (result.format == "off") {
    check_off(path, read_all(path));
  } else if (result.format == "stl") {
    check_stl(path);
  } else if (result.format == "obj") {
    check_text(path, "OBJ");
  } else {
    // Under another extension Assimp picks the reader from the content, so the same
    // formats need the same checks.
    const std::string head = read_bytes(path, 256);
    if (looks_like_ply(head)) {
      check_ply(path, read_all(path));
    } else if (looks_like_off(head)) {
      check_off(path, read_all(path));
    }
  }

  Assimp::Importer importer;
  // Bones-only formats would otherwise get a made-up skeleton mesh.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_NO_SKELETON_MESHES, true);
  const aiScene* scene = importer.ReadFile(path, 0);
  if (scene == nullptr) {
    throw IoError(path, std::string("not readable as a mesh: ") + importer.GetErrorString());
  }
  const bool any_face = std::any_of(scene->mMeshes, scene->mMeshes + scene->mNumMeshes,
                                    [](const aiMesh* m) { return m->mNumFaces > 0; });
  if (!any_face) throw IoError(path, "contains no triangles");
  check_faces(path, *scene);
  // Assimp's own consistency check, before any step that trusts the data.
  scene = importer.ApplyPostProcessing(aiProcess_ValidateDataStructure);
  if (scene == nullptr) {
    throw IoError(path, std::string("invalid mesh data: ") + importer.GetErrorString());
  }
  // Not JoinIdenticalVertices: it keeps corners apart whose normals or UVs differ, which
  // leaves OBJ files with per-corner `vt` open; exact welding below does it by position.
  // Not FindDegenerates or other repairs: validate_mesh() reports, it does not fix.
  scene = importer.ApplyPostProcessing(aiProcess_Triangulate | aiProcess_SortByPType);
  if (scene == nullptr) {
    throw IoError(path, std::string("could not triangulate: ") + importer.GetErrorString());
  }

  Collected collected = collect(path, *scene);
  result.skipped_primitives = collected.skipped;
  if (collected.triangles.empty()) {
    throw IoError(path, collected.skipped > 0 ? "contains no triangles, only " +
                                                    std::to_string(collected.skipped) +
                                                    " points or line segments"
                                              : std::string("contains no triangles"));
  }
  result.mesh.vertices = std::move(collected.vertices);
  result.mesh.triangles = std::move(collected.triangles);
  if (options.weld_duplicate_vertices) result.welded_vertices = weld(result.mesh);
  return result;
}

}  // namespace medial
