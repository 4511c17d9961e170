#include "medial/output/atomic_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "medial/errors.h"

namespace medial {

void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  namespace fs = std::filesystem;
  if (path.empty()) throw IoError(path, "empty output path");
  std::error_code ec;
  fs::path target(path);
  const bool special = path.rfind("/dev/", 0) == 0 || path.rfind("/proc/", 0) == 0;
  // Write through a symlink to the file it names, not over the link.
  if (!special && fs::is_symlink(target, ec)) {
    const fs::path real = fs::read_symlink(target, ec);
    if (!ec) target = real.is_relative() ? target.parent_path() / real : real;
  }
  if (fs::is_directory(target, ec)) throw IoError(path, "is a directory");
  if (special || (fs::exists(target, ec) && !fs::is_regular_file(target, ec))) {
    // A device or a pipe (/dev/stdout, a fifo): there is nothing to replace atomically.
    std::ofstream out(target, std::ios::binary);
    if (!out) throw IoError(path, std::string("cannot open: ") + std::strerror(errno));
    write(out);
    out.flush();
    if (!out) throw IoError(path, "write failed");
    return;
  }
  const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
  if (!fs::is_directory(folder, ec)) throw IoError(path, "the folder " + folder.string() + " does not exist");
  // The process id keeps concurrent runs that write the same output apart.
  const fs::path temp = folder / ("." + target.filename().string() + ".tmp-" + std::to_string(getpid()));
  try {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) throw IoError(path, std::string("cannot create a file in ") + folder.string() + ": " + std::strerror(errno));
    write(out);
    out.flush();
    if (!out) throw IoError(path, "write failed (disk full?)");
    out.close();
    if (out.fail()) throw IoError(path, "closing the file failed");
    fs::rename(temp, target, ec);
    if (ec) throw IoError(path, "cannot rename the temporary file: " + ec.message());
  } catch (...) {
    fs::remove(temp, ec);
    throw;
  }
}

}  // namespace medial
