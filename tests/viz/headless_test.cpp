#include "forsense3d/viz/headless.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

namespace forsense3d::viz {
namespace {

TEST(EnsureDisplay, GivesADisplayAndKeepsIt) {
  const DisplayStatus a = EnsureDisplay();
  ASSERT_TRUE(a.ok) << a.message;
  EXPECT_FALSE(a.display.empty());
  ASSERT_NE(std::getenv("DISPLAY"), nullptr);
  EXPECT_EQ(std::string(std::getenv("DISPLAY")), a.display);
  const DisplayStatus b = EnsureDisplay();
  EXPECT_EQ(b.display, a.display);
  EXPECT_EQ(b.started_xvfb, a.started_xvfb);
}

}  // namespace
}  // namespace forsense3d::viz
