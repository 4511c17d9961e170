// Finds and loads the level-set module (libmedial_level_set.so) on first use; see level_set.h.
#include <dlfcn.h>

#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "reconstruct/level_set.h"

namespace medial::detail {
namespace {

// The directory of libmedial.so, the file that holds this code: the module is built and
// installed beside it.
std::string own_directory() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&level_set_backend), &info) == 0 || info.dli_fname == nullptr) return {};
  const std::string path = info.dli_fname;
  const size_t slash = path.rfind('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

const LevelSetBackend* load() {
  std::vector<std::string> candidates;
  if (const char* path = std::getenv("MEDIAL_LEVEL_SET_MODULE"); path != nullptr && *path != '\0') {
    candidates.push_back(path);  // an explicit choice is the only one tried
  } else {
    const std::string dir = own_directory();
    if (!dir.empty()) candidates.push_back(dir + kLevelSetModuleName);
    candidates.push_back(kLevelSetModuleName);  // the loader's search path
  }
  std::string tried;
  for (const std::string& file : candidates) {
    // RTLD_LOCAL: OpenVDB's symbols stay out of the process's global scope.
    void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      const char* why = dlerror();  // names the file
      tried += "\n  " + (why != nullptr ? std::string(why) : file + ": not loadable");
      continue;
    }
    auto entry = reinterpret_cast<LevelSetEntry>(dlsym(handle, kLevelSetEntryName));
    const LevelSetBackend* backend = entry != nullptr ? entry(kLevelSetAbi) : nullptr;
    if (backend != nullptr) return backend;  // never unloaded: OpenVDB stays for the process
    tried += "\n  " + file + ": " +
             (entry == nullptr ? std::string("no ") + kLevelSetEntryName
                               : std::string("built for another medial"));
    dlclose(handle);
  }
  throw std::runtime_error(std::string("the union of spheres needs ") + kLevelSetModuleName +
                           " (OpenVDB), which could not be loaded; tried:" + tried +
                           "\n  (set MEDIAL_LEVEL_SET_MODULE to its path)");
}

}  // namespace

const LevelSetBackend& level_set_backend() {
  // Not call_once with a cached exception: a failed load is retried, and reports again.
  static std::mutex mutex;
  static const LevelSetBackend* backend = nullptr;
  const std::lock_guard<std::mutex> lock(mutex);
  if (backend == nullptr) backend = load();
  return *backend;
}

}  // namespace medial::detail
