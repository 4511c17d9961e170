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
  const fs::path target(path);
  if (path.empty()) throw IoError(path, "empty output path");
  std::error_code ec;
  if (fs::is_directory(target, ec)) throw IoError(path, "is a directory");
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
