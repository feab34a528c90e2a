// Test helper: a hand-made capture with its truth and measurement, for compare's tests.
#pragma once

#include <cmath>
#include <limits>
#include <string>

#include "forsense3d/eval/compare.hpp"

namespace forsense3d::testing {

inline FrameRow Row(const std::string& frame,
                    Method method,
                    double dbh,
                    double s = std::numeric_limits<double>::quiet_NaN()) {
  FrameRow r;
  r.frame = frame;
  r.method = method;
  r.status = std::isfinite(dbh) ? MeasureStatus::kOk : MeasureStatus::kNoTrunk;
  r.diameter_cm[HeightIndex(Quantity::kDbh)] = dbh;
  r.straightness = s;
  return r;
}

/// Three frames of tree "4" (DBH 30 cm, straightness 0.9): two level at 1.5 m, one pitched 12
/// degrees at 3.5 m; both methods measured, the 3d method missing the third frame.
inline CaptureForComparison HandMade() {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CaptureForComparison c;
  c.name = "hand";
  c.capture.info.depth = Intrinsics{64, 48, 50, 50, 32, 24};
  const double d = M_PI / 180.0;
  for (int i = 0; i < 3; ++i) {
    FrameInfo f;
    f.name = "f" + std::to_string(i);
    f.gravity_in_camera =
        i < 2 ? Eigen::Vector3d(0, 1, 0) : Eigen::Vector3d(0, std::cos(12 * d), std::sin(12 * d));
    c.capture.frames.push_back(f);
  }
  TreeTruth t;
  t.tree_id = "4";
  t.d030_cm = nan;
  t.dbh_cm = 30.0;
  t.d270_cm = nan;
  t.straightness_3d = 0.9;
  c.truth.trees.push_back(t);
  for (int i = 0; i < 3; ++i) {
    FrameTruth ft;
    ft.frame = "f" + std::to_string(i);
    ft.tree_ids = {"4"};
    ft.stem_pixels = {500};
    ft.distances_m = {i == 2 ? 3.5 : 1.5};
    c.truth.frames.push_back(ft);
  }
  CaptureMeasurement& m = c.measurement;
  m.frames = {Row("f0", Method::k3d, 30.5),
              Row("f1", Method::k3d, 29.5),
              Row("f2", Method::k3d, nan),
              Row("f0", Method::k2d, 31.0, 0.95),
              Row("f1", Method::k2d, 32.0, 0.85),
              Row("f2", Method::k2d, 35.0, 0.5)};
  TreeRow t3, t2;
  t3.method = Method::k3d;
  t3.diameter_cm[HeightIndex(Quantity::kDbh)].value = 30.0;
  t2.method = Method::k2d;
  t2.diameter_cm[HeightIndex(Quantity::kDbh)].value = 32.5;
  t2.straightness.value = 0.5;
  t2.diameter_rule = AggregateRule::kMean;
  m.trees = {t3, t2};
  return c;
}

}  // namespace forsense3d::testing
