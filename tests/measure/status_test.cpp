#include "forsense3d/measure/status.hpp"

#include <gtest/gtest.h>

#include <set>
#include <stdexcept>
#include <string>

namespace forsense3d {
namespace {

TEST(MeasureStatus, NamesAreDistinctSnakeCase) {
  std::set<std::string> names;
  for (int s = 0; s <= static_cast<int>(MeasureStatus::kUnreadableFrame); ++s) {
    const std::string n = ToString(static_cast<MeasureStatus>(s));
    EXPECT_TRUE(names.insert(n).second) << n;
    EXPECT_EQ(ParseMeasureStatus(n), static_cast<MeasureStatus>(s));
    for (char c : n) EXPECT_TRUE((c >= 'a' && c <= 'z') || c == '_') << n;
  }
  EXPECT_STREQ(ToString(MeasureStatus::kOk), "ok");
  EXPECT_STREQ(ToString(MeasureStatus::kOutOfLut), "out_of_lut");
  EXPECT_STREQ(ToString(MeasureStatus::kUnreadableFrame), "unreadable_frame");
  EXPECT_THROW(ParseMeasureStatus("fine"), std::invalid_argument);
}

}  // namespace
}  // namespace forsense3d
