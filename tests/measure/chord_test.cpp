#include "forsense3d/measure/chord.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>

namespace forsense3d {
namespace {

TEST(ChordDiameter, SatisfiesTheTangentGeometry) {
  // Circle of radius r at distance D: chord at depth p = D cos^2(b), l = 2 r cos(b), sin b = r/D.
  const double r = 15.0, dist = 100.0, b = std::asin(r / dist);
  const double p = dist * std::cos(b) * std::cos(b), l = 2.0 * r * std::cos(b);
  EXPECT_NEAR(ChordDiameter(l, p), 30.0, 1e-12);
  EXPECT_NEAR(CentreDistance(30.0, p), dist, 1e-12);
}

TEST(MeanArcDepth, MatchesTheGeometryNotesForBothModels) {
  // docs from ../shared/docs/geometry-notes.md: d 30 cm, centre 1 m: 87.52 (pixels) / 88.10.
  const double r = 15.0, dist = 100.0, b = std::asin(r / dist);
  const double p = dist * std::cos(b) * std::cos(b);
  EXPECT_NEAR(MeanArcDepth(30.0, p, ChordModel::kPaper), 88.10, 0.005);
  EXPECT_NEAR(MeanArcDepth(30.0, p, ChordModel::kRayExact), 87.53, 0.01);
}

TEST(MeanArcDepth, RayExactEqualsANumericalIntegralOverRays) {
  for (double d : {10.0, 50.0, 90.0}) {
    for (double dist : {60.0, 200.0, 500.0}) {
      const double r = d / 2, a = dist * dist - r * r, t_max = r / std::sqrt(a);
      double sum = 0.0;
      const int n = 200000;
      for (int i = 0; i < n; ++i) {
        const double s = -t_max + (i + 0.5) * 2.0 * t_max / n;
        sum += (dist - std::sqrt(std::max(0.0, r * r - a * s * s))) / (1.0 + s * s);
      }
      const double p = dist * (1.0 - r * r / (dist * dist));
      EXPECT_NEAR(MeanArcDepth(d, p, ChordModel::kRayExact), sum / n, 1e-4) << d << " " << dist;
    }
  }
}

TEST(InvertChordExact, UndoesTheForwardMap) {
  for (ChordModel m : {ChordModel::kPaper, ChordModel::kRayExact})
    for (double d : {5.0, 22.0, 60.0, 150.0})
      for (double p : {20.0, 100.0, 450.0}) {
        const ChordObservation o = ForwardChord(d, p, m);
        EXPECT_LT(o.d_tilde, d);  // d~ underestimates
        EXPECT_LT(o.p_tilde, p);  // p~ lies in front of the chord
        const ChordObservation inv = InvertChordExact(o.d_tilde, o.p_tilde, m);
        EXPECT_NEAR(inv.d_tilde, d, 1e-9 * d);
        EXPECT_NEAR(inv.p_tilde, p, 1e-9 * p);
      }
}

TEST(ChordLut, PaperModelReproducesTable1OfSeed001) {
  const ChordLut& lut = ChordLut::Default(ChordModel::kPaper);
  const double p_tilde[4] = {50, 150, 250, 350};
  const double d_tilde[4] = {10, 30, 50, 70};
  const double table1[4][4] = {{10.69, 10.21, 10.11, 10.07},
                               {35.73, 32.22, 31.37, 30.99},
                               {63.43, 55.93, 53.75, 52.75},
                               {92.33, 81.04, 77.16, 75.29}};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      const ChordLutQuery q = lut.Query(d_tilde[i], p_tilde[j]);
      ASSERT_TRUE(q.in_range);
      EXPECT_NEAR(q.d_cm, table1[i][j], 0.25) << d_tilde[i] << " " << p_tilde[j];
    }
}

TEST(ChordLut, MatchesTheExactInversionClosely) {
  for (ChordModel m : {ChordModel::kPaper, ChordModel::kRayExact}) {
    const ChordLut& lut = ChordLut::Default(m);
    double worst = 0.0;
    for (double d = 8.0; d <= 95.0; d += 3.7)
      for (double p = 15.0; p <= 600.0; p += 11.3) {
        const ChordObservation o = ForwardChord(d, p, m);
        const ChordLutQuery q = lut.Query(o.d_tilde, o.p_tilde);
        ASSERT_TRUE(q.in_range) << d << " " << p;
        worst = std::max(worst, std::abs(q.d_cm - d));
      }
    EXPECT_LT(worst, 0.01) << ToString(m);
  }
}

TEST(ChordLut, ReportsQueriesOutsideItsDomain) {
  const ChordLut& lut = ChordLut::Default(ChordModel::kRayExact);
  EXPECT_FALSE(lut.Query(1000.0, 100.0).in_range);
  EXPECT_FALSE(lut.Query(30.0, 5000.0).in_range);
  EXPECT_FALSE(lut.Query(std::nan(""), 100.0).in_range);
  EXPECT_FALSE(lut.Query(150.0, 12.0).in_range);  // far wider than any circle at that depth
}

TEST(ChordLutParams, CheckRejectsBadRanges) {
  ChordLutParams p;
  p.d_max_cm = p.d_min_cm;
  EXPECT_THROW(p.Check(), std::invalid_argument);
  p = {};
  p.n2 = 1;
  EXPECT_THROW(p.Check(), std::invalid_argument);
  EXPECT_THROW(ParseChordModel("exact"), std::invalid_argument);
  EXPECT_EQ(ParseChordModel("ray"), ChordModel::kRayExact);
}

}  // namespace
}  // namespace forsense3d

namespace forsense3d {
namespace {

// The command line's cache: FORSENSE3D_CACHE_DIR first, then the XDG cache, then the home's.
TEST(ChordLut, DefaultCacheDirFollowsTheEnvironment) {
  const char* names[3] = {"FORSENSE3D_CACHE_DIR", "XDG_CACHE_HOME", "HOME"};
  std::string saved[3];
  bool had[3];
  for (int i = 0; i < 3; ++i) {
    const char* v = std::getenv(names[i]);
    had[i] = v != nullptr;
    if (v) saved[i] = v;
  }
  setenv("FORSENSE3D_CACHE_DIR", "/tmp/a", 1);
  setenv("XDG_CACHE_HOME", "/tmp/x", 1);
  setenv("HOME", "/tmp/h", 1);
  EXPECT_EQ(ChordLut::DefaultCacheDir(), "/tmp/a");
  unsetenv("FORSENSE3D_CACHE_DIR");
  EXPECT_EQ(ChordLut::DefaultCacheDir(), "/tmp/x/forsense3d");
  unsetenv("XDG_CACHE_HOME");
  EXPECT_EQ(ChordLut::DefaultCacheDir(), "/tmp/h/.cache/forsense3d");
  unsetenv("HOME");
  EXPECT_EQ(ChordLut::DefaultCacheDir(), "");
  for (int i = 0; i < 3; ++i)
    if (had[i]) setenv(names[i], saved[i].c_str(), 1);
}

TEST(ChordLut, SavesAndLoadsIdentically) {
  const std::string path = ::testing::TempDir() + "/forsense3d-lut-test.bin";
  ChordLutParams p;
  p.m1 = 200;
  p.n1 = 400;
  p.m2 = 50;
  p.n2 = 80;
  const ChordLut lut = ChordLut::Build(p);
  lut.Save(path);
  ChordLut loaded;
  ASSERT_TRUE(ChordLut::Load(path, p, &loaded));
  EXPECT_EQ(loaded.Query(30.0, 150.0).d_cm, lut.Query(30.0, 150.0).d_cm);
  EXPECT_EQ(loaded.d_tilde_max(), lut.d_tilde_max());
  ChordLutParams other = p;
  other.model = ChordModel::kPaper;
  EXPECT_FALSE(ChordLut::Load(path, other, &loaded));  // made with other parameters
  EXPECT_FALSE(ChordLut::Load(path + ".missing", p, &loaded));
  // A cache whose d~ range is finite at both ends but whose width overflows (every query's
  // index would be NaN): not used.
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    const double lo = -1.7e308, hi = 1.7e308;
    f.seekp(8 + 4 + 16 + 4 * 8);  // magic, model, m1 n1 m2 n2, then ranges[4] and [5]
    f.write(reinterpret_cast<const char*>(&lo), 8);
    f.write(reinterpret_cast<const char*>(&hi), 8);
  }
  EXPECT_FALSE(ChordLut::Load(path, p, &loaded));
  std::remove(path.c_str());
}

}  // namespace
}  // namespace forsense3d
