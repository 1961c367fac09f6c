// Internal: a std::vector whose data starts on a 64-byte cache line. malloc aligns large blocks
// to 16 bytes only, so that every 64-byte vector load or store of a kernel would span two cache
// lines (the Winograd layers of the network: 88-89 against 97-98 ms on an AVX-512 Zen 5).
// Transparent huge pages for the Winograd weights were measured too: no gain on the detector,
// 4.4 MB more peak RSS.
#pragma once

#include <cstddef>
#include <new>
#include <vector>

namespace monolss::detect {

template <class T>
struct AlignedAllocator {
  using value_type = T;
  static constexpr std::align_val_t kAlignment{64};
  AlignedAllocator() = default;
  template <class U>
  AlignedAllocator(const AlignedAllocator<U>&) {}
  T* allocate(std::size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), kAlignment)); }
  void deallocate(T* data, std::size_t) { ::operator delete(data, kAlignment); }
  template <class U>
  bool operator==(const AlignedAllocator<U>&) const { return true; }
  template <class U>
  bool operator!=(const AlignedAllocator<U>&) const { return false; }
};

template <class T>
using AlignedVector = std::vector<T, AlignedAllocator<T>>;

}  // namespace monolss::detect
