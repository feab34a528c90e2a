// Trunk growth orientation from stripe line fits (Xiang et al. 2025, section 2.3,
// Eqs. 8-12).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "forsense3d/lifting/lifting.hpp"
#include "forsense3d/measure/ground_plane.hpp"
#include "forsense3d/measure/scanlines.hpp"
#include "forsense3d/measure/segmentation.hpp"
#include "forsense3d/measure/status.hpp"

namespace forsense3d {

struct OrientationParams {
  double stripes_bottom_m = 1.0;  ///< h_1
  double stripe_height_m = 0.2;   ///< Delta h
  int num_stripes = 4;            ///< stripes between h_1 and h_5 = 1.8 m
  int min_points_per_stripe = 4;  ///< a stripe with fewer centre points is not used
  double breast_height_m = 1.4;
  double max_stripe_disagreement_deg = 8.0;  ///< stripes further apart than this disagree: the
                                             ///< largest agreeing group is kept, and with no
                                             ///< two agreeing there is no orientation
  double max_lean_deg = 45.0;                ///< an axis leaning more is taken as a failed estimate
  /// Where fewer than two stripes of h_1..h_5 hold min_points_per_stripe centre points (the
  /// stem is seen elsewhere: a close-up of its foot, a span starting at 2 m), num_stripes
  /// stripes are laid over the span its centre points cover instead, when it is at least this
  /// long.
  double min_visible_span_m = 0.3;
  void Check() const;
};

struct StripeLine {
  double bottom_m = 0.0;  ///< stripe covers heights (bottom, bottom + Delta h]
  int num_points = 0;     ///< centre points in the stripe
  bool used = false;
  Eigen::Vector3d point_in_camera = Eigen::Vector3d::Zero();      ///< on the fitted line
  Eigen::Vector3d direction_in_camera = Eigen::Vector3d::Zero();  ///< o_k, unit, upwards
  double rms_m = 0.0;  ///< distance of the centre points from the line
};

struct OrientationResult {
  MeasureStatus status = MeasureStatus::kNotRun;  ///< kOk, kNoOrientation or kStemCutByEdge
  int num_border_runs = 0;       ///< trunk runs left out because they touch the image border
  bool used_whole_span = false;  ///< the stripes disagreed: o is one line through all of them
  bool stripes_over_visible_span = false;  ///< the stripes lie over the span the stem is seen
                                           ///< over, not h_1..h_5
  Eigen::Vector3d axis_in_camera = Eigen::Vector3d::Zero();  ///< o (Eq. 9), unit, upwards
  std::vector<StripeLine> stripes;
  std::vector<Eigen::Vector3d> centre_points_in_camera;  ///< centre pixel points of all stripes
  std::vector<Eigen::Vector2i> centre_pixels;
  Eigen::Vector3d c0_in_camera = Eigen::Vector3d::Zero();  ///< breast-height centre (Eq. 12)
  Eigen::Vector2i c0_px = Eigen::Vector2i(-1, -1);         ///< (u0*, v0*) (Eq. 11)
  double lean_deg = 0.0;  ///< angle between o and the upward vertical (-gravity)
};

/// Height of a point above the ground plane measured along the trunk axis (Eq. 10): the
/// distance from p back along o to the plane. Inline: a loop over a frame's trunk pixels makes
/// its divisor n . o once.
inline double HeightAlongAxis(const Plane& ground,
                              const Eigen::Vector3d& axis,
                              const Eigen::Vector3d& p_in_camera) {
  return ground.Height(p_in_camera) / ground.normal_up.dot(axis);
}

/// For each scan line, the centre pixel of the trunk's longest run; the centres whose height
/// (Eq. 7) falls in a stripe give that stripe's 3D line (least squares, Eq. 8); o is the mean
/// of the stripe directions (Eq. 9); c0 is the centre point nearest breast height along o
/// (Eqs. 10-12). Where the stem is not seen at h_1..h_5, the stripes lie over the span it is
/// seen over (OrientationParams::min_visible_span_m).
/// `runs` are the trunk mask's runs (TrunkRuns), made once per frame.
OrientationResult EstimateTrunkOrientation(const OrganisedCloud& cloud,
                                           const std::vector<ScanRun>& runs,
                                           const Plane& ground,
                                           const Eigen::Vector3d& gravity_down,
                                           ScanAxis axis,
                                           const OrientationParams& params = {});

}  // namespace forsense3d
