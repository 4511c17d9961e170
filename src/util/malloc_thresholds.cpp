#include "util/malloc_thresholds.h"

#include <cstdlib>
#include <mutex>

namespace medial::detail {

void raise_malloc_thresholds_once() {
#if defined(__GLIBC__)
  static std::once_flag once;
  std::call_once(once, [] {
    // glibc adjusts when the freed chunk (the request, its header, rounded to pages) is at
    // most DEFAULT_MMAP_THRESHOLD_MAX, 32 MB with 64-bit longs: 64 KB below it fits.
    constexpr std::size_t kBytes = (std::size_t{32} << 20) - (std::size_t{64} << 10);
    void* volatile block = std::malloc(kBytes);  // volatile: the pair is not elided
    std::free(block);
  });
#endif
}

}  // namespace medial::detail
