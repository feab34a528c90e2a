#include "forsense3d/measure/orientation.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "forsense3d/measure/ground_plane.hpp"
#include "synthetic_frame.hpp"

namespace forsense3d {
namespace {

TEST(EstimateTrunkOrientation, FindsTheAxisOfALeaningStemAndBreastHeight) {
  synth::Scene s = testing::UprightStem(0.3, 2.0, true);
  s.stems[0].lean_deg = 15.0;
  s.stems[0].lean_azimuth_deg = 45.0;
  const testing::SyntheticLift f = testing::Lift(s);
  const testing::Segmented seg = testing::Segment(f);
  const GroundPlaneResult& plane = seg.plane;
  const TrunkSegmentation& t = seg.trunk;
  const ScanAxis axis = ChooseScanAxis(f.gravity);
  const OrientationResult o = EstimateTrunkOrientation(
      f.cloud, TrunkRuns(f.cloud, t.mask.data, axis), plane.plane, f.gravity, axis);
  ASSERT_EQ(o.status, MeasureStatus::kOk);
  int used = 0;
  for (const StripeLine& sl : o.stripes) used += sl.used;
  EXPECT_EQ(used, 4);
  const Eigen::Vector3d truth = f.frame.pose.world_from_camera.transpose() *
                                synth::CaptureSynthesizer(s).geometry().stems()[0].axis();
  EXPECT_LT(std::acos(std::min(1.0, o.axis_in_camera.dot(truth))) * 180.0 / M_PI, 0.3);
  EXPECT_NEAR(o.lean_deg, 15.0, 0.3);
  // c0 sits at breast height along the axis, on the stem.
  EXPECT_NEAR(HeightAlongAxis(plane.plane, o.axis_in_camera, o.c0_in_camera), 1.4, 0.02);
  ASSERT_GE(o.c0_px.x(), 0);
  EXPECT_EQ(f.frame.exact.kind[static_cast<size_t>(o.c0_px.y()) * f.cloud.width_px + o.c0_px.x()],
            static_cast<uint8_t>(synth::HitKind::kStem));
}

TEST(HeightAlongAxis, IsThePlaneDistanceOverTheAxisCosine) {
  Plane p;
  p.normal_up = Eigen::Vector3d(0, -1, 0);
  p.offset_m = 1.5;  // the camera is 1.5 m above the ground
  const Eigen::Vector3d axis = Eigen::Vector3d(std::sin(0.3), -std::cos(0.3), 0.0);
  EXPECT_NEAR(HeightAlongAxis(p, axis, Eigen::Vector3d(0, 0.1, 2)), 1.4 / std::cos(0.3), 1e-12);
}

TEST(EstimateTrunkOrientation, NoTrunkNoOrientation) {
  const testing::SyntheticLift f = testing::Lift(testing::UprightStem(0.3, 2.0, false));
  const PixelMask empty(f.cloud.width_px, f.cloud.height_px);
  Plane p;
  p.normal_up = -f.gravity;
  p.offset_m = 1.4;
  const std::vector<ScanRun> runs = TrunkRuns(f.cloud, empty.data, ScanAxis::kRows);
  EXPECT_TRUE(runs.empty());
  EXPECT_EQ(EstimateTrunkOrientation(f.cloud, runs, p, f.gravity, ScanAxis::kRows).status,
            MeasureStatus::kNoOrientation);
}

}  // namespace
}  // namespace forsense3d
