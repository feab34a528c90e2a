#include "forsense3d/io/atomic_write.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "../test_util.hpp"

namespace forsense3d {
namespace {

namespace fs = std::filesystem;

using testing::Slurp;

TEST(WriteFileAtomic, ReplacesContentAndLeavesNoTemporaries) {
  testing::TempDir tmp;
  WriteFileAtomic(tmp / "sub/a.txt", "first");
  WriteFileAtomic(tmp / "sub/a.txt", "second");
  EXPECT_EQ(Slurp(tmp / "sub/a.txt"), "second");
  int files = 0;
  for (const auto& e : fs::directory_iterator(tmp / "sub")) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
}

TEST(WriteFileAtomic, FailsClearlyWhenTheFolderCannotBeMade) {
  testing::TempDir tmp;
  WriteFileAtomic(tmp / "plain", "x");
  try {
    WriteFileAtomic(tmp / "plain/inside.txt", "y");  // parent is a file
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("inside.txt"), std::string::npos);
  }
}

TEST(StagingDirectory, CommitReplacesAndAbandonRemoves) {
  testing::TempDir tmp;
  const std::string dir = tmp / "out";
  {
    StagingDirectory s(dir, false);
    WriteFileAtomic(s.path() + "/f.txt", "one");
    EXPECT_FALSE(fs::exists(dir));
    s.Commit();
  }
  EXPECT_EQ(Slurp(dir + "/f.txt"), "one");
  EXPECT_THROW(StagingDirectory(dir, false), std::runtime_error);
  {
    StagingDirectory s(dir, true);
    WriteFileAtomic(s.path() + "/f.txt", "two");
    // Not committed: the old folder stays as it was.
  }
  EXPECT_EQ(Slurp(dir + "/f.txt"), "one");
  {
    StagingDirectory s(dir, true);
    WriteFileAtomic(s.path() + "/g.txt", "three");
    s.Commit();
  }
  EXPECT_FALSE(fs::exists(dir + "/f.txt"));
  EXPECT_EQ(Slurp(dir + "/g.txt"), "three");
  int entries = 0;
  for (const auto& e : fs::directory_iterator(tmp.str())) entries += 1 + 0 * e.is_directory();
  EXPECT_EQ(entries, 1);  // no staging folders left over
}

}  // namespace
}  // namespace forsense3d
