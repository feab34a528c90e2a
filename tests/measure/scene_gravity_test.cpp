#include "forsense3d/measure/scene_gravity.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "synthetic_frame.hpp"

namespace forsense3d {
namespace {

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

synth::Scene Stem(double d_m, double distance_m, double pitch_deg, double roll_deg) {
  synth::Scene s = testing::UprightStem(d_m, distance_m, false);
  s.stems[0].height_m = 12.0;
  s.camera.pitch_deg = pitch_deg;
  s.camera.roll_deg = roll_deg;
  return s;
}

TEST(EstimateSceneGravity, StemAxisWhenNoGroundIsInView) {
  synth::Scene s = Stem(0.25, 1.5, -12.0, 6.0);
  s.ground.enabled = false;
  const testing::SyntheticLift f = testing::Lift(s, true);
  const SceneGravityResult r = EstimateSceneGravity(f.cloud, f.normals);
  ASSERT_TRUE(r.found_stem);
  EXPECT_EQ(r.gravity.origin, GravityOrigin::kStemAxis) << r.detail;
  EXPECT_LT(AngleDeg(r.gravity.down_in_camera, f.gravity), 2.0);
  EXPECT_LT(AngleDeg(-r.stem_axis_in_camera, f.gravity), 2.0);
}

TEST(EstimateSceneGravity, StemAxisInPortrait) {
  synth::Scene s = Stem(0.30, 2.0, 5.0, 0.0);
  s.ground.enabled = false;
  s.camera.portrait = true;
  const testing::SyntheticLift f = testing::Lift(s, true);
  const SceneGravityResult r = EstimateSceneGravity(f.cloud, f.normals);
  ASSERT_EQ(r.gravity.origin, GravityOrigin::kStemAxis) << r.detail;
  // The axis is found; which end is up is the image prior's guess (+x down).
  EXPECT_LT(std::min(AngleDeg(r.gravity.down_in_camera, f.gravity),
                     AngleDeg(-r.gravity.down_in_camera, f.gravity)),
            2.0);
  EXPECT_GT(std::abs(r.gravity.down_in_camera.x()), 0.9);
}

class GroundAndWall : public ::testing::TestWithParam<double> {};

TEST_P(GroundAndWall, TheGroundTheStemStandsOnNotTheWallBehindIt) {
  // A camera low and pitched down at a stem's foot, a wall close behind the stem filling the
  // upper part of the view: the wall is the larger plane.
  synth::Scene s = Stem(0.08, 0.8, GetParam(), 4.0);
  s.camera.height_m = 0.6;
  synth::WallSpec wall;
  wall.point_m = Eigen::Vector3d(0.0, 0.5, 0.0);  // 0.5 m behind the stem, facing the camera
  wall.normal = Eigen::Vector3d(0.0, -1.0, 0.0);
  s.camera.azimuth_deg = -90.0;
  s.walls.push_back(wall);
  const testing::SyntheticLift f = testing::Lift(s, true);
  const SceneGravityResult r = EstimateSceneGravity(f.cloud, f.normals);
  ASSERT_GE(r.candidates.size(), 2u);
  ASSERT_TRUE(r.found_stem);
  EXPECT_EQ(r.gravity.origin, GravityOrigin::kGround) << r.detail;
  EXPECT_LT(AngleDeg(r.gravity.down_in_camera, f.gravity), 1.0);
  ASSERT_GT(r.chosen_candidate, -1);
  EXPECT_NEAR(r.candidates[static_cast<size_t>(r.chosen_candidate)].camera_height_m, 0.6, 0.02);
  // The wall, when it is the larger plane, is not taken: no stem stands upright on it.
  if (r.chosen_candidate > 0) EXPECT_FALSE(r.candidates[0].consistent);
}

// Pitched down 30 degrees the ground is the larger plane, 10 degrees the wall.
INSTANTIATE_TEST_SUITE_P(Pitch, GroundAndWall, ::testing::Values(-30.0, -10.0));

TEST(EstimateSceneGravity, LevelGroundWithoutAStem) {
  // Level ground and a wall far behind: the ground is the larger plane.
  synth::Scene s = Stem(0.25, 2.0, -35.0, 3.0);
  s.stems.clear();
  s.walls.push_back({Eigen::Vector3d(0.0, 12.0, 0.0), Eigen::Vector3d(0.0, -1.0, 0.0)});
  s.camera.position_m = Eigen::Vector3d(0.0, -2.0, 1.4);
  s.camera.yaw_deg = 90.0;
  const testing::SyntheticLift f = testing::Lift(s, true);
  const SceneGravityResult r = EstimateSceneGravity(f.cloud, f.normals);
  EXPECT_FALSE(r.found_stem);
  EXPECT_EQ(r.gravity.origin, GravityOrigin::kGround) << r.detail;
  EXPECT_LT(AngleDeg(r.gravity.down_in_camera, f.gravity), 1.0);
}

TEST(EstimateSceneGravity, AssumedWhenTheSceneSaysNothing) {
  const Intrinsics k{320, 240, 250.0, 250.0, 159.5, 119.5};
  const OrganisedCloud cloud = LiftToCloud(DepthImage(320, 240), k);
  const SceneGravityResult r = EstimateSceneGravity(cloud, ComputeNormals(cloud));
  EXPECT_EQ(r.gravity.origin, GravityOrigin::kAssumed);
  EXPECT_TRUE(r.gravity.down_in_camera.isApprox(Eigen::Vector3d::UnitY()));
}

TEST(AxisFromNormals, ACylinderHasOneAPlaneNone) {
  synth::Scene s = Stem(0.30, 1.5, 0.0, 10.0);
  s.ground.enabled = false;
  const testing::SyntheticLift f = testing::Lift(s);
  PixelMask all(f.cloud.width_px, f.cloud.height_px);
  for (size_t i = 0; i < all.data.size(); ++i) all.data[i] = f.cloud.points_in_camera[i].z() > 0;
  const NormalAxis cylinder = AxisFromNormals(f.cloud, f.normals, all);
  ASSERT_TRUE(cylinder.found);
  EXPECT_NEAR(cylinder.radius_m, 0.15, 0.01);
  EXPECT_LT(std::min(AngleDeg(cylinder.axis_in_camera, f.gravity),
                     AngleDeg(-cylinder.axis_in_camera, f.gravity)),
            0.5);
  // A wall straight ahead: every normal the same.
  synth::Scene w;
  w.ground.enabled = false;
  synth::WallSpec wall;
  wall.point_m = Eigen::Vector3d(0.0, 0.0, 0.0);
  wall.normal = Eigen::Vector3d(0.0, -1.0, 0.0);
  w.walls.push_back(wall);
  w.camera.position_m = Eigen::Vector3d(0.0, -2.0, 1.4);
  w.camera.yaw_deg = 90.0;
  w.noise.model = synth::NoiseSpec::Model::kNone;
  const testing::SyntheticLift fw = testing::Lift(w);
  PixelMask wall_px(fw.cloud.width_px, fw.cloud.height_px);
  for (size_t i = 0; i < wall_px.data.size(); ++i)
    wall_px.data[i] = fw.cloud.points_in_camera[i].z() > 0;
  ASSERT_GT(wall_px.Count(), 1000);
  EXPECT_FALSE(AxisFromNormals(fw.cloud, fw.normals, wall_px).found);
}

TEST(PlaneBelowEverything, EveryPointAtLeastOneMetreAbove) {
  synth::Scene s = Stem(0.25, 2.0, -10.0, 0.0);
  const testing::SyntheticLift f = testing::Lift(s);
  const Plane p = PlaneBelowEverything(f.cloud, -f.gravity);
  double lowest = 1e9;
  for (const Eigen::Vector3f& q : f.cloud.points_in_camera)
    if (q.z() == q.z()) lowest = std::min(lowest, p.Height(q.cast<double>()));
  EXPECT_NEAR(lowest, 1.0, 1e-6);
  EXPECT_GE(p.Height(Eigen::Vector3d::Zero()), 1.0);
}

}  // namespace
}  // namespace forsense3d
