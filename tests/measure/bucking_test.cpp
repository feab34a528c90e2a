#include "forsense3d/measure/bucking.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

namespace forsense3d {
namespace {

// A stem tapering `taper` m/m from `d0` at `from_m`, with a bow of `bow_m` towards +x between
// bow_from and bow_to, sampled every `step` m.
StemTaper Stem(double from_m,
               double to_m,
               double d0,
               double taper,
               double bow_m = 0.0,
               double bow_from = 0.0,
               double bow_to = 1.0,
               double step = 0.05) {
  std::vector<double> hs, ds;
  std::vector<Eigen::Vector3d> cs;
  for (int i = 0; from_m + step * i <= to_m + 1e-9; ++i) {
    const double h = from_m + step * i;
    hs.push_back(h);
    ds.push_back(d0 - taper * (h - from_m));
    const double x = h > bow_from && h < bow_to
                         ? bow_m * std::sin(M_PI * (h - bow_from) / (bow_to - bow_from))
                         : 0.0;
    cs.push_back(Eigen::Vector3d(x, h, 2.0));
  }
  return MakeStemTaper(hs, ds, cs);
}

// A random stem from 0.3 m: min_length_m to 1.5 m longer, its butt min_d0_m to 0.2 m
// thicker, tapering up to max_taper m/m and bowed up to max_bow_m over a random span.
StemTaper RandomStem(
    std::mt19937& rng, double min_length_m, double min_d0_m, double max_taper, double max_bow_m) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double length = min_length_m + 1.5 * u(rng);
  const double d0 = min_d0_m + 0.2 * u(rng);
  const double taper = max_taper * u(rng);
  const double bow = max_bow_m * u(rng);
  const double bow_from = 0.3 + length * u(rng) * 0.5;
  const double bow_to = 0.3 + length * (0.5 + 0.5 * u(rng));
  return Stem(0.3, 0.3 + length, d0, taper, bow, bow_from, bow_to);
}

// Every plan by explicit enumeration: the next log may start at any grid cut at or above the
// top of the last one (the cuts between are waste).
double BruteForce(const StemTaper& t, const BuckingParams& p, int k_min, int k_max) {
  double best = 0.0;
  for (int k = k_min; k < k_max; ++k)
    for (int pi = 0; pi < static_cast<int>(p.products.size()); ++pi) {
      const LogProduct& prod = p.products[pi];
      const int n =
          prod.max_length_m > prod.min_length_m
              ? static_cast<int>(std::floor(
                    (prod.max_length_m - prod.min_length_m) / prod.length_step_m + 1e-9)) +
                    1
              : 1;
      for (int li = 0; li < n; ++li) {
        const double len = prod.min_length_m + li * prod.length_step_m;
        const BuckedLog log = MeasureLog(t, p, pi, t.from_m() + k * p.grid_m, len);
        if (!(log.value > 0.0)) continue;
        const int cells =
            std::max(1, static_cast<int>(std::ceil((len + p.trim_m + p.kerf_m) / p.grid_m - 1e-9)));
        best = std::max(best, log.value + BruteForce(t, p, k + cells, k_max));
      }
    }
  return best;
}

TEST(OptimiseBucking, EqualsBruteForceOnFiftyRandomSmallCases) {
  std::mt19937 rng(20261215);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int c = 0; c < 50; ++c) {
    const StemTaper t = RandomStem(rng, 1.5, 0.15, 0.02, 0.05);
    BuckingParams p;
    p.grid_m = 0.15 + 0.1 * u(rng);
    p.kerf_m = 0.01 * u(rng);
    p.trim_m = 0.1 * u(rng);
    p.products.clear();
    const int n_products = 1 + static_cast<int>(3 * u(rng));
    for (int i = 0; i < n_products; ++i) {
      LogProduct lp;
      lp.name = "p" + std::to_string(i);
      lp.min_length_m = 0.3 + 0.7 * u(rng);
      lp.max_length_m = lp.min_length_m + 0.8 * u(rng);
      lp.length_step_m = 0.2 + 0.2 * u(rng);
      lp.min_small_end_diameter_cm = 10.0 + 15.0 * u(rng);
      lp.max_sweep_cm_per_m = 3.0 * u(rng);
      lp.value_per_m3 = 10.0 + 90.0 * u(rng);
      lp.bark_deduction_cm = u(rng);
      lp.straightness_weighted = u(rng) < 0.3;
      p.products.push_back(lp);
    }
    const BuckingPlan plan = OptimiseBucking(t, p);
    ASSERT_EQ(plan.status, MeasureStatus::kOk);
    const int k_max = static_cast<int>(std::floor((t.to_m() - t.from_m()) / p.grid_m + 1e-9));
    const double brute = BruteForce(t, p, 0, k_max);
    EXPECT_NEAR(plan.total_value, brute, 1e-9 * std::max(1.0, brute)) << "case " << c;
    // The plan is what it says: logs in order, apart by trim and kerf, each meeting its product.
    double sum = 0.0, top = t.from_m() - 1.0;
    for (const BuckedLog& log : plan.logs) {
      EXPECT_GE(log.from_m, top - 1e-9) << "case " << c;
      top = log.cut_m + p.kerf_m;
      EXPECT_LE(log.cut_m, t.to_m() + 1e-9);
      EXPECT_GT(log.value, 0.0);
      sum += log.value;
    }
    EXPECT_NEAR(sum, plan.total_value, 1e-9);
    EXPECT_GE(plan.total_value + 1e-9,
              BuckFixedLengths(t, p.products[0].min_length_m, p).total_value)
        << "case " << c;
  }
}

// Products with the same lengths share each cut's log shape and volume in the optimiser; each
// must still be held to its own small end, sweep and price.
TEST(OptimiseBucking, ProductsSharingALengthEachKeepTheirOwnLimits) {
  std::mt19937 rng(20261224);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int c = 0; c < 30; ++c) {
    const StemTaper t = RandomStem(rng, 2.0, 0.12, 0.04, 0.06);
    BuckingParams p;
    p.grid_m = 0.3;
    LogProduct saw{"saw", 1.2, 2.4, 0.6, 20.0, 1.0, 100.0, 1.0, false};
    LogProduct pulp{"pulp", 1.2, 2.4, 0.6, 5.0, 5.0, 30.0, 0.5, false};
    LogProduct veneer{"veneer", 1.8, 1.8, 0.3, 12.0, 0.3 * u(rng), 160.0, 0.0, true};
    p.products = {saw, pulp, veneer};
    const BuckingPlan plan = OptimiseBucking(t, p);
    ASSERT_EQ(plan.status, MeasureStatus::kOk);
    const int k_max = static_cast<int>(std::floor((t.to_m() - t.from_m()) / p.grid_m + 1e-9));
    const double brute = BruteForce(t, p, 0, k_max);
    EXPECT_NEAR(plan.total_value, brute, 1e-12 * std::max(1.0, brute)) << "case " << c;
    for (const BuckedLog& log : plan.logs) {
      const BuckedLog again = MeasureLog(t, p, log.product, log.from_m, log.length_m);
      EXPECT_EQ(log.value, again.value) << "case " << c;
      EXPECT_EQ(log.volume_m3, again.volume_m3) << "case " << c;
      const LogProduct& prod = p.products[static_cast<size_t>(log.product)];
      EXPECT_GE(log.small_end_diameter_cm, prod.min_small_end_diameter_cm - 1e-9) << "case " << c;
      EXPECT_LE(log.sweep_cm_per_m, prod.max_sweep_cm_per_m + 1e-9) << "case " << c;
    }
  }
}

TEST(OptimiseBucking, AStraightStemGivesASawlogFromTheBase) {
  const StemTaper t = Stem(0.3, 3.0, 0.30, 0.01);
  const BuckingPlan plan = OptimiseBucking(t);
  ASSERT_EQ(plan.status, MeasureStatus::kOk);
  ASSERT_GE(plan.logs.size(), 1u);
  EXPECT_EQ(plan.logs[0].product_name, "sawlog");
  EXPECT_NEAR(plan.logs[0].from_m, 0.3, 1e-9);
  EXPECT_NEAR(plan.logs[0].length_m, 2.4, 1e-9);
  EXPECT_NEAR(plan.logs[0].sweep_cm_per_m, 0.0, 1e-9);
  // Smalian over a frustum sampled every 5 cm is exact to 1e-6 here.
  const double da = 0.30, db = 0.30 - 0.01 * 2.4;
  EXPECT_NEAR(plan.logs[0].volume_m3, M_PI * 2.4 * (da * da + da * db + db * db) / 12.0, 1e-5);
  EXPECT_NEAR(plan.logs[0].small_end_diameter_cm, 100.0 * db - 1.0, 1e-9);
}

TEST(OptimiseBucking, ACrookedStemIsCutAroundTheBendWhereFixedLogsFail) {
  // A sharp 6 cm bow over 1.5-2.5 m: a 2.4 m log from the base sweeps 2.5 cm/m, too much for a
  // sawlog (fixed logs: pulpwood, then a sawlog); the optimiser puts a short sawlog below the
  // bend's worst and a sawlog above it (+21% value).
  const StemTaper t = Stem(0.3, 5.5, 0.34, 0.01, 0.06, 1.5, 2.5);
  const BuckingPlan fixed = BuckFixedLengths(t, 2.4);
  const BuckingPlan best = OptimiseBucking(t);
  ASSERT_EQ(best.status, MeasureStatus::kOk);
  ASSERT_FALSE(fixed.logs.empty());
  EXPECT_NE(fixed.logs[0].product_name, "sawlog");
  EXPECT_GT(fixed.logs[0].sweep_cm_per_m, 2.0);
  EXPECT_GT(best.total_value, fixed.total_value * 1.1);
  bool has_sawlog = false;
  for (const BuckedLog& log : best.logs) has_sawlog |= log.product_name == "sawlog";
  EXPECT_TRUE(has_sawlog);
}

TEST(OptimiseBucking, TheStraightnessSplitMaximisesHarvestableVolume) {
  // The ForSense paper's split as one product set: any length, value = volume x straightness.
  // On a stem with a bow in its upper half, cutting below the bow beats one whole log.
  const StemTaper t = Stem(0.3, 4.3, 0.30, 0.01, 0.05, 2.3, 4.3);
  BuckingParams p;
  LogProduct split;
  split.name = "straight log";
  split.min_length_m = 0.5;
  split.max_length_m = 4.0;
  split.length_step_m = 0.1;
  split.min_small_end_diameter_cm = 0.0;
  split.max_sweep_cm_per_m = 100.0;
  split.value_per_m3 = 1.0;
  split.bark_deduction_cm = 0.0;
  split.straightness_weighted = true;
  p.products = {split};
  p.trim_m = 0.0;
  p.kerf_m = 0.0;
  const BuckingPlan plan = OptimiseBucking(t, p);
  ASSERT_GE(plan.logs.size(), 2u);
  const BuckedLog whole = MeasureLog(t, p, 0, 0.3, 4.0);
  EXPECT_GT(plan.total_value, whole.value);
  EXPECT_LT(whole.straightness, 0.85);
}

TEST(MeasureLog, ALogBeyondTheTaperHasNoValue) {
  const StemTaper t = Stem(0.3, 2.0, 0.30, 0.0);
  const BuckedLog log = MeasureLog(t, BuckingParams{}, 0, 0.3, 2.4);
  EXPECT_DOUBLE_EQ(log.value, 0.0);
  EXPECT_TRUE(std::isnan(log.volume_m3));
  EXPECT_TRUE(OptimiseBucking(t).logs.size() <= 1u);  // a short log or pulp at most
}

TEST(BuckFixedLengths, CutsOneLengthAfterAnother) {
  const StemTaper t = Stem(0.3, 6.0, 0.40, 0.01);
  const BuckingPlan plan = BuckFixedLengths(t, 2.4);
  ASSERT_EQ(plan.logs.size(), 2u);
  EXPECT_NEAR(plan.logs[0].from_m, 0.3, 1e-9);
  // 2.4 m + 0.1 m trim + 5 mm kerf takes 51 grid steps of 5 cm.
  EXPECT_NEAR(plan.logs[1].from_m, 0.3 + 2.55, 1e-9);
}

TEST(BuckingParams, CheckNamesTheBadProduct) {
  BuckingParams p;
  p.products[1].max_length_m = 0.5;
  try {
    p.Check();
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("short sawlog"), std::string::npos) << e.what();
  }
  p = BuckingParams{};
  p.products.clear();
  EXPECT_THROW(p.Check(), std::invalid_argument);
  p = BuckingParams{};
  p.grid_m = 0.0;
  EXPECT_THROW(p.Check(), std::invalid_argument);
  // Values a products file may hold that would overflow the grid or ask for millions of
  // lengths: refused.
  p = BuckingParams{};
  p.products[0].max_length_m = 1e300;
  EXPECT_THROW(p.Check(), std::invalid_argument);
  p = BuckingParams{};
  p.products[2].length_step_m = 1e-6;
  EXPECT_THROW(p.Check(), std::invalid_argument);
  p = BuckingParams{};
  p.trim_m = 1e300;
  EXPECT_THROW(p.Check(), std::invalid_argument);
}

}  // namespace
}  // namespace forsense3d
