// Internal: a std::vector whose data starts on a 64-byte cache line. malloc aligns large blocks
// to 16 bytes only, so that every 64-byte vector load or store of a kernel spans two cache
// lines. Buffers of several MB (the Winograd weights, streamed from memory by every inference)
// start on a 2 MB boundary, their whole 2 MB pages marked for transparent huge pages: 512 times
// fewer TLB entries for the same stream. This is advice about the buffer's own pages only.
#pragma once

#include <cstddef>
#include <vector>

namespace monolss::detect {

void* AllocateAligned(std::size_t bytes);
void FreeAligned(void* data, std::size_t bytes);

template <class T>
struct AlignedAllocator {
  using value_type = T;
  AlignedAllocator() = default;
  template <class U>
  AlignedAllocator(const AlignedAllocator<U>&) {}
  T* allocate(std::size_t n) { return static_cast<T*>(AllocateAligned(n * sizeof(T))); }
  void deallocate(T* data, std::size_t n) { FreeAligned(data, n * sizeof(T)); }
  template <class U>
  bool operator==(const AlignedAllocator<U>&) const { return true; }
  template <class U>
  bool operator!=(const AlignedAllocator<U>&) const { return false; }
};

template <class T>
using AlignedVector = std::vector<T, AlignedAllocator<T>>;

}  // namespace monolss::detect
