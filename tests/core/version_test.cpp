#include "forsense3d/core/version.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

namespace forsense3d {
namespace {

TEST(Version, NamesTheProjectVersionAndTheCommit) {
  const std::string v = ProjectVersion();
  EXPECT_EQ(std::count(v.begin(), v.end(), '.'), 2) << v;
  const std::string c = GitCommit();
  ASSERT_FALSE(c.empty());
  // 12 hex digits (and "-modified"), or "unknown" outside a git checkout.
  if (c != "unknown") {
    ASSERT_GE(c.size(), 12u) << c;
    EXPECT_EQ(c.substr(0, 12).find_first_not_of("0123456789abcdef"), std::string::npos) << c;
    EXPECT_TRUE(c.size() == 12 || c.substr(12) == "-modified") << c;
  }
  EXPECT_NE(VersionLine().find(v), std::string::npos);
  EXPECT_NE(VersionLine().find(c), std::string::npos);
}

}  // namespace
}  // namespace forsense3d
