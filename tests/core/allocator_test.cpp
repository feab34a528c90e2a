#include "forsense3d/core/allocator.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace forsense3d {
namespace {

TEST(KeepFrameBuffersAllocated, AFrameSizedBufferComesFromTheHeapAndStaysThere) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer's allocator, not glibc's (scripts/test.sh --sanitize)";
#elif !defined(__GLIBC__)
  GTEST_SKIP() << "not glibc's allocator";
#else
  ASSERT_TRUE(KeepFrameBuffersAllocated());
  // A 20 MiB buffer (larger than any frame's) is carved from the heap, not mapped from the
  // kernel on its own (glibc's default for blocks over 128 KiB), and freeing it keeps it.
  constexpr size_t kBytes = 20u << 20;
  const size_t mapped_before = mallinfo2().hblkhd;
  auto* p = static_cast<char*>(std::malloc(kBytes));
  ASSERT_NE(p, nullptr);
  std::memset(p, 1, kBytes);
  EXPECT_LT(mallinfo2().hblkhd, mapped_before + kBytes);
  std::free(p);
  EXPECT_GE(mallinfo2().fordblks, kBytes);  // free in the heap, for the next frame
#endif
}

}  // namespace
}  // namespace forsense3d
