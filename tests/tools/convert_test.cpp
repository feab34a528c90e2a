// forsense3d convert, and measuring what it writes: a capture measured from its folder and
// from the bag it is converted to (and back) gives the same results.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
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

/// The CSV's cells, row by row.
std::vector<std::vector<std::string>> Cells(const std::string& csv) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(csv);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::istringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

/// Two result files of the same rows whose numbers agree to `relative` and a unit of their
/// last digit (a recording's depth units that hold the same depth up to a float's last digit),
/// the other cells equal.
void ExpectSameNumbers(const std::string& a, const std::string& b, double relative) {
  const auto ra = Cells(testing::Slurp(a)), rb = Cells(testing::Slurp(b));
  ASSERT_EQ(ra.size(), rb.size()) << a;
  for (size_t r = 0; r < ra.size(); ++r) {
    ASSERT_EQ(ra[r].size(), rb[r].size()) << a << " row " << r;
    for (size_t c = 0; c < ra[r].size(); ++c) {
      if (ra[0][c] == "time_ms") continue;
      char* end_a = nullptr;
      char* end_b = nullptr;
      const double x = std::strtod(ra[r][c].c_str(), &end_a);
      const double y = std::strtod(rb[r][c].c_str(), &end_b);
      // One unit of the last digit written, as a rounding may flip it.
      const size_t dot = ra[r][c].find('.');
      const double unit =
          dot == std::string::npos ? 1.0 : std::pow(10.0, -double(ra[r][c].size() - dot - 1));
      if (r > 0 && !ra[r][c].empty() && *end_a == '\0' && *end_b == '\0')
        EXPECT_LE(std::abs(x - y), 1.01 * unit + relative * std::abs(x))
            << a << " row " << r << " " << ra[0][c] << ": " << ra[r][c] << " vs " << rb[r][c];
      else
        EXPECT_EQ(ra[r][c], rb[r][c]) << a << " row " << r << " column " << c;
    }
  }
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
  // A TUM RGB-D folder: the same measurement (its 0.2 mm units hold the millimetres).
  r = RunCli("convert '" + example + "' --to tum --out '" + (tmp / "tum") + "'", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("3 depth frames (TUM RGB-D folder), 3 with a pose, 3 with gravity"),
            std::string::npos)
      << r.out;
  r = RunCli("measure '" + (tmp / "tum") + "' --quiet --out '" + (tmp / "m-tum") + "'", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"frames.csv", "trees.csv", "logs.csv", "profiles.csv"})
    ExpectSameNumbers(tmp / (std::string("m-cap/") + f), tmp / (std::string("m-tum/") + f), 1e-4);
  // compare reads the bag's truth beside it.
  r = RunCli("compare '" + (tmp / "ex-lz4.bag") + "' --out '" + (tmp / "cmp") + "'", tmp);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(tmp / "cmp/report.md"));
}

TEST(ConvertCommand, AnIphoneCaptureMeasuresTheSameFromIts3dScannerAppExport) {
  testing::TempDir tmp;
  const std::string example =
      std::string(FORSENSE3D_SOURCE_DIR) + "/datasets/examples/iphone-single";
  ASSERT_EQ(
      RunCli("measure '" + example + "' --quiet --out '" + (tmp / "m-cap") + "'", tmp).exit_code,
      0);
  RunResult r = RunCli("convert '" + example + "' --to scanner3d --gps-origin 47.5,8.7 --out '" +
                           (tmp / "scan") + "'",
                       tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("3 depth frames, 3 with a pose, 3 with GPS (3D Scanner App export"),
            std::string::npos)
      << r.out;
  r = RunCli("info '" + (tmp / "scan") + "'", tmp);
  EXPECT_NE(r.out.find("format         3D Scanner App folder"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("GPS: latitude and longitude in 3 frames"), std::string::npos) << r.out;
  r = RunCli("measure '" + (tmp / "scan") + "' --quiet --out '" + (tmp / "m-scan") + "'", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The millimetres are the capture's; only the poses' world is turned to ARKit's y up.
  for (const char* f : {"trees.csv", "logs.csv"})
    ExpectSameNumbers(tmp / (std::string("m-cap/") + f), tmp / (std::string("m-scan/") + f), 1e-6);
  EXPECT_EQ(Without(testing::Slurp(tmp / "m-cap/frames.csv"), {"time_ms"}),
            Without(testing::Slurp(tmp / "m-scan/frames.csv"), {"time_ms"}));
  ExpectOneErrorLine(RunCli("convert '" + example + "' --to scanner3d --gps-origin 95,8 --out '" +
                                (tmp / "x") + "'",
                            tmp),
                     "--gps-origin",
                     "latitude within 90");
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
