#include "forsense3d/core/tree_id.hpp"

#include <gtest/gtest.h>

namespace forsense3d {
namespace {

TEST(TreeId, PlainNumbersAreNumeric) {
  EXPECT_TRUE(IsNumericTreeId("17"));
  EXPECT_TRUE(IsNumericTreeId("0"));
  EXPECT_FALSE(IsNumericTreeId("017"));  // written as text, so the zero survives
  EXPECT_FALSE(IsNumericTreeId("A-17"));
  EXPECT_FALSE(IsNumericTreeId("plot3-042"));
  EXPECT_FALSE(IsNumericTreeId(""));
  EXPECT_FALSE(IsNumericTreeId("-3"));
  EXPECT_FALSE(IsNumericTreeId("12345678901"));  // too long for a JSON int here
}

}  // namespace
}  // namespace forsense3d
