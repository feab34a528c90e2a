#include "forsense3d/viz/compare_plots.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "../test_util.hpp"
#include "forsense3d/core/random.hpp"
#include "forsense3d/viz/headless.hpp"

namespace forsense3d::viz {
namespace {

Comparison MakeComparison() {
  Comparison c;
  Random rng(42);
  for (int i = 0; i < 30; ++i)
    for (Method method : {Method::k2d, Method::k3d})
      for (Quantity q : {Quantity::kDbh, Quantity::kD270, Quantity::kStraightness}) {
        MatchedValue v;
        v.capture = "c" + std::to_string(i / 3);
        v.frame = std::to_string(i);
        v.method = method;
        v.quantity = q;
        const bool s = q == Quantity::kStraightness;
        const bool two_d = method == Method::k2d;
        v.truth = s ? rng.Uniform(0.8, 1.0) : rng.Uniform(15, 50);
        v.estimate = v.truth + rng.Normal(0.0, s ? 0.02 : (two_d ? 2.0 : 0.5));
        if (i == 7 && two_d) v.estimate = NAN;  // a frame the 2D method missed
        v.distance_m = 1.0 + 4.0 * i / 30.0;
        v.tilt_deg = 25.0 * (i % 5) / 5.0;
        v.camera = "848x480";
        c.frame_values.push_back(v);
      }
  return c;
}

TEST(WriteComparePlots, OnePlotPerKindWithEveryPoint) {
  ASSERT_TRUE(EnsureDisplay().ok) << EnsureDisplay().message;
  testing::TempDir tmp;
  const Comparison c = MakeComparison();
  const ComparePlotsResult r = WriteComparePlots(c, tmp / "plots");
  std::map<std::string, int> points;
  for (const PlotInfo& p : r.plots) {
    points[std::filesystem::path(p.path).filename().string()] = p.num_points;
    const cv::Mat img = cv::imread(p.path);
    ASSERT_FALSE(img.empty()) << p.path;
    EXPECT_EQ(img.cols, ComparePlotsParams().width_px);
    EXPECT_EQ(img.rows, ComparePlotsParams().height_px);
  }
  // No D0.3 values: no D0.3 plots. 59 pairs of each (one 2D frame missed).
  EXPECT_EQ(points.count("scatter_d030.png"), 0u);
  EXPECT_EQ(points["scatter_dbh.png"], 59);
  EXPECT_EQ(points["bland_altman_dbh.png"], 59);
  EXPECT_EQ(points["box_dbh_distance.png"], 59);
  EXPECT_EQ(points["box_dbh_tilt.png"], 59);
  EXPECT_EQ(points["scatter_d270.png"], 59);
  EXPECT_EQ(points["straightness.png"], 59);
  EXPECT_EQ(r.plots.size(), 10u);
  // The scatter shows both methods' markers.
  const cv::Mat img = cv::imread(tmp / "plots/scatter_dbh.png");
  int orange = 0, blue = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      orange += p[2] > 200 && p[1] > 90 && p[1] < 150 && p[0] < 60;
      blue += p[0] > 170 && p[2] < 60 && p[1] > 60 && p[1] < 120;
    }
  EXPECT_GT(orange, 100);
  EXPECT_GT(blue, 100);
}

}  // namespace
}  // namespace forsense3d::viz
