// Exceptions thrown at the library's API boundary.
//
// The CLI maps them to exit codes: InvalidInputError -> 2, IoError -> 3,
// NumericalError and anything else -> 4 (usage errors are 1, found by the CLI).
// Messages name the offending element and count, never a source file.
#pragma once

#include <stdexcept>
#include <string>

namespace medial {

// The input breaks a documented precondition: an open or non-manifold mesh, a
// negative tolerance, an options field out of range.
class InvalidInputError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// A file could not be read or written: missing, empty, truncated, not a mesh.
class IoError : public std::runtime_error {
 public:
  IoError(std::string path, const std::string& what)
      : std::runtime_error(path + ": " + what), path_(std::move(path)) {}
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// A computation met a state that valid input should never produce.
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace medial
