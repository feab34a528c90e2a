// forsense3d convert, and measuring what it writes: a capture measured from its folder and
// from the bag it is converted to (and back) gives the same results.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include "../test_util.hpp"
#include "cli_util.hpp"
#include "forsense3d/io/capture_folder.hpp"
#include "forsense3d/io/recording.hpp"
#include "forsense3d/io/ros1_bag.hpp"

namespace forsense3d {
namespace {

/// The CSV without the named columns (timings, and what a bag cannot carry).
std::string Without(const std::string& csv, const std::vector<std::string>& drop) {
  std::istringstream in(csv);
  std::string line, out;
  std::vector<bool> keep;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream ls(line);
    while (std::getline(ls, cell, ',')) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.push_back("");
    if (keep.empty())
      for (const std::string& c : cells)
        keep.push_back(std::find(drop.begin(), drop.end(), c) == drop.end());
    for (size_t i = 0; i < cells.size(); ++i)
      if (i >= keep.size() || keep[i]) out += cells[i] + ",";
    out += "\n";
  }
  return out;
}

void ExpectSameMeasurement(const std::string& a, const std::string& b, const std::string& what) {
  EXPECT_EQ(Without(testing::Slurp(a + "/frames.csv"), {"time_ms"}),
            Without(testing::Slurp(b + "/frames.csv"), {"time_ms"}))
      << what;
  for (const char* f : {"trees.csv", "logs.csv"})
    EXPECT_EQ(testing::Slurp(a + "/" + f), testing::Slurp(b + "/" + f)) << what << " " << f;
  // The fused rows' world centres too: the bag carries the camera poses (/camera/pose).
  EXPECT_EQ(testing::Slurp(a + "/profiles.csv"), testing::Slurp(b + "/profiles.csv")) << what;
}

TEST(ConvertCommand, ACaptureAndTheBagsItConvertsToMeasureTheSame) {
  testing::TempDir tmp;
  const std::string example = std::string(FORSENSE3D_SOURCE_DIR) + "/datasets/examples/d455-single";
  ASSERT_EQ(
      RunCli("measure '" + example + "' --quiet --out '" + (tmp / "m-cap") + "'", tmp).exit_code,
      0);
  for (const char* comp : {"lz4", "bz2", "none"}) {
    const std::string bag = tmp / (std::string("ex-") + comp + ".bag");
    RunResult r =
        RunCli("convert '" + example + "' --out '" + bag + "' --compression " + comp, tmp);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("3 depth frames"), std::string::npos) << r.out;
    EXPECT_TRUE(std::filesystem::exists(bag + ".truth.json"));
    const Ros1Bag b = Ros1Bag::Open(bag);
    for (const BagChunk& c : b.index().chunks) EXPECT_EQ(c.compression, comp);
    r = RunCli("measure '" + bag + "' --quiet --out '" + (tmp / "m-bag") + "'", tmp);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ExpectSameMeasurement(tmp / "m-cap", tmp / "m-bag", comp);
  }
  // The bag back to a capture folder: the depth scale, gravity and frames kept.
  RunResult r =
      RunCli("convert '" + (tmp / "ex-lz4.bag") + "' --out '" + (tmp / "back") + "'", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Capture back = OpenCapture(tmp / "back");
  EXPECT_EQ(back.info.depth_scale_m, 0.001);
  EXPECT_EQ(back.frames.size(), 3u);
  EXPECT_TRUE(back.frames[0].gravity_in_camera);
  EXPECT_FALSE(back.truth_path.empty());
  r = RunCli("measure '" + (tmp / "back") + "' --quiet --out '" + (tmp / "m-back") + "'", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ExpectSameMeasurement(tmp / "m-cap", tmp / "m-back", "bag to capture");
  // compare reads the bag's truth beside it.
  r = RunCli("compare '" + (tmp / "ex-lz4.bag") + "' --out '" + (tmp / "cmp") + "'", tmp);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(tmp / "cmp/report.md"));
}

TEST(ConvertCommand, FramesPickedAndBadInputSaid) {
  testing::TempDir tmp;
  const std::string example = std::string(FORSENSE3D_SOURCE_DIR) + "/datasets/examples/d455-single";
  RunResult r =
      RunCli("convert '" + example + "' --frames 1: --out '" + (tmp / "two.bag") + "'", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunCli("info '" + (tmp / "two.bag") + "'", tmp);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("format         ROS 1 bag"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("frames         2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("stream         depth: /device_0/sensor_0/Depth_0/image/data"),
            std::string::npos)
      << r.out;
  // The output exists: not replaced without --overwrite.
  r = RunCli("convert '" + example + "' --out '" + (tmp / "two.bag") + "'", tmp);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--overwrite"), std::string::npos) << r.err;
  // Not a recording.
  std::ofstream(tmp / "x.txt") << "hello";
  ExpectOneErrorLine(RunCli("convert '" + (tmp / "x.txt") + "' --out '" + (tmp / "y") + "'", tmp),
                     tmp / "x.txt",
                     "not a recording");
  // A truncated bag: the frames before the cut are converted, the damage is a warning.
  const std::string bag = tmp / "two.bag";
  std::ifstream in(bag, std::ios::binary);
  std::vector<char> bytes(std::istreambuf_iterator<char>(in), {});
  std::ofstream(tmp / "cut.bag", std::ios::binary)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size() * 3 / 4));
  r = RunCli("convert '" + (tmp / "cut.bag") + "' --out '" + (tmp / "cut") + "'", tmp);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("damaged at byte"), std::string::npos) << r.err;
  EXPECT_EQ(OpenCapture(tmp / "cut").frames.size(), 1u);
}

}  // namespace
}  // namespace forsense3d
