#ifndef PDM_CORE_LARGE_VECTOR_HPP
#define PDM_CORE_LARGE_VECTOR_HPP
// LargeVector<T>: std::vector for the big per-diagram arrays (cells,
// adjacency, circumcenters, measures, facets). Blocks of 4 MiB and more are
// 2 MiB-aligned and advised to use transparent huge pages (Linux, THP in
// "madvise" mode, Debian's default), so that filling fresh memory costs one
// page fault per 2 MiB instead of one per 4 KiB. A diagram of 10^6 sites
// touches a few GB of fresh memory; on virtual machines, where a page fault
// costs microseconds, this halves the time of a build from scratch. Freed
// blocks are kept for reuse by size (detail::LargeBlockCache, at most 1 GiB).
#include <cstddef>
#include <cstdlib>
#include <mutex>
#include <new>
#include <vector>
#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace pdm {

namespace detail {
constexpr std::size_t huge_page = std::size_t(2) << 20;
constexpr std::size_t large_block = std::size_t(4) << 20;  ///< smaller blocks use the ordinary heap
inline std::size_t large_rounded(std::size_t bytes) { return (bytes + huge_page - 1) / huge_page * huge_page; }

/// Freed large blocks kept for reuse, by rounded size: a solver measures its
/// diagram on every Newton step into fresh arrays of the same sizes (~100 MB
/// at 10^6 cells), and a reused block costs neither page faults nor the
/// kernel's zeroing of fresh pages. At most 16 blocks and 1 GiB are kept
/// (the oldest are released first); thread-safe.
class LargeBlockCache {
 public:
  LargeBlockCache() { blocks_.reserve(max_blocks); }  // give() never allocates
  void* take(std::size_t rounded) {
    const std::lock_guard<std::mutex> lock(mutex_);
    for (std::size_t k = blocks_.size(); k-- > 0;)
      if (blocks_[k].bytes == rounded) {
        void* p = blocks_[k].pointer;
        blocks_.erase(blocks_.begin() + std::ptrdiff_t(k));
        bytes_ -= rounded;
        return p;
      }
    return nullptr;
  }
  void give(void* p, std::size_t rounded) {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (rounded > max_bytes) return std::free(p);
    while (!blocks_.empty() && (blocks_.size() >= max_blocks || bytes_ + rounded > max_bytes)) {
      std::free(blocks_.front().pointer);
      bytes_ -= blocks_.front().bytes;
      blocks_.erase(blocks_.begin());
    }
    blocks_.push_back({p, rounded});
    bytes_ += rounded;
  }
  /// The process's cache (never destroyed: blocks may be freed during static destruction).
  static LargeBlockCache& instance() {
    static LargeBlockCache* cache = new LargeBlockCache;
    return *cache;
  }

 private:
  static constexpr std::size_t max_blocks = 16, max_bytes = std::size_t(1) << 30;
  struct Block {
    void* pointer;
    std::size_t bytes;
  };
  std::mutex mutex_;
  std::vector<Block> blocks_;
  std::size_t bytes_ = 0;
};

/// A block of at least large_block bytes on transparent huge pages (nullptr
/// if out of memory), a cached one when it has the same rounded size; release
/// it with large_free.
inline void* large_malloc(std::size_t bytes) noexcept {
  const std::size_t rounded = large_rounded(bytes);
  if (void* cached = LargeBlockCache::instance().take(rounded)) return cached;
  void* p = std::aligned_alloc(huge_page, rounded);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (p) madvise(p, rounded, MADV_HUGEPAGE);  // advice only: failure changes nothing
#endif
  return p;
}
inline void large_free(void* p, std::size_t bytes) noexcept { LargeBlockCache::instance().give(p, large_rounded(bytes)); }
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
      detail::large_free(p, n * sizeof(T));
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
