#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>

#include "fvg/core/memory.h"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace fvg {
namespace {

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;  // the sanitizer's allocator ignores malloc's parameters
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

// A buffer of the size of a view's tables comes from the heap, not a mapping of its own, and its
// memory stays in the process once freed (the next set-up reuses it without page faults).
TEST(Memory, FreedBuffersStayInTheProcess) {
#if !defined(__GLIBC__)
  GTEST_SKIP() << "RetainFreedMemory tunes glibc's malloc; this C library is another";
#else
  if (kSanitized) GTEST_SKIP() << "a sanitizer's allocator replaces malloc";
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

}  // namespace
}  // namespace fvg
