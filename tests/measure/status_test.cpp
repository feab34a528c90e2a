#include "forsense3d/measure/status.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace forsense3d {
namespace {

TEST(MeasureStatus, NamesAreDistinctSnakeCase) {
  std::set<std::string> names;
  for (int s = 0; s <= static_cast<int>(MeasureStatus::kOccluded); ++s) {
    const std::string n = ToString(static_cast<MeasureStatus>(s));
    EXPECT_TRUE(names.insert(n).second) << n;
    for (char c : n) EXPECT_TRUE((c >= 'a' && c <= 'z') || c == '_') << n;
  }
  EXPECT_STREQ(ToString(MeasureStatus::kOk), "ok");
  EXPECT_STREQ(ToString(MeasureStatus::kOutOfLut), "out_of_lut");
}

}  // namespace
}  // namespace forsense3d
