#include "forsense3d/io/text.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "../test_util.hpp"
#include "forsense3d/io/capture.hpp"

namespace forsense3d {
namespace {

using Records = std::vector<std::vector<std::string>>;

void Write(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

TEST(ReadFileWhole, ReadsEveryByteOfAFile) {
  testing::TempDir tmp;
  std::string bytes;
  for (int i = 0; i < 200000; ++i) bytes += static_cast<char>(i * 7 % 256);  // over one block
  Write(tmp / "a.bin", bytes);
  EXPECT_EQ(ReadFileWhole(tmp / "a.bin"), bytes);
  Write(tmp / "empty", "");
  EXPECT_EQ(ReadFileWhole(tmp / "empty"), "");
}

TEST(ReadFileWhole, AMissingFileOrOneOverTheBoundIsAnErrorNamingIt) {
  testing::TempDir tmp;
  try {
    ReadFileWhole(tmp / "missing.csv");
    FAIL() << "no error";
  } catch (const CaptureError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.csv"), std::string::npos) << e.what();
    EXPECT_EQ(e.problem(), "cannot be read");
  }
  Write(tmp / "big.json", std::string(1000, 'x'));
  EXPECT_EQ(ReadFileWhole(tmp / "big.json", 1000).size(), 1000u);
  try {
    ReadFileWhole(tmp / "big.json", 999);
    FAIL() << "no error";
  } catch (const CaptureError& e) {
    EXPECT_NE(e.problem().find("1000 bytes, more than the 999"), std::string::npos) << e.what();
  }
  // A folder is not a file.
  EXPECT_THROW(ReadFileWhole(tmp.str()), CaptureError);
}

TEST(ReadFileIfPresent, AMissingFileIsNothingAndABigOneStillAnError) {
  testing::TempDir tmp;
  EXPECT_FALSE(ReadFileIfPresent(tmp / "imu.csv").has_value());
  Write(tmp / "imu.csv", "t,x\n");
  EXPECT_EQ(ReadFileIfPresent(tmp / "imu.csv").value(), "t,x\n");
  EXPECT_THROW(ReadFileIfPresent(tmp / "imu.csv", 3), CaptureError);
}

TEST(Trim, TakesBlanksOrTheGivenCharactersOffBothEnds) {
  EXPECT_EQ(Trim(" \t a b \r\n"), "a b");
  EXPECT_EQ(Trim(" \t\r\n"), "");
  EXPECT_EQ(Trim(""), "");
  EXPECT_EQ(TrimChars(" 'a.db3' ", " '\""), "a.db3");
}

TEST(ParseNumber, ReadsTheWholeTextOrNothing) {
  EXPECT_EQ(ParseNumber("1.5").value(), 1.5);
  EXPECT_EQ(ParseNumber(" -2e3 \r").value(), -2000.0);
  EXPECT_TRUE(std::isnan(ParseNumber("nan").value()));
  EXPECT_TRUE(std::isinf(ParseNumber("inf").value()));
  for (const char* bad : {"", "  ", "1.5x", "x1", "1,5", "1e999", "--1"})
    EXPECT_FALSE(ParseNumber(bad).has_value()) << bad;
}

TEST(ParseCsv, QuotedFieldsKeepCommasQuotesAndLineBreaks) {
  const Records r = ParseCsv("a,b,c\r\n\"x,1\",\"say \"\"hi\"\"\",\"two\nlines\"\n\n,,\nlast");
  const Records want = {
      {"a", "b", "c"}, {"x,1", "say \"hi\"", "two\nlines"}, {"", "", ""}, {"last"}};
  EXPECT_EQ(r, want);
  EXPECT_TRUE(ParseCsv("").empty());
  EXPECT_TRUE(ParseCsv("\n\r\n").empty());
}

TEST(ParseCsv, GivesTheLineEachRecordStartsOn) {
  std::vector<int> lines;
  const Records r = ParseCsv("h1,h2\n\n\"a\nb\",1\r\nc,2\rd,3", &lines);
  ASSERT_EQ(r.size(), 4u);
  EXPECT_EQ(lines, (std::vector<int>{1, 3, 5, 6}));
}

TEST(CsvField, QuotesOnlyWhatNeedsIt) {
  EXPECT_EQ(CsvField("A-17"), "A-17");
  EXPECT_EQ(CsvField("a,b"), "\"a,b\"");
  EXPECT_EQ(CsvField("say \"hi\""), "\"say \"\"hi\"\"\"");
  for (const std::string s : {"plain", "a,b", "q\"q", "two\nlines", ""})
    EXPECT_EQ(ParseCsv(CsvField(s) + ",end\n").front().front(), s) << s;
  EXPECT_EQ(CsvNumber(1.23456, 2), "1.23");
  EXPECT_EQ(CsvNumber(std::nan(""), 2), "");
}

}  // namespace
}  // namespace forsense3d
