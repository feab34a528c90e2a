// The 2D depth-image method of the ForSense paper, "Measuring tree stem diameters and
// straightness with depth-image computer vision" ("Diameter algorithm", "Straightness algorithm"):
// two stem edges per image row, the two-edge chord formula (Eq. 1), the middle row taken as breast
// height and a straight-line/centre-line straightness (Eq. 2). It is the baseline the
// point-cloud method is compared against, implemented as the paper describes it: the camera is
// assumed level and at breast height, and nothing corrects for tilt, lean or height.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "forsense3d/core/camera.hpp"
#include "forsense3d/measure/status.hpp"

namespace forsense3d {

/// The ForSense paper, Eq. 1: d = 2 sqrt(a^2 b^2 / (a^2 - b^2)), with a the mean distance from the
/// camera to the two stem edges and b half the distance between them (metres). NaN unless a > b >
/// 0.
double DiameterEq1(double a_m, double b_m);

/// The depth image seen upright: rows run from the top of the stem down, columns across it.
/// Which image axis points down comes from gravity (the nearest of +v, -v, +u, -u); without
/// gravity the image is taken as stored upright (+v down).
struct UprightView {
  enum class Down { kPlusV, kMinusV, kPlusU, kMinusU };
  Down down = Down::kPlusV;
  int image_width_px = 0;
  int image_height_px = 0;

  static UprightView Choose(const std::optional<Eigen::Vector3d>& gravity_down_in_camera,
                            int image_width_px,
                            int image_height_px);
  int rows() const { return along_v() ? image_height_px : image_width_px; }
  int cols() const { return along_v() ? image_width_px : image_height_px; }
  bool along_v() const { return down == Down::kPlusV || down == Down::kMinusV; }
  /// Image coordinates (u, v) of upright coordinates (row, col); works for pixel centres and
  /// for the half-pixel boundaries between them.
  Eigen::Vector2d ImagePoint(double row, double col) const;
  /// The inverse: upright (row, col) of image point (u, v).
  Eigen::Vector2d UprightPoint(double u, double v) const;
  /// Focal length (pixels) along the upright rows (vertical) and across them (horizontal).
  double VerticalFocalPx(const Intrinsics& k) const { return along_v() ? k.fy_px : k.fx_px; }
  double HorizontalFocalPx(const Intrinsics& k) const { return along_v() ? k.fx_px : k.fy_px; }
};

struct Method2dParams {
  double crop_fraction = 0.5;           ///< middle share of the columns searched (the paper: 50%)
  double depth_cutoff_fraction = 0.25;  ///< keep depths within +/- this share of the stem distance
  double breast_height_m = 1.4;         ///< the height the middle row is taken to show
  std::array<double, 3> heights_m = {0.3, 1.4, 2.7};  ///< D1F, DBH, D9F
  int centre_window_px = 2;  ///< half size of the window at the image centre whose median depth
                             ///< is the camera-to-stem distance
  int min_run_px = 3;        ///< shorter runs are not a stem
  int max_gap_px = 0;        ///< dropout gaps (no depth) up to this long do not end a run; 0 is
                             ///< the paper's strictly continuous run
  double min_straightness_rows = 0.5;  ///< share of the rows between the end rows with a stem
  /// A run that reaches the edge of the searched columns (the stem wider than the crop, or
  /// ground and background inside the depth cutoff joined to it) is measured all the same, as
  /// the paper does, and flagged; true makes such a row kStemCutByEdge instead.
  bool reject_cut_runs = false;
  void Check() const;  ///< throws std::invalid_argument naming the bad field
};

/// The stem's run on one upright row and the Eq. 1 diameter from its two edges.
struct Row2d {
  MeasureStatus status = MeasureStatus::kNotRun;  ///< kOk, kTooFewPoints, kStemCutByEdge
  int row = -1;
  bool cut_by_crop = false;           ///< the run reaches the first or last searched column
  int first_col = -1, last_col = -1;  ///< first and last pixel of the run
  Eigen::Vector3d left_edge_in_camera = Eigen::Vector3d::Zero();   ///< D
  Eigen::Vector3d right_edge_in_camera = Eigen::Vector3d::Zero();  ///< E
  double a_m = 0.0;                                                ///< (CD + CE) / 2
  double b_m = 0.0;                                                ///< DE / 2
  double diameter_cm = 0.0;                                        ///< Eq. 1
  double mean_depth_m = 0.0;  ///< mean depth of the run's pixels
  double midpoint_col = 0.0;  ///< (first + last) / 2
};

struct Section2d {
  MeasureStatus status = MeasureStatus::kNotRun;  ///< kOk, kHeightOutOfView, or the row's
  double height_m = 0.0;                          ///< the height this row is taken to show
  Row2d row;
};

struct Method2dResult {
  MeasureStatus status = MeasureStatus::kNotRun;  ///< the DBH section's, or the first failure
  std::string status_detail;
  UprightView view;
  int crop_first_col = 0, crop_last_col = -1;  ///< the columns searched
  int middle_row = 0, centre_col = 0;
  double stem_distance_m = 0.0;  ///< median depth around the image centre
  double cutoff_near_m = 0.0, cutoff_far_m = 0.0;
  double metres_per_px = 0.0;         ///< mean stem depth of the middle row / vertical focal length
  std::array<Section2d, 3> sections;  ///< at params.heights_m
  // Straightness (Eq. 2) between the first and last section rows.
  MeasureStatus straightness_status = MeasureStatus::kNotRun;
  double straightness = 0.0;  ///< 1 - MD / DMD
  double md_m = 0.0;          ///< largest horizontal deviation of the centre line
  double dmd_cm = 0.0;        ///< diameter at the row of that deviation
  int md_row = -1;
  int num_centre_rows = 0;                   ///< rows between the end rows with a usable stem run
  std::vector<Eigen::Vector2d> centre_line;  ///< (row, midpoint col) of those rows
  std::vector<Eigen::Vector3i> edge_rows;    ///< (row, first col, last col) of those rows
  double time_ms = 0.0;
};

/// Measures one depth frame with the 2D method. `gravity_down_in_camera` only chooses which
/// image axis is up (UprightView); the method itself assumes a level camera.
Method2dResult MeasureFrame2d(const DepthImage& depth,
                              const Intrinsics& intrinsics,
                              const std::optional<Eigen::Vector3d>& gravity_down_in_camera,
                              const Method2dParams& params = {});

}  // namespace forsense3d
