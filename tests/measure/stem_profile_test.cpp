#include "forsense3d/measure/stem_profile.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "synthetic_frame.hpp"

namespace forsense3d {
namespace {

// The true centre of the stem at height h, in the camera frame.
Eigen::Vector3d TrueCentre(const testing::PreparedSection& p,
                           const synth::StemGeometry& stem,
                           double h) {
  const Eigen::Matrix3d camera_from_world = p.f.frame.pose.world_from_camera.transpose();
  return camera_from_world * (stem.Centre(h) - p.f.frame.pose.position_m);
}

TEST(MeasureStemProfile, AStraightCylinderFromTheFootToTheTopOfTheView) {
  synth::Scene s = testing::UprightStem(0.30, 2.0, true);
  auto p = testing::PrepareSection(s);
  const StemProfile prof = MeasureStemProfile(p->in);
  ASSERT_GT(prof.num_ok, 30);
  EXPECT_GT(prof.top_height_m, 2.7);
  const synth::CaptureSynthesizer synth(s);
  const synth::StemGeometry& stem = synth.geometry().stems()[0];
  double last = 0.0;
  for (const ProfileSection& sec : prof.sections) {
    EXPECT_NEAR(sec.height_m, last > 0.0 ? last + 0.05 : 0.3, 1e-9);
    last = sec.height_m;
    if (sec.status != MeasureStatus::kOk) {
      EXPECT_TRUE(std::isnan(sec.diameter_m));  // never filled in
      continue;
    }
    EXPECT_NEAR(100.0 * sec.diameter_m, 30.0, 0.6) << sec.height_m;
    EXPECT_LT((sec.centre_in_camera - TrueCentre(*p, stem, sec.height_m)).norm(), 0.004)
        << sec.height_m;
    // In the stem frame the centre of an upright stem straight ahead: x = 0, z = 2 m.
    EXPECT_NEAR(sec.centre_in_stem.x(), 0.0, 0.004);
    EXPECT_NEAR(sec.centre_in_stem.z(), 2.0, 0.004);
  }
  // The profile ends where the trunk mask does, within a step or two of the top ok section.
  EXPECT_LT(prof.sections.back().height_m - prof.top_height_m, 0.11);
}

TEST(MeasureStemProfile, ABowOfTwoCentimetresInAnyDirectionIsFollowed) {
  // A 2 cm bow over 0.3-2.7 m across the view, towards the camera and in between: the chord
  // centres follow the true centre line within 3 mm (noise-free, D455 portrait at 2.5 m).
  for (double azimuth : {0.0, -90.0, -45.0}) {
    synth::Scene s = testing::UprightStem(0.30, 2.5, true);
    synth::SweepSpec bow;
    bow.amplitude_m = 0.02;
    bow.azimuth_deg = azimuth;
    s.stems[0].sweeps.push_back(bow);
    auto p = testing::PrepareSection(s);
    const synth::CaptureSynthesizer synth(s);
    const synth::StemGeometry& stem = synth.geometry().stems()[0];
    const StemProfile prof = MeasureStemProfile(p->in);
    int n = 0;
    double worst = 0.0;
    for (const ProfileSection& sec : prof.sections) {
      if (sec.status != MeasureStatus::kOk || sec.height_m > 2.7) continue;
      ++n;
      worst = std::max(worst, (sec.centre_in_camera - TrueCentre(*p, stem, sec.height_m)).norm());
    }
    EXPECT_GE(n, 40) << azimuth;
    EXPECT_LT(worst, 0.003) << azimuth;
    // The bow's middle stands 2 cm off the line through its ends, in 3D.
    const auto at = [&](double h) {
      for (const ProfileSection& sec : prof.sections)
        if (std::abs(sec.height_m - h) < 1e-6) return sec.centre_in_camera;
      return Eigen::Vector3d(NAN, NAN, NAN);
    };
    const Eigen::Vector3d a = at(0.3), b = at(2.7), m = at(1.5);
    ASSERT_TRUE(a.allFinite() && b.allFinite() && m.allFinite()) << azimuth;
    const Eigen::Vector3d dir = (b - a).normalized();
    const double sagitta = ((m - a) - (m - a).dot(dir) * dir).norm();
    EXPECT_NEAR(sagitta, 0.02, 0.003) << azimuth;
  }
}

TEST(MeasureStemProfile, AHeightWithoutTheStemIsMarkedNotFilled) {
  // The mask cleared over 1.0-1.2 m (as behind an occluding branch): those sections have no
  // arc and say so; the profile goes on above them.
  auto p = testing::PrepareSection(testing::UprightStem(0.30, 2.0, true));
  for (size_t i = 0; i < p->trunk.data.size(); ++i)
    if (p->heights[i] > 0.98f && p->heights[i] < 1.22f) p->trunk.data[i] = 0;
  p->runs = TrunkRuns(p->f.cloud, p->trunk.data, p->in.scan_axis);
  const StemProfile prof = MeasureStemProfile(p->in);
  int gap = 0, above = 0;
  for (const ProfileSection& sec : prof.sections) {
    if (sec.height_m > 1.01 && sec.height_m < 1.19) {
      EXPECT_NE(sec.status, MeasureStatus::kOk) << sec.height_m;
      EXPECT_TRUE(std::isnan(sec.diameter_m));
      ++gap;
    }
    if (sec.height_m > 1.5 && sec.status == MeasureStatus::kOk) ++above;
  }
  EXPECT_EQ(gap, 3);
  EXPECT_GT(above, 10);
}

TEST(MeasureStemProfile, CentreStandardErrorsMatchTheScatterOfTheErrors) {
  // Noisy D455 frames (seeded) of a straight stem at 2.5 m: the section centres' errors
  // against the true centre line, in units of their standard errors, have a mean square near
  // one across the view and along the line of sight (measured: 1.03 and 1.48; the depth errors
  // of neighbouring sections are a little correlated, so the scatter under-states them).
  double sum_x = 0.0, sum_z = 0.0;
  int n = 0;
  for (uint64_t seed : {11u, 12u, 13u}) {
    synth::Scene s = testing::UprightStem(0.30, 2.5, true);
    s.noise.model = synth::NoiseSpec::Model::kSensorDefault;
    s.seed = seed;
    auto p = testing::PrepareSection(s, true);
    const synth::CaptureSynthesizer synth(s);
    const synth::StemGeometry& stem = synth.geometry().stems()[0];
    const StemProfile prof = MeasureStemProfile(p->in);
    for (const ProfileSection& sec : prof.sections) {
      if (sec.status != MeasureStatus::kOk || !std::isfinite(sec.centre_se_across_m)) continue;
      const Eigen::Vector3d err = p->in.frame.stem_from_camera *
                                  (sec.centre_in_camera - TrueCentre(*p, stem, sec.height_m));
      sum_x += std::pow(err.x() / sec.centre_se_across_m, 2);
      sum_z += std::pow(err.z() / sec.centre_se_towards_m, 2);
      ++n;
      EXPECT_GT(sec.centre_se_towards_m, 0.0);
      EXPECT_LT(sec.centre_se_towards_m, 0.05);  // D455 depth noise at 2.5 m: about 2 cm
    }
  }
  ASSERT_GT(n, 60);
  EXPECT_GT(sum_x / n, 0.4);
  EXPECT_LT(sum_x / n, 2.5);
  EXPECT_GT(sum_z / n, 0.4);
  EXPECT_LT(sum_z / n, 2.5);
  std::printf("mean squared error / SE: across %.2f, towards %.2f (%d sections)\n",
              sum_x / n,
              sum_z / n,
              n);
}

TEST(StemProfileParams, CheckRejectsBadValues) {
  StemProfileParams p;
  p.step_m = 0.0;
  EXPECT_THROW(p.Check(), std::invalid_argument);
  p = StemProfileParams{};
  p.max_height_m = 0.2;
  EXPECT_THROW(p.Check(), std::invalid_argument);
}

}  // namespace
}  // namespace forsense3d
