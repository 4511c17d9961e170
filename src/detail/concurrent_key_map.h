// Internal: a fixed-capacity map from 64-bit keys to per-key state that threads reach
// concurrently, so that work shared by neighbouring tasks (a lattice point on the face of
// two blocks) is done by one of them. Which thread reaches a key first varies from run to
// run; the set of keys does not, so work whose result depends only on the key stays
// deterministic. Key and state share a slot: one cache line visit per access.
#pragma once

#include <tbb/enumerable_thread_specific.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace medial::detail {

// Value: its value-initialised (zeroed) state is the empty state, which clear() restores
// (not thread-safe); its members are thread-safe.
template <typename Value>
class ConcurrentKeyMap {
 public:
  // Empties the map, with room for `max_keys` distinct keys (open addressing at load
  // factor 1/2 at most). Clears only the slots used since the last reset (a caller's bound
  // is loose: the lattice's is 27 points a block where about 9 are distinct, and clearing
  // the whole table was serial time between batches). Not thread-safe.
  void reset(size_t max_keys) {
    size_t capacity = 16;
    while (capacity < 2 * max_keys) capacity *= 2;
    if (capacity > capacity_) {
      slots_ = std::make_unique<Slot[]>(capacity);  // value-initialised: empty
      capacity_ = capacity;
      for (std::vector<size_t>& used : used_) used.clear();
      return;
    }
    for (std::vector<size_t>& used : used_) {
      for (const size_t i : used) {
        slots_[i].key.store(0, std::memory_order_relaxed);
        slots_[i].value.clear();
      }
      used.clear();
    }
  }

  // Starts loading the key's first probe slot (a likely cache miss) ahead of operator[].
  void prefetch(uint64_t key) const { __builtin_prefetch(&slots_[static_cast<size_t>(mix(key)) & (capacity_ - 1)], 1); }

  // The key's state, or null if no call inserted it. Thread-safe against other finds; a
  // find concurrent with inserts may miss a key being inserted.
  const Value* find(uint64_t key) const {
    const uint64_t stored = key + 1;
    const size_t mask = capacity_ - 1;
    for (size_t i = static_cast<size_t>(mix(key)) & mask;; i = (i + 1) & mask) {
      const uint64_t seen = slots_[i].key.load(std::memory_order_relaxed);
      if (seen == stored) return &slots_[i].value;
      if (seen == 0) return nullptr;
    }
  }

  // The key's state, inserted cleared on first use. At most max_keys distinct keys between
  // resets; key ~0 is reserved.
  Value& operator[](uint64_t key) {
    const uint64_t stored = key + 1;  // 0 marks an empty slot
    const size_t mask = capacity_ - 1;
    for (size_t i = static_cast<size_t>(mix(key)) & mask;; i = (i + 1) & mask) {
      uint64_t seen = slots_[i].key.load(std::memory_order_relaxed);
      // On failure the exchange loads the key another thread stored first.
      if (seen == 0 && slots_[i].key.compare_exchange_strong(seen, stored, std::memory_order_relaxed)) {
        used_.local().push_back(i);
        return slots_[i].value;
      }
      if (seen == stored) return slots_[i].value;
    }
  }

 private:
  struct Slot {
    std::atomic<uint64_t> key;
    Value value;
  };

  // splitmix64's finaliser: neighbouring lattice keys differ in few bits.
  static uint64_t mix(uint64_t x) {
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
  }

  std::unique_ptr<Slot[]> slots_;
  size_t capacity_ = 0;
  tbb::enumerable_thread_specific<std::vector<size_t>> used_;  // slots filled, per thread
};

}  // namespace medial::detail
