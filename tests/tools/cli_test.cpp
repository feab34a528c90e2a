// The forsense3d command line, run as a user would run it.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "../test_util.hpp"
#include "cli_util.hpp"
#include "forsense3d/io/point_cloud.hpp"

namespace forsense3d {
namespace {

namespace fs = std::filesystem;
using testing::Slurp;

class InfoCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    cap_ = tmp_ / "cap";
    testing::WriteSmallCapture(cap_);
  }
  testing::TempDir tmp_;
  std::string cap_;
};

TEST_F(InfoCommand, DescribesAGoodCapture) {
  const RunResult r = RunCli("info '" + cap_ + "'", tmp_);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("test sensor"), std::string::npos);
  EXPECT_NE(r.out.find("64x48"), std::string::npos);
  EXPECT_NE(r.out.find("frames         2"), std::string::npos);
  EXPECT_NE(r.out.find("fx 50.000"), std::string::npos);
  EXPECT_NE(r.out.find("gravity        per frame from frames.csv (1 of 2 frames), others "
                       "capture.json"),
            std::string::npos)
      << r.out;
  EXPECT_TRUE(r.err.empty()) << r.err;
}

TEST_F(InfoCommand, WritesAPreview) {
  const RunResult r = RunCli("info '" + cap_ + "' --preview '" + (tmp_ / "p.png") + "'", tmp_);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const cv::Mat img = cv::imread(tmp_ / "p.png", cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 64);
  EXPECT_EQ(img.type(), CV_8UC3);
}

TEST_F(InfoCommand, MissingCaptureJson) {
  fs::remove(cap_ + "/capture.json");
  ExpectOneErrorLine(RunCli("info '" + cap_ + "'", tmp_), cap_ + "/capture.json", "missing");
}

TEST_F(InfoCommand, EightBitDepthPng) {
  cv::imwrite(cap_ + "/depth/000001.png", cv::Mat(48, 64, CV_8UC1, cv::Scalar(3)));
  ExpectOneErrorLine(RunCli("info '" + cap_ + "'", tmp_), "000001.png", "16-bit");
}

TEST_F(InfoCommand, RgbDepthPng) {
  cv::imwrite(cap_ + "/depth/000001.png", cv::Mat(48, 64, CV_8UC3, cv::Scalar(3, 3, 3)));
  ExpectOneErrorLine(RunCli("info '" + cap_ + "'", tmp_), "000001.png", "single-channel");
}

TEST_F(InfoCommand, DepthPngOfTheWrongSize) {
  cv::imwrite(cap_ + "/depth/000000.png", cv::Mat(48, 60, CV_16UC1, cv::Scalar(3)));
  ExpectOneErrorLine(RunCli("info '" + cap_ + "'", tmp_), "000000.png", "60x48");
}

TEST_F(InfoCommand, NonFiniteOrNonPositiveIntrinsics) {
  std::string json = Slurp(cap_ + "/capture.json");
  const std::string good = "\"fx\": 50.0";
  ASSERT_NE(json.find(good), std::string::npos) << json;
  std::ofstream(cap_ + "/capture.json")
      << std::string(json).replace(json.find(good), good.size(), "\"fx\": -50");
  ExpectOneErrorLine(RunCli("info '" + cap_ + "'", tmp_), "capture.json", "fx must be finite");
  std::ofstream(cap_ + "/capture.json")
      << std::string(json).replace(json.find(good), good.size(), "\"fx\": 1e400");
  ExpectOneErrorLine(RunCli("info '" + cap_ + "'", tmp_), "capture.json", "number overflow");
}

TEST_F(InfoCommand, UnreadablePng) {
  std::ofstream(cap_ + "/depth/000000.png") << "garbage";
  ExpectOneErrorLine(RunCli("info '" + cap_ + "'", tmp_), "000000.png", "unreadable PNG");
}

TEST_F(InfoCommand, EmptyDepthFolder) {
  fs::remove(cap_ + "/depth/000000.png");
  fs::remove(cap_ + "/depth/000001.png");
  ExpectOneErrorLine(RunCli("info '" + cap_ + "'", tmp_), cap_ + "/depth", "no depth frames");
}

TEST_F(InfoCommand, NoSuchFolder) {
  ExpectOneErrorLine(
      RunCli("info '" + (tmp_ / "nothing") + "'", tmp_), "nothing", "no such capture folder");
}

TEST(SynthCommand, WritesAPresetCaptureThatInfoAccepts) {
  testing::TempDir tmp;
  const std::string cap = tmp / "synth";
  RunResult r = RunCli("synth --preset iphone-single --frames 2 --seed 3 --out '" + cap + "'", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("2 frame(s)"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(cap + "/truth.json"));
  EXPECT_NE(Slurp(cap + "/scene.json").find("\"seed\": 3"), std::string::npos);
  r = RunCli("info '" + cap + "'", tmp);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("truth          1 trees"), std::string::npos) << r.out;
  // Not over an existing capture without --overwrite.
  r = RunCli("synth --preset iphone-single --out '" + cap + "'", tmp);
  ExpectOneErrorLine(r, cap, "already exists");
}

TEST(SynthCommand, BadPresetOrSceneFails) {
  testing::TempDir tmp;
  ExpectOneErrorLine(
      RunCli("synth --preset nope --out '" + (tmp / "x") + "'", tmp), "nope", "unknown preset");
  std::ofstream(tmp / "scene.json") << R"({"stems": [{"dbh_m": 0.3, "colour": "red"}]})";
  ExpectOneErrorLine(
      RunCli("synth --scene '" + (tmp / "scene.json") + "' --out '" + (tmp / "x") + "'", tmp),
      "scene.json",
      "stems[0].colour");
  EXPECT_FALSE(fs::exists(tmp / "x"));
}

}  // namespace
}  // namespace forsense3d

namespace forsense3d {
namespace {

TEST(MeasureCommand, MeasuresTheBundledExampleAndWritesItsOutputs) {
  testing::TempDir tmp;
  const std::string example = std::string(FORSENSE3D_SOURCE_DIR) + "/datasets/examples/d455-single";
  const RunResult r =
      RunCli("measure '" + example + "' --out '" + (tmp / "out") + "' --quiet", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("tree  method frames     ok"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("good"), std::string::npos) << r.out;
  for (const char* f : {"frames.csv", "trees.csv", "results.json"})
    EXPECT_TRUE(fs::exists(tmp / (std::string("out/") + f))) << f;
  EXPECT_EQ(CountLines(Slurp(tmp / "out/frames.csv")), 4);  // header + 3 frames
}

TEST(MeasureCommand, ReportsABadFrameAndMeasuresTheRest) {
  testing::TempDir tmp;
  const std::string cap = tmp / "cap";
  fs::copy(std::string(FORSENSE3D_SOURCE_DIR) + "/datasets/examples/d455-single",
           cap,
           fs::copy_options::recursive);
  std::ofstream(cap + "/depth/000001.png") << "broken";
  const RunResult r = RunCli("measure '" + cap + "' --quiet", tmp);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.err.find("000001.png: unreadable PNG"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("1     3d          2      2"), std::string::npos) << r.out;
}

TEST(MeasureCommand, ATreeWithNoMeasuredFrameSaysWhyFromItsOwnFrames) {
  testing::TempDir tmp;
  const std::string cap = tmp / "cap";
  fs::copy(std::string(FORSENSE3D_SOURCE_DIR) + "/datasets/examples/d455-single",
           cap,
           fs::copy_options::recursive);
  for (const char* f : {"000000", "000001", "000002"})
    std::ofstream(cap + "/depth/" + f + ".png") << "broken";
  const RunResult r = RunCli("measure '" + cap + "' --quiet", tmp);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("no_ok_frames"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("3d: no frame could be measured in full; its first frame: "
                       "unreadable_frame (" +
                       cap + "/depth/000000.png: unreadable PNG"),
            std::string::npos)
      << r.out;
}

TEST(MeasureCommand, ProgressLinesEndInALogFile) {
  // stderr is a file here: one line per frame, none run together.
  testing::TempDir tmp;
  const std::string example = std::string(FORSENSE3D_SOURCE_DIR) + "/datasets/examples/d455-single";
  const RunResult r = RunCli("measure '" + example + "'", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("measuring frame 1/3\nmeasuring frame 2/3\nmeasuring frame 3/3\n"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find('\r'), std::string::npos) << r.err;
}

TEST(Version, PrintsTheVersionAndCommit) {
  testing::TempDir tmp;
  const RunResult r = RunCli("--version", tmp);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("forsense3d 0.", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("(commit "), std::string::npos) << r.out;
}

TEST(InfoCommand2, ATaggedOrBrokenTruthDoesNotCostTheCapture) {
  testing::TempDir tmp;
  const std::string cap = tmp / "cap";
  fs::copy(std::string(FORSENSE3D_SOURCE_DIR) + "/datasets/examples/d455-single",
           cap,
           fs::copy_options::recursive);
  std::ofstream(cap + "/truth.json") << R"({"trees": [{"tree_id": "A-17", "dbh_cm": 30.3}],
      "frames": [{"frame": "000000", "tree_ids": ["A-17"], "stem_pixels": [900]}]})";
  RunResult r = RunCli("info '" + cap + "'", tmp);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("1 trees in truth.json"), std::string::npos) << r.out;
  std::ofstream(cap + "/truth.json") << R"({"trees": [{"dbh_cm": 30.3}]})";
  r = RunCli("info '" + cap + "'", tmp);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("frames"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("truth.json"), std::string::npos) << r.err;
  r = RunCli("measure '" + cap + "' --quiet", tmp);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("good"), std::string::npos) << r.out;
}

TEST(MeasureCommand, RejectsAMalformedCapture) {
  testing::TempDir tmp;
  ExpectOneErrorLine(RunCli("measure '" + (tmp / "none") + "'", tmp), "none", "no such");
}

TEST(MeasureCommand, BothMethodsSideBySide) {
  testing::TempDir tmp;
  const std::string example = std::string(FORSENSE3D_SOURCE_DIR) + "/datasets/examples/d455-single";
  RunResult r =
      RunCli("measure '" + example + "' --method all --out '" + (tmp / "out") + "' --quiet", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("1     3d "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1     2d "), std::string::npos) << r.out;
  EXPECT_EQ(CountLines(Slurp(tmp / "out/frames.csv")), 7);  // header + 3 frames x 2 methods
  EXPECT_EQ(CountLines(Slurp(tmp / "out/trees.csv")), 3);
  r = RunCli("measure '" + example + "' --method 4d", tmp);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("one of: 3d, 2d, all"), std::string::npos) << r.err;
}

TEST(CompareCommand, SuiteMeasuredThenReadBack) {
  testing::TempDir tmp;
  RunResult r =
      RunCli("synth --suite --count 3 --frames 2 --seed 5 --out '" + (tmp / "suite") + "'", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunCli("compare '" + (tmp / "suite") + "' --out '" + (tmp / "cmp") + "' --quiet", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("3 captures, 6 frames"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| 3d | DBH | "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| 2d | DBH | "), std::string::npos) << r.out;
  const std::string accuracy = Slurp(tmp / "cmp/accuracy.csv");
  EXPECT_NE(accuracy.find("frame,2d,dbh_cm,all,all,6,"), std::string::npos) << accuracy;
  EXPECT_NE(accuracy.find("tree,3d,dbh_cm,all,all,3,"), std::string::npos) << accuracy;
  EXPECT_TRUE(fs::exists(tmp / "cmp/report.md"));
  EXPECT_TRUE(fs::exists(tmp / "cmp/measure/suite-000/results.json"));
  EXPECT_TRUE(fs::exists(tmp / "cmp/plots/scatter_dbh.png"));
  EXPECT_TRUE(fs::exists(tmp / "cmp/plots/box_dbh_tilt.png"));
  // The kept measure outputs give the same accuracy table when read back.
  std::string inputs;
  for (const char* n : {"suite-000", "suite-001", "suite-002"})
    inputs += " '" + (tmp / (std::string("cmp/measure/") + n)) + "'";
  r = RunCli("compare" + inputs + " --out '" + (tmp / "cmp2") + "' --quiet --no-plots", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Slurp(tmp / "cmp2/accuracy.csv"), accuracy);
}

TEST(CompareCommand, CaptureWithoutTruthIsSkippedWithAMessage) {
  testing::TempDir tmp;
  testing::WriteSmallCapture(tmp / "cap");
  const RunResult r = RunCli("compare '" + (tmp / "cap") + "' --out '" + (tmp / "cmp") + "'", tmp);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("has no truth.json"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no capture with truth.json"), std::string::npos) << r.err;
}

TEST(RenderCommand, DrawsTheExampleWithoutADisplay) {
  testing::TempDir tmp;
  const std::string example = std::string(FORSENSE3D_SOURCE_DIR) + "/datasets/examples/d455-single";
  // No DISPLAY: the command starts its own Xvfb.
  RunResult r = RunCli("render '" + example + "' --out '" + (tmp / "pics") + "'", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("7 pictures"), std::string::npos) << r.out;
  for (const char* f :
       {"scene_3d.png", "arc_1.4m.png", "profile.png", "overlay_2d.png", "masks.png"}) {
    const cv::Mat img = cv::imread(tmp / (std::string("pics/") + f));
    EXPECT_FALSE(img.empty()) << f;
  }
  r = RunCli("render '" + example + "' --frame nope --out '" + (tmp / "pics2") + "'", tmp);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no frame named \"nope\""), std::string::npos) << r.err;
  // A products file that cannot be read is said before anything is drawn.
  r = RunCli("render '" + example + "' --products '" + (tmp / "none.json") + "' --out '" +
                 (tmp / "pics3") + "'",
             tmp);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("none.json"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "pics3"));
}

TEST(InfoOnClouds, DescribesAPointCloudFile) {
  testing::TempDir tmp;
  WriteLas(tmp / "tree.las", {{1.0, 2.0, 0.5}, {1.5, 2.5, 3.0}, {0.5, 2.2, 1.0}});
  RunResult r = RunCli("info '" + (tmp / "tree.las") + "'", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("LAS 1.2, point format 0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("points         3"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("0.500 .. 3.000 m"), std::string::npos) << r.out;
  std::ofstream(tmp / "tree.laz") << "x";
  ExpectOneErrorLine(RunCli("info '" + (tmp / "tree.laz") + "'", tmp),
                     "tree.laz",
                     "LAZ (compressed LAS) is not supported");
}

TEST(SynthFromCloud, ACylinderScanWithAReferenceIsComparedAtItsHeight) {
  testing::TempDir tmp;
  std::vector<Eigen::Vector3d> pts;
  for (double z = 0.0; z <= 3.5; z += 0.006)
    for (int i = 0; i < 157; ++i) {
      const double a = 2 * M_PI * i / 157;
      pts.emplace_back(5.0 + 0.15 * std::cos(a), 7.0 + 0.15 * std::sin(a), 100.0 + z);
    }
  WriteLas(tmp / "cyl.las", pts, 0.0005);
  // A TreeQSM stem: one cylinder, radius 0.15 m, from the base 4 m up (branch 1).
  std::ofstream(tmp / "qsm.txt") << "0.15\t4\t5\t7\t100\t0\t0\t1\t0\t0\t0\t0.15\t1\t0\t1\n";
  RunResult r =
      RunCli("synth --from-cloud '" + (tmp / "cyl.las") + "' --stem-base 5,7,100 --reference '" +
                 (tmp / "qsm.txt") + "' --distance 2 --height 1.3 --azimuth-count 3 --out '" +
                 (tmp / "cap") + "'",
             tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(Slurp(tmp / "cap/truth.json").find("\"dbh_height_m\": 1.3"), std::string::npos);
  r = RunCli("compare '" + (tmp / "cap") + "' --out '" + (tmp / "cmp") + "' --quiet --no-plots",
             tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(Slurp(tmp / "cmp/measure/cap/results.json")
                .find("\"section_heights_m\": [\n      0.3,\n      1.3,"),
            std::string::npos);
  // The 3d DBH at 1.3 m within 1 cm of the reference's 30 cm.
  const std::string acc = Slurp(tmp / "cmp/accuracy.csv");
  const size_t at = acc.find("tree,3d,dbh_cm,all,all,1,1,");
  ASSERT_NE(at, std::string::npos) << acc;
  EXPECT_LT(std::stod(acc.substr(at + std::string("tree,3d,dbh_cm,all,all,1,1,").size())), 1.0);
  // Without --stem-base the base is estimated, said, and recorded.
  r = RunCli("synth --from-cloud '" + (tmp / "cyl.las") + "' --out '" + (tmp / "cap2") + "'", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("stem base estimated at (5.000, 7.000, 100.000)"), std::string::npos)
      << r.err;
  EXPECT_NE(Slurp(tmp / "cap2/from_cloud.json").find("\"stem_base_estimated\": true"),
            std::string::npos);
  r = RunCli("synth --from-cloud '" + (tmp / "cyl.las") + "' --stem-base 1,2 --out '" +
                 (tmp / "cap3") + "'",
             tmp);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--stem-base"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "cap3"));
}

TEST(LutCommand, ReproducesTable1) {
  testing::TempDir tmp;
  const RunResult r = RunCli("lut --query 30 150 --model paper", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "32.22\n");
  EXPECT_NE(RunCli("lut --query 500 20", tmp).exit_code, 0);
}

// The bad-input matrix (docs/bad-input.md): an empty file of each kind the command line reads,
// a recording of no frames, and an output folder that cannot be written, each one clear error
// line and the exit code the matrix gives.
TEST(BadInput, EmptyFilesNoFramesAndAnUnwritableOutputAreClearErrors) {
  testing::TempDir tmp;
  const std::string cap = tmp / "cap";
  testing::WriteSmallCapture(cap);
  auto empty = [&](const std::string& name) {
    std::ofstream(tmp / name).close();
    return tmp / name;
  };
  for (const char* file : {"a.bag", "a.mcap", "a.db3"})
    ExpectOneErrorLine(RunCli("info '" + empty(file) + "'", tmp), file, "the file is empty");
  ExpectOneErrorLine(RunCli("info '" + empty("a.las") + "'", tmp), "a.las", "too short");
  ExpectOneErrorLine(RunCli("info '" + empty("a.pcd") + "'", tmp), "a.pcd", "not a readable PCD");
  ExpectOneErrorLine(RunCli("info '" + empty("a.ply") + "'", tmp), "a.ply", "not a readable PLY");
  ExpectOneErrorLine(RunCli("info '" + empty("a.xyz") + "'", tmp), "a.xyz", "holds no points");
  // An empty capture.json; an empty TUM depth.txt; an empty rosbag2 metadata.yaml.
  fs::copy(cap, tmp / "c1", fs::copy_options::recursive);
  std::ofstream(tmp / "c1/capture.json").close();
  ExpectOneErrorLine(RunCli("info '" + (tmp / "c1") + "'", tmp), "capture.json", "not valid JSON");
  fs::create_directories(tmp / "tum");
  std::ofstream(tmp / "tum/depth.txt").close();
  std::ofstream(tmp / "tum/calibration.txt") << "525 525 319.5 239.5\n";
  RunResult r = RunCli("info '" + (tmp / "tum") + "'", tmp);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("depth.txt"), std::string::npos) << r.err;
  fs::create_directories(tmp / "r2");
  std::ofstream(tmp / "r2/metadata.yaml").close();
  r = RunCli("info '" + (tmp / "r2") + "' --format rosbag2", tmp);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(r.err.rfind("forsense3d: error: ", 0), 0u) << r.err;
  // Empty option files: a tag list is a warning, a GPS track and a products file are errors.
  const std::string example = std::string(FORSENSE3D_SOURCE_DIR) + "/datasets/examples/d455-single";
  r = RunCli("measure '" + example + "' --quiet --all-trees --tags '" + empty("tags.csv") + "'",
             tmp);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: the tag list is empty"), std::string::npos) << r.err;
  ExpectOneErrorLine(
      RunCli("measure '" + cap + "' --quiet --all-trees --gps '" + empty("gps.csv") + "'", tmp),
      "gps.csv",
      "empty");
  ExpectOneErrorLine(
      RunCli("measure '" + cap + "' --quiet --products '" + empty("p.json") + "'", tmp),
      "p.json",
      "not valid JSON");
  // An empty truth.json costs the comparison, not the measurement.
  fs::copy(cap, tmp / "c2", fs::copy_options::recursive);
  std::ofstream(tmp / "c2/truth.json").close();
  r = RunCli("measure '" + (tmp / "c2") + "' --quiet", tmp);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  // No frames: the range asked for holds none.
  ExpectOneErrorLine(RunCli("measure '" + cap + "' --frames 9: --quiet", tmp),
                     "cap",
                     "no frames in the range asked for");
  // An output folder where a file is.
  std::ofstream(tmp / "afile") << "x";
  r = RunCli("measure '" + cap + "' --quiet --out '" + (tmp / "afile/sub") + "'", tmp);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("afile/sub: cannot create the output folder"), std::string::npos) << r.err;
}

// The disk full mid-write (a file-size limit, so that writes fail as they do on a full disk):
// a clear error, and the output folder as it was before: no half-written file, no mixture.
TEST(BadInput, ADiskFullMidWriteLosesNothing) {
  testing::TempDir tmp;
  const std::string example = std::string(FORSENSE3D_SOURCE_DIR) + "/datasets/examples/d455-single";
  const std::string out = tmp / "out";
  RunResult r = RunCli("measure '" + example + "' --quiet --out '" + out + "'", tmp);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // frames.csv and trees.csv are under 2 KiB and written first; profiles.csv is over it.
  const std::string frames = Slurp(out + "/frames.csv"), trees = Slurp(out + "/trees.csv");
  const std::string profiles = Slurp(out + "/profiles.csv");
  ASSERT_LT(frames.size() + trees.size(), 2048u);
  ASSERT_GT(profiles.size(), 2048u);
  // ulimit -f counts 1 KiB blocks; SIGXFSZ ignored, so a write past it fails with EFBIG.
  const std::string cmd = "ulimit -f 2; trap '' XFSZ; env -u DISPLAY '" +
                          std::string(FORSENSE3D_CLI) + "' measure '" + example +
                          "' --quiet --frames 1: --out '" + out + "' >'" + (tmp / "o.txt") +
                          "' 2>'" + (tmp / "e.txt") + "' </dev/null";
  const int status = std::system(("bash -c \"" + cmd + "\"").c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  const std::string err = Slurp(tmp / "e.txt");
  EXPECT_NE(err.find("write failed: File too large"), std::string::npos) << err;
  EXPECT_EQ(Slurp(out + "/frames.csv"), frames);
  EXPECT_EQ(Slurp(out + "/trees.csv"), trees);
  EXPECT_EQ(Slurp(out + "/profiles.csv"), profiles);
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
}

}  // namespace
}  // namespace forsense3d
