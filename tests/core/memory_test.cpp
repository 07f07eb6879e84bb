#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <thread>
#include <vector>

#include "fvg/core/memory.h"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace fvg {
namespace {

// A buffer of the size of a view's tables comes from the heap, not a mapping of its own, and its
// memory stays in the process once freed (the next set-up reuses it without page faults).
TEST(Memory, FreedBuffersStayInTheProcess) {
#if !defined(__GLIBC__)
  GTEST_SKIP() << "RetainFreedMemory tunes glibc's malloc; this C library is another";
#else
  if (kSanitizerAllocator) GTEST_SKIP() << "a sanitizer's allocator replaces malloc";
  if (!RetainFreedMemory()) GTEST_SKIP() << "FVG_KEEP_MALLOC_DEFAULTS is set";
  constexpr std::size_t kBytes = 8u << 20;  // glibc's default maps blocks this large on their own
  const struct mallinfo2 before = mallinfo2();
  void* block = std::malloc(kBytes);
  ASSERT_NE(block, nullptr);
  std::memset(block, 1, kBytes);
  const struct mallinfo2 during = mallinfo2();
  EXPECT_EQ(during.hblkhd, before.hblkhd) << "the 8 MB block was mapped on its own";
  EXPECT_GE(during.arena, before.arena + kBytes - (before.fordblks < kBytes ? before.fordblks : kBytes));
  std::free(block);
  const struct mallinfo2 after = mallinfo2();
  EXPECT_EQ(after.arena, during.arena) << "the heap was trimmed when the block was freed";
  EXPECT_GE(after.fordblks, kBytes) << "the freed block is not kept as free heap";
#endif
}

// Pieces are aligned, disjoint and inside the arena, and the arena refuses what does not fit.
TEST(TableArena, HandsOutAlignedDisjointPiecesUntilFull) {
  const auto arena = TableArena::Acquire(3u << 20);
  if (arena->Capacity() == 0)
    GTEST_SKIP() << "no address range can be reserved here (the hull test then allocates per view)";
  ASSERT_GE(arena->Capacity(), 3u << 20);
  EXPECT_EQ(arena->Used(), 0u);
  auto* a = static_cast<std::uint8_t*>(arena->Allocate(100));
  auto* b = static_cast<std::uint8_t*>(arena->Allocate(1));
  ASSERT_NE(a, nullptr);
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(a) % TableArena::kAlignment, 0u);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(b) % TableArena::kAlignment, 0u);
  EXPECT_GE(b, a + 100);  // rounded up to the alignment: 128 bytes
  EXPECT_EQ(arena->Used(), 192u);
  std::memset(a, 7, 100);
  std::memset(b, 9, 1);
  EXPECT_EQ(a[99], 7);
  EXPECT_EQ(arena->Allocate(arena->Capacity()), nullptr) << "a piece larger than the rest";
  void* rest = arena->Allocate(arena->Capacity() - arena->Used());
  ASSERT_NE(rest, nullptr) << "exactly the rest fits";
  std::memset(rest, 1, arena->Capacity() - 192);
  EXPECT_EQ(arena->Allocate(1), nullptr);
}

// Threads that allocate at once get pieces that never overlap (each fills its own and finds it
// intact afterwards).
TEST(TableArena, ConcurrentAllocationsDoNotOverlap) {
  const auto arena = TableArena::Acquire(8u << 20);
  if (arena->Capacity() == 0) GTEST_SKIP() << "no address range can be reserved here";
  constexpr int kThreads = 4, kPieces = 200;
  std::vector<std::vector<std::pair<std::uint8_t*, std::size_t>>> pieces(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      for (int k = 0; k < kPieces; ++k) {
        const std::size_t bytes = 1 + static_cast<std::size_t>((k * 7919 + t * 104729) % 5000);
        auto* p = static_cast<std::uint8_t*>(arena->Allocate(bytes));
        if (!p) return;
        std::memset(p, t + 1, bytes);
        pieces[t].emplace_back(p, bytes);
      }
    });
  for (auto& thread : threads) thread.join();
  std::size_t total = 0;
  for (int t = 0; t < kThreads; ++t) {
    ASSERT_EQ(pieces[t].size(), static_cast<std::size_t>(kPieces));
    for (const auto& [p, bytes] : pieces[t]) {
      total += bytes;
      EXPECT_TRUE(std::all_of(p, p + bytes, [t](std::uint8_t v) { return v == t + 1; }));
    }
  }
  EXPECT_LE(total, arena->Used());
}

// An arena whose owners are gone serves the next request that fits, empty again: its pages are
// the ones already touched.
TEST(TableArena, ReleasedArenaIsHandedToTheNextRequest) {
  std::uintptr_t first = 0;
  {
    const auto arena = TableArena::Acquire(5u << 20);
    if (arena->Capacity() == 0) GTEST_SKIP() << "no address range can be reserved here";
    auto* p = static_cast<std::uint8_t*>(arena->Allocate(1000));
    ASSERT_NE(p, nullptr);
    first = reinterpret_cast<std::uintptr_t>(p);
  }
  const auto again = TableArena::Acquire(5u << 20);
  EXPECT_EQ(again->Used(), 0u);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(again->Allocate(10)), first);
  // Held while another is asked for: a new one.
  const auto other = TableArena::Acquire(5u << 20);
  EXPECT_NE(reinterpret_cast<std::uintptr_t>(other->Allocate(10)), first);
}

}  // namespace
}  // namespace fvg
