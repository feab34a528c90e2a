#include "forsense3d/core/pixel_mask.hpp"

#include <gtest/gtest.h>

namespace forsense3d {
namespace {

TEST(PixelMask, CountsAndIndexesRowMajor) {
  PixelMask m(4, 3);
  EXPECT_EQ(m.Count(), 0);
  EXPECT_FALSE(m.empty());
  m.data[1 * 4 + 2] = 1;
  m.data[2 * 4 + 0] = 7;  // any non-zero value is in the region
  EXPECT_TRUE(m.at(2, 1));
  EXPECT_TRUE(m.at(0, 2));
  EXPECT_FALSE(m.at(1, 1));
  EXPECT_EQ(m.Count(), 2);
  EXPECT_TRUE(PixelMask().empty());
}

}  // namespace
}  // namespace forsense3d
