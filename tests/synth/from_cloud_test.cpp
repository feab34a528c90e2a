#include "forsense3d/synth/from_cloud.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "../test_util.hpp"
#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/capture_folder.hpp"
#include "forsense3d/io/point_cloud.hpp"
#include "forsense3d/io/truth.hpp"
#include "forsense3d/walkby/measure_capture.hpp"

namespace forsense3d::synth {
namespace {

std::string RealData(const std::string& rel) {
  return std::string(FORSENSE3D_SOURCE_DIR) + "/../shared/data/real/" + rel;
}

std::vector<Eigen::Vector3d> Cylinder(double radius, double height, double spacing) {
  std::vector<Eigen::Vector3d> pts;
  const int around = static_cast<int>(std::round(2 * M_PI * radius / spacing));
  for (double z = 0.0; z <= height; z += spacing)
    for (int i = 0; i < around; ++i) {
      const double a = 2 * M_PI * i / around;
      pts.emplace_back(1.0 + radius * std::cos(a), -2.0 + radius * std::sin(a), 10.0 + z);
    }
  return pts;
}

TEST(ReadQsmReference, ReproducesTheDocumentedStemDiameters) {
  if (!std::filesystem::exists(RealData("README.md"))) GTEST_SKIP() << "no real data";
  // ../shared/data/real/README.md: aRchi Tree_1 49.4 / 49.4 / 51.7 cm above z = 0.646 m,
  // rTwig 8.9 / 7.9 / 4.0 cm above z = 253.889 m.
  const StemReference a = ReadQsmReference(RealData("archi/Tree_1_TreeQSM.txt"), 0.646);
  EXPECT_EQ(a.source, "TreeQSM");
  EXPECT_NEAR(a.d030_cm, 49.4, 0.05);
  EXPECT_NEAR(a.d130_cm, 49.4, 0.05);
  EXPECT_NEAR(a.d270_cm, 51.7, 0.05);
  const StemReference r = ReadQsmReference(RealData("rtwig/QSM.csv"), 253.889);
  EXPECT_EQ(r.source, "rTwig QSM");
  EXPECT_NEAR(r.d030_cm, 8.9, 0.05);
  EXPECT_NEAR(r.d130_cm, 7.9, 0.05);
  EXPECT_NEAR(r.d270_cm, 4.0, 0.05);
}

TEST(ReadQsmReference, MalformedFilesAreNamed) {
  testing::TempDir tmp;
  std::ofstream(tmp / "bad.txt") << "0.1 0.2 x\n";
  EXPECT_THROW(ReadQsmReference(tmp / "bad.txt", 0.0), CaptureError);
  std::ofstream(tmp / "nostem.txt") << "0.1 1 0 0 0 0 0 1 0 0 0 0.1 2 1 1\n";
  try {
    ReadQsmReference(tmp / "nostem.txt", 0.0);
    FAIL();
  } catch (const CaptureError& e) {
    EXPECT_NE(std::string(e.what()).find("no stem cylinders"), std::string::npos);
  }
}

TEST(EstimateStemBase, FindsTheFootOfAnUprightStem) {
  const Eigen::Vector3d b = EstimateStemBase(Cylinder(0.15, 3.0, 0.01));
  EXPECT_NEAR(b.x(), 1.0, 0.002);
  EXPECT_NEAR(b.y(), -2.0, 0.002);
  EXPECT_NEAR(b.z(), 10.0, 1e-9);  // the lowest ring is dense
}

TEST(EstimateStemBase, FindsTheStemInAPlotClippedAroundIt) {
  // A stem off the middle of a 2.5 m square of rough ground (more points than the stem), a
  // branch on one side, a few strays below the ground.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> side(-1.25, 1.25);
  std::normal_distribution<double> rough(0.0, 0.03);
  std::vector<Eigen::Vector3d> pts = Cylinder(0.12, 4.0, 0.01);
  for (int i = 0; i < 40000; ++i)
    pts.emplace_back(1.4 + side(rng), -2.4 + side(rng), 10.0 + rough(rng));
  for (double t = 0.0; t < 1.2; t += 0.005) pts.emplace_back(1.0 + t, -2.0, 11.2 + 0.3 * t);
  for (int i = 0; i < 50; ++i) pts.emplace_back(1.4 + side(rng), -2.4 + side(rng), 9.6);
  const Eigen::Vector3d b = EstimateStemBase(pts);
  EXPECT_NEAR(b.x(), 1.0, 0.02);
  EXPECT_NEAR(b.y(), -2.0, 0.02);
  EXPECT_NEAR(b.z(), 10.0 - 0.07, 0.04);  // the low side of the rough ground
}

TEST(SliceStem, MeasuresTheScansOwnSectionAndItsGaps) {
  // A 30 cm cylinder scanned all round except a 90-degree gap facing +y.
  std::vector<Eigen::Vector3d> pts;
  for (const Eigen::Vector3d& p : Cylinder(0.15, 3.0, 0.01)) {
    const double a = std::atan2(p.y() + 2.0, p.x() - 1.0) * 180.0 / M_PI;
    if (std::abs(a - 90.0) > 45.0) pts.push_back(p);
  }
  const StemSlice s = SliceStem(pts, {1.0, -2.0, 10.0}, 1.3);
  EXPECT_NEAR(s.circle_diameter_cm, 30.0, 0.2);
  EXPECT_NEAR(s.centre_m.x(), 1.0, 0.003);
  EXPECT_NEAR(s.centre_m.y(), -2.0, 0.003);
  EXPECT_GT(s.girth_diameter_cm, 28.0);  // the hull bridges the gap with a chord
  EXPECT_LT(s.girth_diameter_cm, 30.1);
  EXPECT_NEAR(s.caliper_max_cm, 30.0, 0.2);
  EXPECT_GT(s.caliper_min_cm, 24.0);
  // Seen from -y the whole facing side is scanned; from +y the middle of it is missing.
  EXPECT_DOUBLE_EQ(VisibleScanCoverage(s, -90.0), 1.0);
  EXPECT_LT(VisibleScanCoverage(s, 90.0), 0.5);  // 50 of its 140 degrees
  EXPECT_GT(VisibleScanCoverage(s, 0.0), 0.6);
  // No stem there: no circle, no coverage.
  const StemSlice none = SliceStem(pts, {1.0, -2.0, 10.0}, 5.0);
  EXPECT_TRUE(std::isnan(none.circle_diameter_cm));
  EXPECT_TRUE(std::isnan(VisibleScanCoverage(none, 0.0)));
}

TEST(WriteCloudCapture, ACylinderScanMeasuresAsTheCylinder) {
  testing::TempDir tmp;
  WriteLas(tmp / "cyl.las", Cylinder(0.15, 3.5, 0.006), 0.0005);
  CloudCaptureSpec spec;
  spec.cloud_path = tmp / "cyl.las";
  spec.stem_base_m = {1.0, -2.0, 10.0};
  spec.distance_m = 2.0;
  spec.azimuths_deg = {0.0, 120.0, 240.0};
  WriteCloudCapture(spec, tmp / "cap", false);
  const Capture cap = OpenCapture(tmp / "cap");
  ASSERT_EQ(cap.frames.size(), 3u);
  const CaptureTruth truth = ReadTruth(cap.truth_path);
  ASSERT_EQ(truth.frames.size(), 3u);
  EXPECT_GT(truth.frames[0].stem_pixels[0], 5000);
  EXPECT_TRUE(std::isnan(truth.trees[0].dbh_cm));  // no reference given
  EXPECT_TRUE(std::filesystem::exists(tmp / "cap/from_cloud.json"));
  MeasureOptions options;
  options.methods = MethodSelection::kAll;
  const CaptureMeasurement m = MeasureCapture(cap, options);
  ASSERT_EQ(m.trees.size(), 2u);
  EXPECT_EQ(m.trees[0].n_frames_ok, 3);
  EXPECT_NEAR(m.trees[0].Get(Quantity::kDbh).value, 30.0, 1.0);  // 3d, with the D455's noise
  EXPECT_NEAR(m.trees[1].Get(Quantity::kDbh).value, 30.0, 2.0);  // 2d
}

}  // namespace
}  // namespace forsense3d::synth
