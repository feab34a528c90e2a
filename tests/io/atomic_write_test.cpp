#include "forsense3d/io/atomic_write.hpp"

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <csignal>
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

/// A file-size limit of `bytes` while it lives (a disk that fills): writes past it fail with
/// EFBIG instead of raising SIGXFSZ.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    getrlimit(RLIMIT_FSIZE, &old_);
    old_handler_ = std::signal(SIGXFSZ, SIG_IGN);
    rlimit r = old_;
    r.rlim_cur = bytes;
    setrlimit(RLIMIT_FSIZE, &r);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &old_);
    std::signal(SIGXFSZ, old_handler_);
  }

 private:
  rlimit old_{};
  void (*old_handler_)(int) = nullptr;
};

TEST(WriteFileAtomic, AFullDiskIsAClearErrorAndKeepsTheOldFile) {
  testing::TempDir tmp;
  WriteFileAtomic(tmp / "a.txt", "old");
  try {
    FileSizeLimit limit(4096);
    WriteFileAtomic(tmp / "a.txt", std::string(100000, 'x'));
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(tmp / "a.txt: write failed: File too large"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(Slurp(tmp / "a.txt"), "old");
  int files = 0;
  for (const auto& e : fs::directory_iterator(tmp.str())) files += e.is_regular_file();
  EXPECT_EQ(files, 1) << "the half-written temporary is removed";
}

TEST(StagedFiles, AllOrNothingInToTheFolder) {
  testing::TempDir tmp;
  {
    StagedFiles f(tmp / "out");
    f.Write("a.csv", "new a");
    f.Write("b.csv", "new b");
    f.Commit();
  }
  EXPECT_EQ(Slurp(tmp / "out/a.csv"), "new a");
  // The second file fails: the folder keeps both old files, and no hidden folder is left.
  try {
    StagedFiles f(tmp / "out");
    f.Write("a.csv", "newer a");
    FileSizeLimit limit(4096);
    f.Write("b.csv", std::string(100000, 'b'));
    f.Commit();
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(tmp / "out/b.csv: write failed"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(Slurp(tmp / "out/a.csv"), "new a");
  EXPECT_EQ(Slurp(tmp / "out/b.csv"), "new b");
  int entries = 0;
  for (const auto& e : fs::directory_iterator(tmp / "out")) entries += !e.path().empty();
  EXPECT_EQ(entries, 2);
  // A file where the folder should be.
  WriteFileAtomic(tmp / "plain", "x");
  try {
    StagedFiles f(tmp / "plain/sub");
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("plain/sub: cannot create the output folder"),
              std::string::npos)
        << e.what();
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
