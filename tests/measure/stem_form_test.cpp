#include "forsense3d/measure/stem_form.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

#include "forsense3d/core/random.hpp"

namespace forsense3d {
namespace {

// A profile of a 30 cm stem 2 m ahead whose centre line bows by `amplitude_m` over 0.3-2.7 m
// in the stem-frame direction (dx, dz), sections every 5 cm from 0.3 to 3.0 m.
StemProfile Bowed(
    double amplitude_m, double dx, double dz, double noise_m = 0.0, uint64_t seed = 1) {
  Random rng(seed);
  StemProfile p;
  for (int i = 0; i <= 54; ++i) {
    ProfileSection s;
    s.height_m = 0.3 + 0.05 * i;
    s.status = MeasureStatus::kOk;
    s.diameter_m = 0.30;
    const double t = (s.height_m - 0.3) / 2.4;
    const double bow = t > 0.0 && t < 1.0 ? amplitude_m * std::sin(M_PI * t) : 0.0;
    s.centre_in_stem = Eigen::Vector3d(bow * dx + noise_m * rng.Normal(),
                                       s.height_m - 1.4,
                                       2.0 + bow * dz + noise_m * rng.Normal());
    p.sections.push_back(s);
  }
  return p;
}

TEST(LocalQuadraticWeights, ReproduceAQuadraticAndSumToOne) {
  std::vector<double> hs;
  for (int i = 0; i <= 20; ++i) hs.push_back(0.3 + 0.05 * i);
  const std::vector<double> w = LocalQuadraticWeights(hs, 0.8, 0.25);
  double sum = 0.0, fit = 0.0;
  for (size_t i = 0; i < hs.size(); ++i) {
    sum += w[i];
    fit += w[i] * (1.0 + 2.0 * hs[i] - 3.0 * hs[i] * hs[i]);
    if (std::abs(hs[i] - 0.8) > 0.25 + 1e-9) EXPECT_EQ(w[i], 0.0);
  }
  EXPECT_NEAR(sum, 1.0, 1e-12);
  EXPECT_NEAR(fit, 1.0 + 1.6 - 3.0 * 0.64, 1e-12);
}

// Noisy centres of a straight stem, their standard errors given as the profile gives them:
// MD read from the noise alone is mostly taken out; a 4 cm bow keeps its sagitta.
TEST(MeasureStemForm, TheCentresNoiseIsTakenOutOfMd) {
  constexpr double kNoise = 0.004;
  double raw = 0.0, cleaned = 0.0, bow = 0.0;
  const int trials = 40;
  for (int k = 0; k < trials; ++k) {
    for (const double amplitude : {0.0, 0.04}) {
      StemProfile p = Bowed(amplitude, 1.0, 0.0, kNoise, 100 + static_cast<uint64_t>(k));
      for (ProfileSection& s : p.sections) s.centre_se_across_m = s.centre_se_towards_m = kNoise;
      const StemForm f = MeasureStemForm(p);
      ASSERT_EQ(f.status, MeasureStatus::kOk);
      EXPECT_LE(f.max_sagitta_m, f.raw_max_sagitta_m + 1e-12);
      if (amplitude == 0.0) {
        raw += f.raw_max_sagitta_m / trials;
        cleaned += f.max_sagitta_m / trials;
      } else {
        bow += f.max_sagitta_m / trials;
      }
    }
  }
  EXPECT_GT(raw, 0.003);          // the noise alone reads as a few millimetres of bow
  EXPECT_LT(cleaned, 0.5 * raw);  // most of it is taken out
  EXPECT_NEAR(bow, 0.04, 0.002);  // a real bow stays
  StemFormParams keep;
  keep.remove_noise = false;
  StemProfile p = Bowed(0.0, 1.0, 0.0, kNoise, 7);
  for (ProfileSection& s : p.sections) s.centre_se_across_m = s.centre_se_towards_m = kNoise;
  const StemForm f = MeasureStemForm(p, keep);
  EXPECT_EQ(f.max_sagitta_m, f.raw_max_sagitta_m);
}

// The noise's draws depend on the number of centres alone: a profile measured again after one
// with another number of centres (and after one with more centres than are kept between
// frames) reads the same noise.
TEST(MeasureStemForm, TheNoiseReadIsTheSameWhateverWasMeasuredBefore) {
  constexpr double kNoise = 0.004;
  auto profile = [&](std::vector<size_t> drop) {
    StemProfile p = Bowed(0.0, 1.0, 0.0, kNoise, 3);
    for (auto k = drop.rbegin(); k != drop.rend(); ++k)
      p.sections.erase(p.sections.begin() + static_cast<std::ptrdiff_t>(*k));
    for (ProfileSection& s : p.sections) s.centre_se_across_m = s.centre_se_towards_m = kNoise;
    return p;
  };
  const StemProfile a = profile({}), b = profile({10, 20, 30});  // 49 and 46 centres in the span
  const StemForm first = MeasureStemForm(a);
  ASSERT_EQ(first.status, MeasureStatus::kOk);
  ASSERT_GT(first.md_noise_m, 0.0);
  const StemForm other = MeasureStemForm(b);
  ASSERT_EQ(other.status, MeasureStatus::kOk);
  EXPECT_NE(other.md_noise_m, first.md_noise_m);
  EXPECT_EQ(MeasureStemForm(a).md_noise_m, first.md_noise_m);
  // 300 centres in the span (every 8 mm).
  StemProfile fine;
  Random rng(5);
  for (int i = 0; i < 300; ++i) {
    ProfileSection s;
    s.height_m = 0.3 + 0.008 * i;
    s.status = MeasureStatus::kOk;
    s.diameter_m = 0.30;
    s.centre_in_stem = Eigen::Vector3d(kNoise * rng.Normal(), s.height_m - 1.4, 2.0);
    s.centre_se_across_m = s.centre_se_towards_m = kNoise;
    fine.sections.push_back(s);
  }
  const StemForm f1 = MeasureStemForm(fine);
  ASSERT_EQ(f1.status, MeasureStatus::kOk);
  EXPECT_EQ(MeasureStemForm(a).md_noise_m, first.md_noise_m);
  EXPECT_EQ(MeasureStemForm(fine).md_noise_m, f1.md_noise_m);
}

TEST(MeasureStemForm, AStraightStemIsStraight) {
  const StemForm f = MeasureStemForm(Bowed(0.0, 1.0, 0.0));
  ASSERT_EQ(f.status, MeasureStatus::kOk);
  EXPECT_NEAR(f.straightness, 1.0, 1e-9);
  EXPECT_NEAR(f.max_sagitta_m, 0.0, 1e-9);
  EXPECT_NEAR(f.sinuosity, 1.0, 1e-9);
  EXPECT_EQ(f.centre_line_in_stem.size(), 49u);  // 0.3 to 2.7 m
}

TEST(MeasureStemForm, ABowGivesItsSagittaStraightnessAndDirection) {
  // Straightness 1 - A / d for a bow of amplitude A on a stem of diameter d; the smoothing
  // keeps the sagitta within half a millimetre.
  struct Case {
    double dx, dz;
    SweepDirection direction;
    double azimuth_deg;
  };
  for (const Case& c : {Case{0.0, -1.0, SweepDirection::kTowards, 0.0},
                        Case{0.0, 1.0, SweepDirection::kAway, 180.0},
                        Case{-1.0, 0.0, SweepDirection::kRight, 90.0},
                        Case{1.0, 0.0, SweepDirection::kLeft, 270.0}}) {
    const StemForm f = MeasureStemForm(Bowed(0.02, c.dx, c.dz));
    ASSERT_EQ(f.status, MeasureStatus::kOk);
    EXPECT_NEAR(f.max_sagitta_m, 0.02, 0.0005);
    EXPECT_NEAR(f.straightness, 1.0 - 0.02 / 0.30, 0.002);
    EXPECT_NEAR(f.md_height_m, 1.5, 0.051);
    EXPECT_NEAR(f.sweep_cm_per_m, 100.0 * 0.02 / 2.4, 0.03);
    EXPECT_GT(f.sinuosity, 1.0);
    EXPECT_EQ(f.sweep_direction, c.direction) << ToString(f.sweep_direction);
    EXPECT_NEAR(f.sweep_azimuth_deg, c.azimuth_deg, 1.0);
  }
}

TEST(MeasureStemForm, SmoothingTamesNoiseWithoutErasingTheBend) {
  // 2 mm of independent noise on every centre (seeded, 40 profiles): the straightness of a 2 cm
  // bow stays within 0.02 of the truth, which the unsmoothed line does not manage.
  StemFormParams raw;
  raw.smoothing_half_window_m = 0.0;
  double err = 0.0, err_raw = 0.0;
  for (uint64_t seed = 1; seed <= 40; ++seed) {
    const StemProfile p = Bowed(0.02, 0.0, -1.0, 0.002, seed);
    const double truth = 1.0 - 0.02 / 0.30;
    err += std::abs(MeasureStemForm(p).straightness - truth);
    err_raw += std::abs(MeasureStemForm(p, raw).straightness - truth);
  }
  EXPECT_LT(err / 40, 0.01);
  EXPECT_LT(err / 40, err_raw / 40);
}

TEST(MeasureStemForm, AFrameThatDoesNotSeeTheSpanSaysSo) {
  StemProfile p = Bowed(0.02, 0.0, -1.0);
  p.sections.resize(30);  // up to 1.75 m only
  EXPECT_EQ(MeasureStemForm(p).status, MeasureStatus::kHeightOutOfView);
  StemProfile q = Bowed(0.02, 0.0, -1.0);
  for (size_t i = 1; i + 10 < q.sections.size(); i += 2)
    q.sections[i].status = MeasureStatus::kOccluded;
  for (size_t i = 2; i + 10 < q.sections.size(); i += 4)
    q.sections[i].status = MeasureStatus::kOccluded;
  EXPECT_EQ(MeasureStemForm(q).status, MeasureStatus::kTooFewPoints);
  StemFormParams bad;
  bad.to_m = 0.2;
  EXPECT_THROW(bad.Check(), std::invalid_argument);
}

TEST(LeanFromVertical, AngleAndDirectionSeenFromTheCamera) {
  const Eigen::Vector3d down(0.0, 1.0, 0.0);  // a level camera: y down
  const double c = std::cos(10.0 * M_PI / 180.0), s = std::sin(10.0 * M_PI / 180.0);
  const Lean towards = LeanFromVertical(Eigen::Vector3d(0.0, -c, -s), down);
  EXPECT_NEAR(towards.lean_deg, 10.0, 1e-9);
  EXPECT_NEAR(towards.azimuth_deg, 0.0, 1e-9);
  EXPECT_NEAR(LeanFromVertical(Eigen::Vector3d(s, -c, 0.0), down).azimuth_deg, 90.0, 1e-9);
  EXPECT_NEAR(LeanFromVertical(Eigen::Vector3d(0.0, -c, s), down).azimuth_deg, 180.0, 1e-9);
  EXPECT_NEAR(LeanFromVertical(Eigen::Vector3d(-s, -c, 0.0), down).azimuth_deg, 270.0, 1e-9);
  // The camera pitched 20 degrees down changes nothing about the stem.
  const double p = 20.0 * M_PI / 180.0;
  const Eigen::Matrix3d pitch = Eigen::AngleAxisd(p, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Lean pitched = LeanFromVertical(pitch * Eigen::Vector3d(s, -c, 0.0), pitch * down);
  EXPECT_NEAR(pitched.lean_deg, 10.0, 1e-9);
  EXPECT_NEAR(pitched.azimuth_deg, 90.0, 1e-9);
  EXPECT_TRUE(std::isnan(LeanFromVertical(-down, down).azimuth_deg));
}

}  // namespace
}  // namespace forsense3d
