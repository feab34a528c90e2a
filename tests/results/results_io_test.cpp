#include "forsense3d/results/results_io.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "../hand_made_comparison.hpp"
#include "../test_util.hpp"
#include "forsense3d/io/capture_folder.hpp"
#include "forsense3d/synth/generate.hpp"
#include "forsense3d/synth/presets.hpp"
#include "forsense3d/walkby/measure_capture.hpp"

namespace forsense3d {
namespace {

TEST(ReadMeasurementResults, WritingWhatWasReadGivesTheSameFiles) {
  testing::TempDir tmp;
  synth::Scene scene = synth::ParseSceneJson(synth::ScenePresetByName("iphone-single").json);
  scene.walk.num_frames = 4;
  synth::WriteSyntheticCapture(scene, "", tmp / "cap", false);
  std::ofstream(tmp / "cap/depth/000002.png") << "broken";
  MeasureOptions options;
  options.methods = MethodSelection::kAll;
  const CaptureMeasurement m = MeasureCapture(OpenCapture(tmp / "cap"), options);
  WriteMeasurement(tmp / "a", tmp / "cap", m, options);
  std::string capture;
  const CaptureMeasurement r = ReadMeasurementResults(tmp / "a/results.json", &capture);
  EXPECT_EQ(capture, tmp / "cap");
  EXPECT_EQ(r.num_unreadable, 1);
  WriteMeasurement(tmp / "b", capture, r, options);
  for (const char* f : {"frames.csv", "trees.csv", "results.json"})
    EXPECT_EQ(testing::Slurp(tmp / (std::string("a/") + f)),
              testing::Slurp(tmp / (std::string("b/") + f)))
        << f;
}

TEST(ReadProfilesCsv, ProfilesAndLogsReadBackToTheSameFiles) {
  testing::TempDir tmp;
  synth::Scene scene = synth::ParseSceneJson(synth::ScenePresetByName("d455-single").json);
  scene.walk.num_frames = 3;
  synth::WriteSyntheticCapture(scene, "", tmp / "cap", false);
  const CaptureMeasurement m = MeasureCapture(OpenCapture(tmp / "cap"));
  WriteMeasurement(tmp / "a", tmp / "cap", m, {});
  const std::vector<ProfileRow> profiles = ReadProfilesCsv(tmp / "a/profiles.csv");
  const std::vector<LogRow> logs = ReadLogsCsv(tmp / "a/logs.csv");
  ASSERT_EQ(profiles.size(), m.profiles.size());
  ASSERT_EQ(logs.size(), m.logs.size());
  ASSERT_FALSE(logs.empty());
  EXPECT_EQ(ProfilesCsv(profiles), testing::Slurp(tmp / "a/profiles.csv"));
  EXPECT_EQ(LogsCsv(logs), testing::Slurp(tmp / "a/logs.csv"));
  for (size_t i = 0; i < logs.size(); ++i) {
    EXPECT_EQ(logs[i].product, m.logs[i].product);
    EXPECT_NEAR(logs[i].volume_m3, m.logs[i].volume_m3, 1e-6);  // written to 1 cm^3
  }
  std::ofstream(tmp / "bad.csv") << "tree_id,frame,height_m\n1,a,high\n";
  EXPECT_THROW(ReadProfilesCsv(tmp / "bad.csv"), CaptureError);
}

TEST(ReadMeasurementResults, ReadsWhatWriteMeasurementWrote) {
  testing::TempDir tmp;
  CaptureMeasurement m = testing::HandMade().measurement;
  m.trees[1].forked = true;
  m.trees[1].fork_group = 4;
  m.trees[1].fork_height_m = 0.8;
  m.frames[0].fork_height_m = 0.75;
  WriteMeasurement(tmp / "out", "/some/capture", m, {});
  std::string capture;
  const CaptureMeasurement r = ReadMeasurementResults(tmp / "out/results.json", &capture);
  EXPECT_EQ(capture, "/some/capture");
  ASSERT_EQ(r.frames.size(), m.frames.size());
  for (size_t i = 0; i < r.frames.size(); ++i) {
    EXPECT_EQ(r.frames[i].method, m.frames[i].method);
    EXPECT_EQ(r.frames[i].status, m.frames[i].status);
    const double dbh = m.frames[i].Value(Quantity::kDbh);
    if (std::isfinite(dbh)) EXPECT_NEAR(r.frames[i].Value(Quantity::kDbh), dbh, 1e-9);
    if (std::isfinite(m.frames[i].straightness))
      EXPECT_NEAR(r.frames[i].straightness, m.frames[i].straightness, 1e-9);
  }
  ASSERT_EQ(r.trees.size(), 2u);
  EXPECT_NEAR(r.trees[1].Get(Quantity::kDbh).value, 32.5, 1e-9);
  EXPECT_NEAR(r.trees[1].straightness.value, 0.5, 1e-9);
  EXPECT_FALSE(r.trees[0].forked);
  EXPECT_TRUE(r.trees[1].forked);
  EXPECT_EQ(r.trees[1].fork_group, 4);
  EXPECT_DOUBLE_EQ(r.trees[1].fork_height_m, 0.8);
  EXPECT_DOUBLE_EQ(r.frames[0].fork_height_m, 0.75);
  const std::vector<TreeRow> csv = ReadTreesCsv(tmp / "out/trees.csv");
  ASSERT_EQ(csv.size(), 2u);
  EXPECT_TRUE(csv[1].forked);
  EXPECT_EQ(csv[1].fork_group, 4);
  EXPECT_NEAR(csv[1].fork_height_m, 0.8, 1e-9);
}

TEST(ReadMeasurementResults, TheSensorAndDeviceComeBack) {
  testing::TempDir tmp;
  CaptureMeasurement m = testing::HandMade().measurement;
  WriteMeasurement(tmp / "plain", "/c", m, {});
  const CaptureMeasurement plain = ReadMeasurementResults(tmp / "plain/results.json", nullptr);
  EXPECT_TRUE(plain.sensor.empty());
  EXPECT_TRUE(plain.device.empty());
  m.sensor = "Intel RealSense D435";
  m.device.name = "Intel RealSense D435";
  m.device.serial_number = "728612070259";
  m.device.firmware_version = "05.09.14.00";
  m.device.records = {{"Name", "Intel RealSense D435"}, {"Serial Number", "728612070259"}};
  WriteMeasurement(tmp / "out", "/c", m, {});
  const CaptureMeasurement r = ReadMeasurementResults(tmp / "out/results.json", nullptr);
  EXPECT_EQ(r.sensor, m.sensor);
  EXPECT_EQ(r.device.name, m.device.name);
  EXPECT_EQ(r.device.serial_number, m.device.serial_number);
  EXPECT_EQ(r.device.firmware_version, m.device.firmware_version);
  EXPECT_EQ(r.device.records, m.device.records);  // by key, as results.json holds them
}

TEST(ReadMeasurementResults, AWalkBysFrameOfNoTreeComesBackWithoutOne) {
  // A walk-by's frame where no stem could be placed has tree_id "" in results.json.
  testing::TempDir tmp;
  CaptureMeasurement m = testing::HandMade().measurement;
  ASSERT_FALSE(m.frames.empty());
  m.frames.back().tree_id = "";
  WriteMeasurement(tmp / "out", "/c", m, {});
  const CaptureMeasurement r = ReadMeasurementResults(tmp / "out/results.json", nullptr);
  ASSERT_EQ(r.frames.size(), m.frames.size());
  EXPECT_EQ(r.frames.back().tree_id, "");
  EXPECT_EQ(r.frames.front().tree_id, m.frames.front().tree_id);
}

TEST(ReadMeasurementResults, MalformedFileNamesItself) {
  testing::TempDir tmp;
  std::ofstream(tmp / "results.json") << "{\"frames\": 3}";
  try {
    ReadMeasurementResults(tmp / "results.json", nullptr);
    FAIL();
  } catch (const CaptureError& e) {
    EXPECT_EQ(e.file(), tmp / "results.json");
  }
}

TEST(ReadFramesCsv, ReadsBackWhatWasWritten) {
  testing::TempDir tmp;
  synth::Scene scene = synth::ParseSceneJson(synth::ScenePresetByName("d455-single").json);
  scene.walk.num_frames = 3;
  synth::WriteSyntheticCapture(scene, "", tmp / "cap", false);
  std::ofstream(tmp / "cap/depth/000001.png") << "broken";
  MeasureOptions options;
  options.methods = MethodSelection::kAll;
  CaptureMeasurement m = MeasureCapture(OpenCapture(tmp / "cap"), options);
  m.frames[0].detail = "a detail, with a comma and \"quotes\"";
  WriteMeasurement(tmp / "a", tmp / "cap", m, options);
  const std::vector<FrameRow> frames = ReadFramesCsv(tmp / "a/frames.csv");
  const std::vector<TreeRow> trees = ReadTreesCsv(tmp / "a/trees.csv");
  ASSERT_EQ(frames.size(), m.frames.size());
  ASSERT_EQ(trees.size(), m.trees.size());
  for (size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i].frame, m.frames[i].frame);
    EXPECT_EQ(frames[i].method, m.frames[i].method);
    EXPECT_EQ(frames[i].status, m.frames[i].status);
    EXPECT_EQ(frames[i].detail, m.frames[i].detail);
    EXPECT_EQ(frames[i].height_status, m.frames[i].height_status);
    EXPECT_EQ(frames[i].straightness_status, m.frames[i].straightness_status);
    EXPECT_EQ(frames[i].gravity, m.frames[i].gravity);
    EXPECT_EQ(frames[i].sweep_direction, m.frames[i].sweep_direction);
    if (std::isfinite(m.frames[i].max_sagitta_cm))
      EXPECT_NEAR(frames[i].max_sagitta_cm, m.frames[i].max_sagitta_cm, 0.006);
    for (Quantity q : kQuantities) {
      const double v = m.frames[i].Value(q);
      if (std::isfinite(v))
        EXPECT_NEAR(frames[i].Value(q), v, 0.006);  // written to 2 (diameters) or 4 places
      else
        EXPECT_TRUE(std::isnan(frames[i].Value(q)));
    }
  }
  EXPECT_EQ(frames[2].status, MeasureStatus::kUnreadableFrame);
  for (size_t i = 0; i < trees.size(); ++i) {
    EXPECT_EQ(trees[i].method, m.trees[i].method);
    EXPECT_EQ(trees[i].quality, m.trees[i].quality);
    EXPECT_EQ(trees[i].diameter_rule, m.trees[i].diameter_rule);
    EXPECT_EQ(trees[i].n_frames_ok, m.trees[i].n_frames_ok);
    EXPECT_NEAR(trees[i].Get(Quantity::kDbh).value, m.trees[i].Get(Quantity::kDbh).value, 0.006);
    EXPECT_EQ(trees[i].Get(Quantity::kDbh).num_used, m.trees[i].Get(Quantity::kDbh).num_used);
  }
  // The CSV written from what was read is the same file.
  EXPECT_EQ(FramesCsv(frames), testing::Slurp(tmp / "a/frames.csv"));
  EXPECT_EQ(TreesCsv(trees), testing::Slurp(tmp / "a/trees.csv"));
}

TEST(ResultsIo, TreeTagsRoundTripAndNumbersStayNumbers) {
  CaptureMeasurement m = testing::HandMade().measurement;
  for (FrameRow& r : m.frames) r.tree_id = "plot3-042";
  m.trees[0].tree_id = "plot3-042";
  m.trees[1].tree_id = "17";
  testing::TempDir tmp;
  WriteMeasurement(tmp / "out", "/c", m, {});
  const std::string json = testing::Slurp(tmp / "out/results.json");
  EXPECT_NE(json.find("\"tree_id\": \"plot3-042\""), std::string::npos);
  EXPECT_NE(json.find("\"tree_id\": 17"), std::string::npos);
  const CaptureMeasurement r = ReadMeasurementResults(tmp / "out/results.json", nullptr);
  EXPECT_EQ(r.frames[0].tree_id, "plot3-042");
  EXPECT_EQ(r.trees[1].tree_id, "17");
  EXPECT_EQ(ReadFramesCsv(tmp / "out/frames.csv")[0].tree_id, "plot3-042");
  EXPECT_EQ(ReadTreesCsv(tmp / "out/trees.csv")[1].tree_id, "17");
}

TEST(ResultsIo, MalformedCsvNamesTheFileAndLine) {
  testing::TempDir tmp;
  std::ofstream(tmp / "frames.csv") << "frame,tree_id,method,status\n000000,1,3d,ok\n000001,1,3d\n";
  try {
    ReadFramesCsv(tmp / "frames.csv");
    FAIL();
  } catch (const CaptureError& e) {
    EXPECT_EQ(e.file(), tmp / "frames.csv");
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
  }
  std::ofstream(tmp / "bad.csv") << "frame,tree_id,method,status\n000000,1,4d,ok\n";
  try {
    ReadFramesCsv(tmp / "bad.csv");
    FAIL();
  } catch (const CaptureError& e) {
    EXPECT_NE(std::string(e.what()).find("method"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ReadTreesCsv(tmp / "missing.csv"), CaptureError);
}

// Counts read back are 0 .. 1e9 (two of them add up inside an int): a results file with a
// count out of that range is the file's error, not an overflow.
TEST(ReadMeasurementResults, ACountOutOfRangeIsTheFilesError) {
  testing::TempDir tmp;
  WriteMeasurement(tmp / "out", "/some/capture", testing::HandMade().measurement, {});
  std::string json = testing::Slurp(tmp / "out/results.json");
  const size_t at = json.find("\"n_used\": ");
  ASSERT_NE(at, std::string::npos);
  const size_t end = json.find_first_of(",\n}", at + 10);
  json.replace(at, end - at, "\"n_used\": 2147483647");
  std::ofstream(tmp / "big.json") << json;
  try {
    ReadMeasurementResults(tmp / "big.json", nullptr);
    ADD_FAILURE() << "no error";
  } catch (const CaptureError& e) {
    EXPECT_NE(std::string(e.what()).find("n_used is not a count"), std::string::npos) << e.what();
  }
  std::string csv = testing::Slurp(tmp / "out/trees.csv");
  const std::vector<TreeRow> ok = ReadTreesCsv(tmp / "out/trees.csv");
  ASSERT_FALSE(ok.empty());
  // The first tree's n_frames is a count column: made negative.
  const size_t header_end = csv.find('\n');
  const std::string header = csv.substr(0, header_end);
  int column = 0;
  for (size_t k = 0, start = 0; k <= header.size(); ++k)
    if (k == header.size() || header[k] == ',') {
      if (header.substr(start, k - start) == "n_frames") break;
      ++column, start = k + 1;
    }
  size_t cell = header_end + 1;
  for (int c = 0; c < column; ++c) cell = csv.find(',', cell) + 1;
  const size_t cell_end = csv.find_first_of(",\n", cell);
  csv.replace(cell, cell_end - cell, "-5");
  std::ofstream(tmp / "bad.csv") << csv;
  EXPECT_THROW(ReadTreesCsv(tmp / "bad.csv"), CaptureError);
}

}  // namespace
}  // namespace forsense3d
