// forsense3d measure --db, db merge and db info, run as a user would.
#include <gtest/gtest.h>

#include <filesystem>

#include "../test_util.hpp"
#include "cli_util.hpp"

namespace forsense3d {
namespace {

TEST(DbCommand, MeasureWritesShardsThatMergeIntoOneDatabase) {
  testing::TempDir tmp;
  const std::string ex = std::string(FORSENSE3D_SOURCE_DIR) + "/datasets/examples/";
  RunResult r =
      RunCli("measure '" + ex + "d455-single' --quiet --db '" + (tmp / "s1.db") + "'", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("wrote the recording's rows to"), std::string::npos) << r.out;
  // Measured again: replaced, not duplicated.
  ASSERT_EQ(RunCli("measure '" + ex + "d455-single' --quiet --db '" + (tmp / "s1.db") + "'", tmp)
                .exit_code,
            0);
  ASSERT_EQ(RunCli("measure '" + ex + "iphone-single' --quiet --db '" + (tmp / "s2.db") + "'", tmp)
                .exit_code,
            0);
  r = RunCli(
      "db merge '" + (tmp / "all.db") + "' '" + (tmp / "s1.db") + "' '" + (tmp / "s2.db") + "'",
      tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("2 recordings"), std::string::npos) << r.out;
  r = RunCli("db info '" + (tmp / "all.db") + "'", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("2 recordings; consistent"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("d455-single"), std::string::npos) << r.out;
  // A database that cannot be written: the measurement is still printed, the error said.
  std::ofstream(tmp / "text.db") << "plain text, not a database; long enough to be read as one";
  r = RunCli("measure '" + ex + "d455-single' --quiet --db '" + (tmp / "text.db") + "'", tmp);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("dbh_cm"), std::string::npos);
  EXPECT_NE(r.err.find("not in the database"), std::string::npos) << r.err;
  ExpectOneErrorLine(RunCli("db merge '" + (tmp / "all.db") + "' '" + (tmp / "none.db") + "'", tmp),
                     "none.db",
                     "no such database");
}

TEST(ReportCommand, AResultsFolderOrADatabaseGivesTheSameTreeTable) {
  testing::TempDir tmp;
  const std::string ex = std::string(FORSENSE3D_SOURCE_DIR) + "/datasets/examples/";
  ASSERT_EQ(RunCli("measure '" + ex + "d455-single' --quiet --out '" + (tmp / "out") + "' --db '" +
                       (tmp / "r.db") + "'",
                   tmp)
                .exit_code,
            0);
  RunResult r = RunCli("report '" + (tmp / "out") + "' --out '" + (tmp / "a.html") + "'", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("1 trees, 0 pictures"), std::string::npos) << r.out;
  r = RunCli("report '" + (tmp / "r.db") + "' --out '" + (tmp / "b.html") + "'", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto rows = [](const std::string& html) {
    const size_t a = html.find("<tbody>"), b = html.find("</tbody>");
    return html.substr(a, b - a);
  };
  EXPECT_EQ(rows(testing::Slurp(tmp / "a.html")), rows(testing::Slurp(tmp / "b.html")));
  // Two recordings: one is named, or the error lists them.
  ASSERT_EQ(RunCli("measure '" + ex + "iphone-single' --quiet --db '" + (tmp / "r.db") + "'", tmp)
                .exit_code,
            0);
  r = RunCli("report '" + (tmp / "r.db") + "' --out '" + (tmp / "c.html") + "'", tmp);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("holds 2 recordings: name one with --recording"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("iphone-single"), std::string::npos) << r.err;
  r = RunCli("report '" + (tmp / "r.db") + "' --recording '" + ex + "iphone-single' --out '" +
                 (tmp / "c.html") + "'",
             tmp);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  ExpectOneErrorLine(
      RunCli("report '" + (tmp / "none") + "' --out '" + (tmp / "d.html") + "'", tmp),
      "none",
      "no such results folder");
}

TEST(DbCommand, ABatchWithABadRecordingMeasuresTheOthersAndShardsSplitIt) {
  testing::TempDir tmp;
  const std::string ex = std::string(FORSENSE3D_SOURCE_DIR) + "/datasets/examples/";
  std::filesystem::create_directories(tmp / "broken");  // a folder that is no capture
  const std::string inputs =
      "'" + ex + "d455-single' '" + ex + "iphone-single' '" + (tmp / "broken") + "'";
  RunResult r = RunCli(
      "measure " + inputs + " --jobs 2 --db '" + (tmp / "b.db") + "' --out '" + (tmp / "out") + "'",
      tmp);
  EXPECT_EQ(r.exit_code, 1);  // one failed
  EXPECT_NE(r.err.find("broken"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("measured 3 recordings (1 failed)"), std::string::npos) << r.out;
  EXPECT_TRUE(std::filesystem::exists(tmp / "out/d455-single/trees.csv"));
  EXPECT_TRUE(std::filesystem::exists(tmp / "out/iphone-single/trees.csv"));
  // Without a terminal, progress is plain lines, one per recording.
  EXPECT_NE(r.err.find("3/3 recordings"), std::string::npos) << r.err;
  r = RunCli("db info '" + (tmp / "b.db") + "'", tmp);
  EXPECT_NE(r.out.find("2 recordings; consistent"), std::string::npos) << r.out;
  // Two shards of the three inputs: every input in exactly one.
  const RunResult s0 = RunCli("measure " + inputs + " --shard 0/2 --quiet", tmp);
  const RunResult s1 = RunCli("measure " + inputs + " --shard 1/2 --quiet", tmp);
  EXPECT_NE(s0.out.find("shard 0/2: 2 recordings"), std::string::npos) << s0.out;
  EXPECT_NE(s1.out.find("shard 1/2: 1 recording"), std::string::npos) << s1.out;
  for (const char* name : {"d455-single", "iphone-single"})
    EXPECT_EQ((s0.out.find(name) != std::string::npos) + (s1.out.find(name) != std::string::npos),
              1)
        << name;
  EXPECT_NE(RunCli("measure " + inputs + " --shard 2/2", tmp).exit_code, 0);
}

}  // namespace
}  // namespace forsense3d
