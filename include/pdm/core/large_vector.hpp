#ifndef PDM_CORE_LARGE_VECTOR_HPP
#define PDM_CORE_LARGE_VECTOR_HPP
// LargeVector<T>: std::vector for the big per-diagram arrays (cells,
// adjacency, circumcenters, measures, facets). Blocks of 4 MiB and more are
// 2 MiB-aligned and advised to use transparent huge pages (Linux, THP in
// "madvise" mode, Debian's default), so that filling fresh memory costs one
// page fault per 2 MiB instead of one per 4 KiB. A diagram of 10^6 sites
// touches a few GB of fresh memory; on virtual machines, where a page fault
// costs microseconds, this halves the time of a build from scratch.
#include <cstddef>
#include <cstdlib>
#include <new>
#include <vector>
#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace pdm {

namespace detail {
constexpr std::size_t huge_page = std::size_t(2) << 20;
constexpr std::size_t large_block = std::size_t(4) << 20;  ///< smaller blocks use the ordinary heap
/// A block of at least large_block bytes on transparent huge pages (nullptr
/// if out of memory); release it with std::free.
inline void* large_malloc(std::size_t bytes) noexcept {
  const std::size_t rounded = (bytes + huge_page - 1) / huge_page * huge_page;
  void* p = std::aligned_alloc(huge_page, rounded);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (p) madvise(p, rounded, MADV_HUGEPAGE);  // advice only: failure changes nothing
#endif
  return p;
}
}  // namespace detail

template <class T>
struct LargeAllocator {
  using value_type = T;

  LargeAllocator() noexcept = default;
  template <class U>
  LargeAllocator(const LargeAllocator<U>&) noexcept {}

  T* allocate(std::size_t n) {
    const std::size_t bytes = n * sizeof(T);
    if (bytes < detail::large_block) return static_cast<T*>(::operator new(bytes, std::align_val_t(alignof(T))));
    void* p = detail::large_malloc(bytes);
    if (!p) throw std::bad_alloc();
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t n) noexcept {
    if (n * sizeof(T) < detail::large_block)
      ::operator delete(p, std::align_val_t(alignof(T)));
    else
      std::free(p);
  }
  template <class U>
  bool operator==(const LargeAllocator<U>&) const noexcept {
    return true;
  }
};

template <class T>
using LargeVector = std::vector<T, LargeAllocator<T>>;

}  // namespace pdm

#endif  // PDM_CORE_LARGE_VECTOR_HPP
