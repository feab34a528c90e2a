#include "forsense3d/measure/stem_taper.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

namespace forsense3d {
namespace {

ProfileSection Ok(double h, double d, const Eigen::Vector3d& c) {
  ProfileSection s;
  s.height_m = h;
  s.status = MeasureStatus::kOk;
  s.diameter_m = d;
  s.centre_in_stem = c;
  return s;
}

ProfileSection Missing(double h) {
  ProfileSection s;
  s.height_m = h;
  s.status = MeasureStatus::kTooFewPoints;
  return s;
}

// A straight 30 cm stem tapering 1 cm/m, sections every 5 cm from 0.3 m to 3.0 m.
StemProfile Tapered(double top_m = 3.0) {
  StemProfile p;
  for (int i = 0; 0.3 + 0.05 * i <= top_m + 1e-9; ++i) {
    const double h = 0.3 + 0.05 * i;
    p.sections.push_back(Ok(h, 0.30 - 0.01 * (h - 1.4), Eigen::Vector3d(0.0, h, 2.0)));
  }
  return p;
}

TEST(BuildStemTaper, AStraightTaperIsKeptAsItIs) {
  const StemTaper t = BuildStemTaper(Tapered());
  ASSERT_EQ(t.status, MeasureStatus::kOk);
  EXPECT_NEAR(t.from_m(), 0.3, 1e-9);
  EXPECT_NEAR(t.to_m(), 3.0, 1e-9);
  EXPECT_DOUBLE_EQ(t.bridged_m, 0.0);
  for (size_t i = 0; i < t.heights_m.size(); ++i) {
    EXPECT_NEAR(t.diameters_m[i], 0.30 - 0.01 * (t.heights_m[i] - 1.4), 1e-9);
    EXPECT_NEAR(t.centres_in_stem[i].x(), 0.0, 1e-9);
    EXPECT_NEAR(t.centres_in_stem[i].z(), 2.0, 1e-9);
  }
  EXPECT_NEAR(t.DiameterAt(1.425), 0.30 - 0.01 * 0.025, 1e-9);
  EXPECT_TRUE(std::isnan(t.DiameterAt(3.2)));
  EXPECT_TRUE(std::isnan(t.CentreAt(0.1).x()));
}

TEST(BuildStemTaper, OneBadSectionCannotMakeABulge) {
  StemProfile p = Tapered();
  p.sections[20].diameter_m += 0.05;  // a branch stub's 5 cm at 1.3 m
  const StemTaper t = BuildStemTaper(p);
  EXPECT_NEAR(t.diameters_m[20], 0.30 - 0.01 * (1.3 - 1.4), 0.0006);
}

TEST(BuildStemTaper, AShortGapIsBridgedAndMarked) {
  StemProfile p = Tapered();
  for (int i = 10; i < 13; ++i) p.sections[i] = Missing(p.sections[i].height_m);  // 0.8-0.9 m
  const StemTaper t = BuildStemTaper(p);
  ASSERT_EQ(t.status, MeasureStatus::kOk);
  EXPECT_NEAR(t.to_m(), 3.0, 1e-9);
  EXPECT_FALSE(t.measured[11]);
  EXPECT_TRUE(t.measured[13]);
  EXPECT_NEAR(t.bridged_m, 0.15, 1e-9);
  EXPECT_NEAR(t.diameters_m[11], 0.30 - 0.01 * (0.85 - 1.4), 0.001);
}

TEST(BuildStemTaper, ALongGapEndsTheTaperBelowIt) {
  StemProfile p = Tapered();
  for (int i = 30; i < 40; ++i) p.sections[i] = Missing(p.sections[i].height_m);  // 1.8-2.25 m
  const StemTaper t = BuildStemTaper(p);
  ASSERT_EQ(t.status, MeasureStatus::kOk);
  EXPECT_NEAR(t.to_m(), 1.75, 1e-9);
}

TEST(BuildStemTaper, TheTaperStartsAtTheFirstOkSection) {
  StemProfile p = Tapered();
  p.sections[0] = Missing(0.3);
  p.sections[1] = Missing(0.35);
  EXPECT_NEAR(BuildStemTaper(p).from_m(), 0.4, 1e-9);
}

TEST(BuildStemTaper, FewerThanTwoOkSectionsIsNoTaper) {
  StemProfile p;
  p.sections = {Missing(0.3), Ok(0.35, 0.3, Eigen::Vector3d::Zero()), Missing(0.4)};
  EXPECT_EQ(BuildStemTaper(p).status, MeasureStatus::kTooFewPoints);
  EXPECT_EQ(BuildStemTaper(StemProfile{}).status, MeasureStatus::kTooFewPoints);
}

TEST(MakeStemTaper, RejectsMismatchedOrUnsortedSamples) {
  EXPECT_THROW(MakeStemTaper({0.3, 0.4}, {0.3}, {Eigen::Vector3d::Zero()}), std::invalid_argument);
  EXPECT_THROW(
      MakeStemTaper({0.4, 0.3}, {0.3, 0.3}, {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}),
      std::invalid_argument);
}

// The lookup searched from a hint gives the same values, to the bit, as the binary search:
// from any hint, for heights in any order, on samples with repeated heights, at the ends, just
// outside them and outside.
TEST(StemTaper, AHintedLookupGivesTheSearchsValues) {
  std::mt19937 rng(20261224);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int c = 0; c < 20; ++c) {
    const int n = 1 + static_cast<int>(40 * u(rng));
    std::vector<double> hs, ds;
    std::vector<Eigen::Vector3d> cs;
    double h = 0.3;
    for (int i = 0; i < n; ++i) {
      if (i == 0 || u(rng) > 0.1) h += 0.05 * u(rng);  // one in ten repeats the last height
      hs.push_back(h);
      ds.push_back(0.3 - 0.01 * i + 0.005 * u(rng));
      cs.push_back(Eigen::Vector3d(u(rng), h, 2.0 + u(rng)));
    }
    const StemTaper t = MakeStemTaper(hs, ds, cs);
    int hint = static_cast<int>(50 * u(rng)) - 5;  // any start, even outside the samples
    for (int q = 0; q < 200; ++q) {
      double at = hs.front() - 0.05 + (hs.back() - hs.front() + 0.1) * u(rng);
      if (q % 7 == 0) at = hs[static_cast<size_t>(u(rng) * n) % hs.size()];  // on a sample
      if (q % 11 == 0) at = hs.back() + 0.5e-9;  // within the ends' tolerance
      const double d = t.DiameterAt(at, &hint);
      const Eigen::Vector3d ctr = t.CentreAt(at, &hint);
      const double d0 = t.DiameterAt(at);
      const Eigen::Vector3d c0 = t.CentreAt(at);
      if (std::isnan(d0)) {
        EXPECT_TRUE(std::isnan(d)) << "case " << c << " at " << at;
        EXPECT_TRUE(ctr.array().isNaN().all()) << "case " << c << " at " << at;
      } else {
        EXPECT_EQ(d, d0) << "case " << c << " at " << at;
        EXPECT_EQ(ctr, c0) << "case " << c << " at " << at;
      }
    }
  }
}

TEST(StemTaperParams, CheckRejectsNegativeWindows) {
  StemTaperParams p;
  p.max_gap_m = -1.0;
  EXPECT_THROW(p.Check(), std::invalid_argument);
  p = StemTaperParams{};
  p.diameter_half_window_m = -0.1;
  EXPECT_THROW(p.Check(), std::invalid_argument);
}

}  // namespace
}  // namespace forsense3d
