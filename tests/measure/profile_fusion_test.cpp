#include "forsense3d/measure/profile_fusion.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "forsense3d/measure/frame.hpp"
#include "forsense3d/measure/stem_form.hpp"
#include "forsense3d/synth/generate.hpp"

namespace forsense3d {
namespace {

// One noisy frame of a stem bowed 3 cm, seen from `azimuth_deg` at 2.5 m, with its pose.
struct View {
  FrameMeasurement m;
  CameraPoseInWorld pose;
};

synth::Scene BowedStem(double azimuth_deg, uint64_t seed) {
  synth::Scene s;
  synth::StemSpec st;
  st.dbh_m = 0.30;
  st.taper_cm_per_m = 1.0;
  synth::SweepSpec bow;
  bow.amplitude_m = 0.03;
  bow.azimuth_deg = 30.0;
  st.sweeps.push_back(bow);
  s.stems.push_back(st);
  s.camera.sensor = "d455-848x480";
  s.camera.portrait = true;
  s.camera.distance_m = 2.5;
  s.camera.azimuth_deg = azimuth_deg;
  s.seed = seed;
  return s;
}

View MeasureView(const synth::Scene& s) {
  const synth::CaptureSynthesizer synth(s);
  const synth::SyntheticFrame f = synth.RenderFrame(0);
  View v;
  v.m = MeasureFrame(f.depth, synth.intrinsics(), f.gravity_in_camera);
  v.pose = CameraPoseInWorld{f.pose.world_from_camera, f.pose.position_m};
  return v;
}

ProfileView AsProfileView(const View& v) {
  return ProfileView{
      &v.m.profile, StemFrame::FromAxis(v.m.orientation.axis_in_camera).stem_from_camera, v.pose};
}

// RMS horizontal distance of ok sections' centres (world) from the true centre line over
// 0.3-2.7 m.
template <typename CentreAt>
double RmsError(const synth::StemGeometry& stem, const StemProfile& p, CentreAt centre_at) {
  double ss = 0.0;
  int n = 0;
  for (const ProfileSection& s : p.sections) {
    if (s.status != MeasureStatus::kOk || s.height_m > 2.7) continue;
    Eigen::Vector3d d = centre_at(s) - stem.Centre(s.height_m);
    d.z() = 0.0;
    ss += d.squaredNorm();
    ++n;
  }
  return n > 0 ? std::sqrt(ss / n) : NAN;
}

TEST(FuseProfiles, FourViewsGiveABetterCentreLineThanAnyOne) {
  // Four noisy D455 views from around the stem (seeded), fused with the generator's poses.
  std::vector<View> views;
  for (double az : {-90.0, 0.0, 90.0, 180.0})
    views.push_back(MeasureView(BowedStem(az, 40 + static_cast<uint64_t>(az + 180.0))));
  const synth::CaptureSynthesizer synth(BowedStem(0.0, 1));
  const synth::StemGeometry& stem = synth.geometry().stems()[0];
  std::vector<ProfileView> pv;
  double worst_single = 0.0, sum_single = 0.0;
  for (const View& v : views) {
    ASSERT_EQ(v.m.status, MeasureStatus::kOk);
    pv.push_back(AsProfileView(v));
    const double e = RmsError(stem, v.m.profile, [&](const ProfileSection& s) {
      return Eigen::Vector3d(v.pose.rotation * s.centre_in_camera + v.pose.position_m);
    });
    worst_single = std::max(worst_single, e);
    sum_single += e / views.size();
  }
  const FusedProfile fused = FuseProfiles(pv);
  const StemProfile as_profile = fused.AsStemProfile();
  const double e_fused =
      RmsError(stem, as_profile, [](const ProfileSection& s) { return s.centre_in_stem; });
  std::printf(
      "centre line RMS error: single views %.2f mm on average (worst %.2f), fused %.2f mm\n",
      1000.0 * sum_single,
      1000.0 * worst_single,
      1000.0 * e_fused);
  EXPECT_LT(e_fused, 0.8 * sum_single);
  // The fused centre line's form: the bow's 3 cm sagitta.
  const StemForm form = MeasureStemForm(as_profile);
  ASSERT_EQ(form.status, MeasureStatus::kOk);
  EXPECT_NEAR(form.max_sagitta_m, 0.03, 0.005);
  int four = 0;
  for (const FusedSection& f : fused.sections) four += f.num_views == 4;
  EXPECT_GT(four, 30);
}

TEST(FuseProfiles, OneViewIsItselfInTheWorld) {
  StemProfile p;
  ProfileSection s;
  s.height_m = 1.0;
  s.status = MeasureStatus::kOk;
  s.diameter_m = 0.3;
  s.centre_in_camera = Eigen::Vector3d(0.1, -0.2, 2.0);
  s.centre_se_across_m = 0.001;
  s.centre_se_towards_m = 0.01;
  p.sections.push_back(s);
  CameraPoseInWorld pose;
  pose.position_m = Eigen::Vector3d(5.0, 6.0, 1.4);
  const FusedProfile f = FuseProfiles({ProfileView{&p, Eigen::Matrix3d::Identity(), pose}});
  ASSERT_EQ(f.sections.size(), 1u);
  EXPECT_TRUE(f.sections[0].centre_in_world.isApprox(Eigen::Vector3d(5.1, 5.8, 3.4), 1e-6));
  EXPECT_NEAR(f.sections[0].centre_se_m, 0.01, 1e-6);  // the loose direction: along the sight
  EXPECT_THROW(FuseProfiles({ProfileView{}}), std::invalid_argument);
}

}  // namespace
}  // namespace forsense3d
