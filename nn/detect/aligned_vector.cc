#include "monolss/nn/detect/internal/aligned_vector.h"

#include <sys/mman.h>

#include <new>

namespace monolss::detect {
namespace {

constexpr std::size_t kHugePage = std::size_t{2} << 20;

std::align_val_t AlignmentOf(std::size_t bytes) { return std::align_val_t{bytes >= 2 * kHugePage ? kHugePage : 64}; }

}  // namespace

void* AllocateAligned(std::size_t bytes) {
  void* data = ::operator new(bytes, AlignmentOf(bytes));
  // Only the whole pages: a huge page past the end would be resident memory nobody uses. The
  // kernel may ignore the advice (transparent huge pages off); nothing depends on it.
  if (bytes >= 2 * kHugePage) madvise(data, bytes / kHugePage * kHugePage, MADV_HUGEPAGE);
  return data;
}

void FreeAligned(void* data, std::size_t bytes) { ::operator delete(data, AlignmentOf(bytes)); }

}  // namespace monolss::detect
