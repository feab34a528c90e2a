#include "forsense3d/pipeline/compare.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "../test_util.hpp"
#include "forsense3d/synth/generate.hpp"
#include "forsense3d/synth/presets.hpp"

namespace forsense3d {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

TEST(ComputeErrorStats, HandComputedValues) {
  // e = 1, 2, 3: MAE 2, RMSE sqrt(14/3), bias 2; estimate = 2 truth exactly.
  const ErrorStats s = ComputeErrorStats({2, 4, 6}, {1, 2, 3});
  EXPECT_EQ(s.n, 3);
  EXPECT_DOUBLE_EQ(s.mae, 2.0);
  EXPECT_NEAR(s.rmse, std::sqrt(14.0 / 3.0), 1e-12);
  EXPECT_DOUBLE_EQ(s.bias, 2.0);
  EXPECT_NEAR(s.slope, 2.0, 1e-12);
  EXPECT_NEAR(s.intercept, 0.0, 1e-12);
  EXPECT_NEAR(s.correlation, 1.0, 1e-12);
  EXPECT_NEAR(s.r2, 1.0, 1e-12);
  // Missing estimates are left out; an anti-correlated pair.
  const ErrorStats t = ComputeErrorStats({3, kNan, 1}, {1, 5, 3});
  EXPECT_EQ(t.n, 2);
  EXPECT_DOUBLE_EQ(t.mae, 2.0);
  EXPECT_DOUBLE_EQ(t.bias, 0.0);
  EXPECT_NEAR(t.correlation, -1.0, 1e-12);
  EXPECT_NEAR(t.slope, -1.0, 1e-12);
  // Constant truth: no line.
  const ErrorStats u = ComputeErrorStats({1, 2}, {1, 1});
  EXPECT_TRUE(std::isnan(u.slope));
  EXPECT_TRUE(std::isnan(ComputeErrorStats({}, {}).mae));
}

TEST(CameraTiltDeg, PitchRollAndPortrait) {
  const double d = M_PI / 180.0;
  EXPECT_NEAR(CameraTiltDeg({0, 1, 0}), 0.0, 1e-9);
  EXPECT_NEAR(CameraTiltDeg({1, 0, 0}), 0.0, 1e-9);                                 // portrait
  EXPECT_NEAR(CameraTiltDeg({0, std::cos(20 * d), std::sin(20 * d)}), 20.0, 1e-9);  // pitch
  EXPECT_NEAR(CameraTiltDeg({std::sin(10 * d), std::cos(10 * d), 0}), 10.0, 1e-9);  // roll
  EXPECT_NEAR(CameraTiltDeg({-std::cos(15 * d), 0, -std::sin(15 * d)}), 15.0, 1e-9);
}

FrameRow Row(const std::string& frame, const std::string& method, double dbh, double s = kNan) {
  FrameRow r;
  r.frame = frame;
  r.method = method;
  r.status = std::isfinite(dbh) ? "ok" : "no_trunk";
  r.d030_cm = r.d270_cm = kNan;
  r.dbh_cm = dbh;
  r.straightness = s;
  return r;
}

CaptureForComparison HandMade() {
  CaptureForComparison c;
  c.name = "hand";
  c.capture.info.depth = Intrinsics{64, 48, 50, 50, 32, 24};
  const double d = M_PI / 180.0;
  for (int i = 0; i < 3; ++i) {
    FrameInfo f;
    f.name = "f" + std::to_string(i);
    // Frames 0 and 1 level, frame 2 pitched 12 degrees.
    f.gravity_in_camera =
        i < 2 ? Eigen::Vector3d(0, 1, 0) : Eigen::Vector3d(0, std::cos(12 * d), std::sin(12 * d));
    c.capture.frames.push_back(f);
  }
  TreeTruth t;
  t.tree_id = 4;
  t.d030_cm = kNan;
  t.dbh_cm = 30.0;
  t.d270_cm = kNan;
  t.straightness_3d = 0.9;
  c.truth.trees.push_back(t);
  for (int i = 0; i < 3; ++i) {
    FrameTruth ft;
    ft.frame = "f" + std::to_string(i);
    ft.tree_ids = {4};
    ft.stem_pixels = {500};
    ft.distances_m = {i == 2 ? 3.5 : 1.5};
    c.truth.frames.push_back(ft);
  }
  CaptureMeasurement& m = c.measurement;
  m.frames = {Row("f0", "3d", 30.5),
              Row("f1", "3d", 29.5),
              Row("f2", "3d", kNan),
              Row("f0", "2d", 31.0, 0.95),
              Row("f1", "2d", 32.0, 0.85),
              Row("f2", "2d", 35.0, 0.5)};
  TreeRow t3, t2;
  t3.method = "3d";
  t3.dbh.value = 30.0;
  t3.d030.value = t3.d270.value = t3.straightness.value = kNan;
  t2.method = "2d";
  t2.dbh.value = 32.5;
  t2.d030.value = t2.d270.value = kNan;
  t2.straightness.value = 0.5;
  m.trees = {t3, t2};
  return c;
}

const AccuracyRow* Find(const Comparison& c,
                        const std::string& level,
                        const std::string& method,
                        const std::string& q,
                        const std::string& g,
                        const std::string& b) {
  for (const AccuracyRow& r : c.accuracy)
    if (r.level == level && r.method == method && r.quantity == q && r.group == g && r.bin == b)
      return &r;
  return nullptr;
}

TEST(CompareWithTruth, MatchesBinsAndAggregates) {
  const Comparison c = CompareWithTruth({HandMade()});
  const AccuracyRow* all3 = Find(c, "frame", "3d", "dbh_cm", "all", "all");
  ASSERT_NE(all3, nullptr);
  EXPECT_EQ(all3->n_expected, 3);  // three frames have a truth ...
  EXPECT_EQ(all3->stats.n, 2);     // ... two were measured
  EXPECT_DOUBLE_EQ(all3->stats.mae, 0.5);
  EXPECT_DOUBLE_EQ(all3->stats.bias, 0.0);
  // Distance bins from truth.json, tilt bins from the frames' gravity.
  const AccuracyRow* near2 = Find(c, "frame", "2d", "dbh_cm", "distance", "1-2 m");
  ASSERT_NE(near2, nullptr);
  EXPECT_EQ(near2->stats.n, 2);
  EXPECT_DOUBLE_EQ(near2->stats.mae, 1.5);
  const AccuracyRow* tilted2 = Find(c, "frame", "2d", "dbh_cm", "tilt", "10-15 deg");
  ASSERT_NE(tilted2, nullptr);
  EXPECT_DOUBLE_EQ(tilted2->stats.mae, 5.0);
  ASSERT_NE(Find(c, "frame", "2d", "dbh_cm", "camera", "64x48"), nullptr);
  // No truth at 0.3 m: no rows for it.
  EXPECT_EQ(Find(c, "frame", "2d", "d030_cm", "all", "all"), nullptr);
  // Tree level.
  const AccuracyRow* tree2 = Find(c, "tree", "2d", "dbh_cm", "all", "all");
  ASSERT_NE(tree2, nullptr);
  EXPECT_DOUBLE_EQ(tree2->stats.bias, 2.5);
  const AccuracyRow* st = Find(c, "frame", "2d", "straightness", "all", "all");
  ASSERT_NE(st, nullptr);
  EXPECT_NEAR(st->stats.mae, (0.05 + 0.05 + 0.4) / 3.0, 1e-12);
  // Repeatability of the 3d DBH: values 30.5 and 29.5.
  bool found = false;
  for (const RepeatabilityRow& r : c.repeatability)
    if (r.method == "3d" && r.quantity == "dbh_cm") {
      found = true;
      EXPECT_EQ(r.n_trees, 1);
      EXPECT_NEAR(r.mean_sd, std::sqrt(0.5), 1e-12);
      EXPECT_NEAR(r.mean_pair_difference, 1.0, 1e-12);
    }
  EXPECT_TRUE(found);
  // The outputs.
  const std::string csv = AccuracyCsv(c);
  EXPECT_EQ(csv.rfind("level,method,quantity,group,bin,n_expected,n,mae,rmse,bias,r2,", 0), 0u);
  EXPECT_NE(csv.find("frame,3d,dbh_cm,all,all,3,2,0.5000,"), std::string::npos) << csv;
  EXPECT_NE(MatchedCsv(c).find("frame,hand,f2,2d,dbh_cm,4,35.0000,30.0000,5.0000,3.500,12.00"),
            std::string::npos)
      << MatchedCsv(c);
  const std::string tables = FormatComparisonTables(c);
  EXPECT_NE(tables.find("| 2d | DBH | 3 / 3 |"), std::string::npos) << tables;
  EXPECT_NE(tables.find("| 10-15 deg |"), std::string::npos) << tables;
}

TEST(CompareWithTruth, FrameMatchesTheTreeWithMostPixels) {
  CaptureForComparison c = HandMade();
  TreeTruth other;
  other.tree_id = 9;
  other.dbh_cm = 50.0;
  c.truth.trees.push_back(other);
  c.truth.frames[1].tree_ids = {4, 9};
  c.truth.frames[1].stem_pixels = {100, 900};
  c.truth.frames[1].distances_m = {1.5, 2.5};
  const Comparison cmp = CompareWithTruth({c});
  for (const MatchedValue& v : cmp.frame_values)
    if (v.frame == "f1" && v.quantity == "dbh_cm") {
      EXPECT_EQ(v.tree_id, 9);
      EXPECT_DOUBLE_EQ(v.truth, 50.0);
      EXPECT_DOUBLE_EQ(v.distance_m, 2.5);
    }
  // The capture's tree is still tree 4 (most pixels overall).
  for (const MatchedValue& v : cmp.tree_values) EXPECT_EQ(v.tree_id, 4);
}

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

TEST(ReadMeasurementResults, ReadsWhatWriteMeasurementWrote) {
  testing::TempDir tmp;
  CaptureMeasurement m = HandMade().measurement;
  WriteMeasurement(tmp / "out", "/some/capture", m, {});
  std::string capture;
  const CaptureMeasurement r = ReadMeasurementResults(tmp / "out/results.json", &capture);
  EXPECT_EQ(capture, "/some/capture");
  ASSERT_EQ(r.frames.size(), m.frames.size());
  for (size_t i = 0; i < r.frames.size(); ++i) {
    EXPECT_EQ(r.frames[i].method, m.frames[i].method);
    EXPECT_EQ(r.frames[i].status, m.frames[i].status);
    if (std::isfinite(m.frames[i].dbh_cm))
      EXPECT_NEAR(r.frames[i].dbh_cm, m.frames[i].dbh_cm, 1e-9);
    if (std::isfinite(m.frames[i].straightness))
      EXPECT_NEAR(r.frames[i].straightness, m.frames[i].straightness, 1e-9);
  }
  ASSERT_EQ(r.trees.size(), 2u);
  EXPECT_NEAR(r.trees[1].dbh.value, 32.5, 1e-9);
  EXPECT_NEAR(r.trees[1].straightness.value, 0.5, 1e-9);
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

}  // namespace
}  // namespace forsense3d
