// LargeVector: large blocks are 2 MiB-aligned, and a freed block is reused by
// the next allocation of the same rounded size (detail::LargeBlockCache), up
// to the cache's limits; small vectors (the ordinary heap) behave as usual.
#include <gtest/gtest.h>

#include <cstdint>

#include "pdm/core/large_vector.hpp"

namespace {
constexpr std::size_t mib = std::size_t(1) << 20;
std::uintptr_t address(const void* p) { return reinterpret_cast<std::uintptr_t>(p); }
}  // namespace

TEST(LargeVector, LargeBlocksAreHugePageAligned) {
  pdm::LargeVector<double> v(6 * mib / sizeof(double), 1.5);
  EXPECT_EQ(address(v.data()) % pdm::detail::huge_page, 0u);
  EXPECT_EQ(v.front(), 1.5);
  EXPECT_EQ(v.back(), 1.5);
}

TEST(LargeVector, AFreedBlockServesTheNextOfTheSameRoundedSize) {
  const void* first = nullptr;
  {
    pdm::LargeVector<double> v(10 * mib / sizeof(double));
    first = v.data();
  }
  // 10 MiB - 8 bytes rounds to the same 10 MiB block
  pdm::LargeVector<double> w(10 * mib / sizeof(double) - 1, 2.0);
  EXPECT_EQ(static_cast<const void*>(w.data()), first);
  EXPECT_EQ(w[123], 2.0);  // the vector's own initialisation, not the old contents
  // the block is in use: an allocation of the same size gets another one
  pdm::LargeVector<double> x(10 * mib / sizeof(double));
  EXPECT_NE(static_cast<const void*>(x.data()), first);
}

TEST(LargeVector, TheCacheKeepsAtMostItsLimit) {
  auto& cache = pdm::detail::LargeBlockCache::instance();
  // 20 freed blocks of 6 MiB: at most 16 are kept, the oldest released first
  std::vector<const void*> freed;
  {
    std::vector<pdm::LargeVector<char>> blocks;
    for (int k = 0; k < 20; ++k) blocks.emplace_back(6 * mib);
    for (const auto& b : blocks) freed.push_back(b.data());
  }
  int reused = 0;
  std::vector<void*> taken;
  while (void* p = cache.take(6 * mib)) taken.push_back(p);
  for (void* p : taken) {
    for (std::size_t k = 0; k < freed.size(); ++k)
      if (p == freed[k]) {
        ++reused;
        EXPECT_GE(k, 4u) << "the oldest freed blocks go first";
      }
    std::free(p);
  }
  EXPECT_EQ(reused, 16);
  // a block larger than the whole cache is released at once
  {
    pdm::LargeVector<char> huge;
    huge.reserve((std::size_t(1) << 30) + 1);  // allocated, never touched
  }
  EXPECT_EQ(cache.take(pdm::detail::large_rounded((std::size_t(1) << 30) + 1)), nullptr);
}

TEST(LargeVector, SmallVectorsKeepTheirContentsUpToTheThreshold) {
  pdm::LargeVector<int> v(100, 7);
  EXPECT_EQ(v[99], 7);
  v.resize(3 * mib / sizeof(int));  // still below the 4 MiB threshold
  EXPECT_EQ(v[0], 7);
}
