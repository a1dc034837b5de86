#pragma once
// Reserving address space for result vectors that grow by one element per probe. A reserved but
// unwritten std::vector buffer costs no physical memory on Linux (pages are mapped on first write), so
// reserving generously removes std::vector's growth copies and the transient 2-3x footprint while a
// large buffer is reallocated; asking for transparent huge pages on it makes first writes fault once
// per 2 MB instead of once per 4 KB. Both are optimisations only: failure leaves the vector as it was.
#include <sys/mman.h>

#include <cstdint>
#include <new>
#include <vector>

namespace csfa::internal {

template <class T>
void reserveAddressSpace(std::vector<T>& v, std::size_t count) {
  if (count <= v.capacity()) return;
  try {
    v.reserve(count);
  } catch (const std::bad_alloc&) {
    return;
  }
#ifdef MADV_HUGEPAGE
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  const auto begin = reinterpret_cast<std::uintptr_t>(v.data());
  const std::uintptr_t end = begin + v.capacity() * sizeof(T);
  const std::uintptr_t first = (begin + kHuge - 1) & ~(kHuge - 1), last = end & ~(kHuge - 1);
  if (last > first) ::madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
#endif
}

}  // namespace csfa::internal
