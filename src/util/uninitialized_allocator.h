// An allocator for std::vector whose resize() leaves new elements of trivial types
// uninitialised, so that the parallel loop that fills a large array is also the first to
// touch its pages: value-initialising it first zeroes every page on one thread (178 MB of
// BVH lanes and 63 MB of half-edges at 1.3 M triangles, a serial tenth of the setup).
#pragma once

#include <memory>
#include <new>
#include <utility>

namespace medial::detail {

template <class T>
struct UninitializedAllocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = UninitializedAllocator<U>;
  };
  UninitializedAllocator() = default;
  template <class U>
  UninitializedAllocator(const UninitializedAllocator<U>&) noexcept {}

  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    if constexpr (sizeof...(Args) == 0) {
      ::new (static_cast<void*>(p)) U;  // default-initialised: nothing for trivial types
    } else {
      ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
  }
};

}  // namespace medial::detail
