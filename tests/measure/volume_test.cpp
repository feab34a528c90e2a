#include "forsense3d/measure/volume.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <stdexcept>

#include "forsense3d/measure/frame.hpp"
#include "synthetic_frame.hpp"

namespace forsense3d {
namespace {

// A taper sampled every 5 cm from `from_m` to `to_m` from a diameter function.
StemTaper Sampled(const std::function<double(double)>& d, double from_m, double to_m) {
  std::vector<double> hs, ds;
  std::vector<Eigen::Vector3d> cs;
  for (int i = 0; from_m + 0.05 * i <= to_m + 1e-9; ++i) {
    hs.push_back(from_m + 0.05 * i);
    ds.push_back(d(hs.back()));
    cs.push_back(Eigen::Vector3d(0.0, hs.back(), 2.0));
  }
  return MakeStemTaper(hs, ds, cs);
}

// The solids of revolution of forest mensuration with their tip at height `tip_m`: the
// section area goes as (tip - h)^k with k = 1 (paraboloid), 2 (cone), 3 (neiloid); the
// volume from a to b is A_ref / (k + 1) (x_a^(k+1) - x_b^(k+1)) / x_ref^k.
struct Solid {
  const char* name;
  int k;
};
constexpr double kTipM = 10.0, kButtDiameterM = 0.40;
double SolidDiameter(const Solid& s, double h) {
  return kButtDiameterM * std::pow((kTipM - h) / kTipM, s.k / 2.0);
}
double SolidVolume(const Solid& s, double a, double b) {
  const double area0 = M_PI * kButtDiameterM * kButtDiameterM / 4.0;
  return area0 / (s.k + 1) * (std::pow(kTipM - a, s.k + 1) - std::pow(kTipM - b, s.k + 1)) /
         std::pow(kTipM, s.k);
}

TEST(SectionVolumeM3, TheThreeFormulasOnACylinderAndACone) {
  const double a = M_PI * 0.09 / 4.0;  // d = 0.3 m
  for (VolumeFormula f : {VolumeFormula::kSmalian, VolumeFormula::kHuber, VolumeFormula::kNewton})
    EXPECT_NEAR(SectionVolumeM3(f, 0.3, 0.3, 0.3, 2.0), 2.0 * a, 1e-12) << ToString(f);
  // A frustum from 0.4 m to 0.2 m over 2 m: exact V = pi L (D^2 + D d + d^2) / 12.
  const double exact = M_PI * 2.0 * (0.16 + 0.08 + 0.04) / 12.0;
  EXPECT_NEAR(SectionVolumeM3(VolumeFormula::kNewton, 0.4, 0.3, 0.2, 2.0), exact, 1e-12);
  EXPECT_GT(SectionVolumeM3(VolumeFormula::kSmalian, 0.4, 0.3, 0.2, 2.0), exact);
  EXPECT_LT(SectionVolumeM3(VolumeFormula::kHuber, 0.4, 0.3, 0.2, 2.0), exact);
}

TEST(VolumeBetweenM3, ShortSectionsAreWithinAThousandthOnEverySolid) {
  for (const Solid& s : {Solid{"paraboloid", 1}, Solid{"cone", 2}, Solid{"neiloid", 3}}) {
    const StemTaper t = Sampled([&](double h) { return SolidDiameter(s, h); }, 0.3, 5.1);
    const double exact = SolidVolume(s, 0.3, 5.1);
    for (VolumeFormula f :
         {VolumeFormula::kSmalian, VolumeFormula::kHuber, VolumeFormula::kNewton}) {
      VolumeParams p;
      p.formula = f;
      EXPECT_NEAR(VolumeBetweenM3(t, 0.3, 5.1, p) / exact, 1.0, 1e-3) << s.name << ToString(f);
    }
  }
}

TEST(VolumeBetweenM3, OneLongSectionShowsEachFormulasBias) {
  // A 4.8 m butt log as one section: Newton is exact on all three solids; Smalian is exact on
  // the paraboloid and over-estimates the cone and the neiloid; Huber under-estimates them.
  for (const Solid& s : {Solid{"paraboloid", 1}, Solid{"cone", 2}, Solid{"neiloid", 3}}) {
    const StemTaper t = Sampled([&](double h) { return SolidDiameter(s, h); }, 0.3, 5.1);
    const double exact = SolidVolume(s, 0.3, 5.1);
    VolumeParams p;
    p.section_m = 4.8;
    const auto ratio = [&](VolumeFormula f) {
      p.formula = f;
      return VolumeBetweenM3(t, 0.3, 5.1, p) / exact;
    };
    // The taper interpolates diameter linearly between 5 cm samples: a few 1e-5 of its own.
    EXPECT_NEAR(ratio(VolumeFormula::kNewton), 1.0, 1e-4) << s.name;
    std::printf("%s, one 4.8 m section: Smalian %.4f, Huber %.4f, Newton %.4f\n",
                s.name,
                ratio(VolumeFormula::kSmalian),
                ratio(VolumeFormula::kHuber),
                ratio(VolumeFormula::kNewton));
    if (s.k == 1) {
      EXPECT_NEAR(ratio(VolumeFormula::kSmalian), 1.0, 1e-4);
      EXPECT_NEAR(ratio(VolumeFormula::kHuber), 1.0, 1e-4);
    } else {
      EXPECT_GT(ratio(VolumeFormula::kSmalian), 1.01) << s.name;
      EXPECT_LT(ratio(VolumeFormula::kHuber), 0.995) << s.name;
    }
  }
}

TEST(VolumeBetweenM3, OutsideTheTaperIsNaN) {
  const StemTaper t = Sampled([](double) { return 0.3; }, 0.3, 2.0);
  EXPECT_TRUE(std::isnan(VolumeBetweenM3(t, 0.2, 1.0)));
  EXPECT_TRUE(std::isnan(VolumeBetweenM3(t, 1.0, 2.5)));
  EXPECT_DOUBLE_EQ(VolumeBetweenM3(t, 1.0, 1.0), 0.0);
}

TEST(MeasureStemVolume, GrossAndHarvestableVolume) {
  const StemTaper t = Sampled([](double h) { return 0.30 - 0.01 * (h - 1.4); }, 0.3, 3.0);
  const StemVolume v = MeasureStemVolume(t, 0.9);
  ASSERT_EQ(v.status, MeasureStatus::kOk);
  const auto frustum = [](double a, double b) {
    const double da = 0.30 - 0.01 * (a - 1.4), db = 0.30 - 0.01 * (b - 1.4);
    return M_PI * (b - a) * (da * da + da * db + db * db) / 12.0;
  };
  EXPECT_NEAR(v.gross_m3, frustum(0.3, 3.0), 1e-6);
  EXPECT_NEAR(v.span_gross_m3, frustum(0.3, 2.7), 1e-6);
  EXPECT_NEAR(v.harvestable_m3, 0.9 * frustum(0.3, 2.7), 1e-6);
  // A frame that sees the stem only to 2.0 m has no harvestable volume over 0.3-2.7 m.
  const StemVolume low = MeasureStemVolume(Sampled([](double) { return 0.3; }, 0.3, 2.0), 0.9);
  EXPECT_TRUE(std::isnan(low.harvestable_m3));
  EXPECT_FALSE(std::isnan(low.gross_m3));
}

TEST(MeasureStemVolume, ANoiseFreeTaperedStemWithinOnePercentWithEachFormula) {
  // The whole chain on a noise-free D455 frame (portrait, 2 m): a 30 cm stem tapering 1.5 cm
  // per metre; the volume over what the frame saw against the true stem's.
  synth::Scene s = testing::UprightStem(0.30, 2.0, true);
  s.stems[0].taper_cm_per_m = 1.5;
  const synth::CaptureSynthesizer synth(s);
  const synth::SyntheticFrame f = synth.RenderFrame(0);
  const FrameMeasurement m = MeasureFrame(f.exact.depth, synth.intrinsics(), f.gravity_in_camera);
  ASSERT_EQ(m.status, MeasureStatus::kOk);
  const StemTaper t = BuildStemTaper(m.profile);
  ASSERT_EQ(t.status, MeasureStatus::kOk);
  EXPECT_NEAR(t.from_m(), 0.3, 1e-9);
  EXPECT_GT(t.to_m(), 2.7);
  const synth::StemGeometry& stem = synth.geometry().stems()[0];
  double exact = 0.0;  // the true stem's volume by the midpoint rule at 1 mm
  for (double h = t.from_m() + 0.0005; h < t.to_m(); h += 0.001)
    exact += M_PI * std::pow(stem.CaliperDiameter(h), 2) / 4.0 * 0.001;
  for (VolumeFormula formula :
       {VolumeFormula::kSmalian, VolumeFormula::kHuber, VolumeFormula::kNewton}) {
    VolumeParams p;
    p.formula = formula;
    const double ratio = VolumeBetweenM3(t, t.from_m(), t.to_m(), p) / exact;
    EXPECT_NEAR(ratio, 1.0, 0.01) << ToString(formula);
    std::printf("%s: %.4f of the true volume over %.2f-%.2f m\n",
                ToString(formula),
                ratio,
                t.from_m(),
                t.to_m());
  }
}

TEST(VolumeFormula, NamesRoundTrip) {
  for (VolumeFormula f : {VolumeFormula::kSmalian, VolumeFormula::kHuber, VolumeFormula::kNewton})
    EXPECT_EQ(ParseVolumeFormula(ToString(f)), f);
  EXPECT_THROW(ParseVolumeFormula("cubic"), std::invalid_argument);
  VolumeParams p;
  p.section_m = 0.0;
  EXPECT_THROW(p.Check(), std::invalid_argument);
}

}  // namespace
}  // namespace forsense3d
