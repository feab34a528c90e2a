// Diameter of one cross-section of the trunk: chord + LUT (seed 001, Eqs. 13-24) with a
// circle-fit cross-check.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "forsense3d/core/camera.hpp"
#include "forsense3d/lifting/lifting.hpp"
#include "forsense3d/measure/chord.hpp"
#include "forsense3d/measure/circle_fit.hpp"
#include "forsense3d/measure/scanlines.hpp"
#include "forsense3d/measure/segmentation.hpp"
#include "forsense3d/measure/status.hpp"

namespace forsense3d {

/// The trunk-aligned frame: y along the trunk axis o (up), z the camera's forward direction
/// made perpendicular to o, x = y x z. It is the rotation of Eq. (16) taken about the optical
/// centre instead of c0 (the two differ by a translation), so the camera stays at the origin
/// of every cross-section plane y = const and the chord geometry of Fig. 3 holds exactly for
/// a cylinder of any lean.
struct StemFrame {
  Eigen::Matrix3d stem_from_camera = Eigen::Matrix3d::Identity();
  static StemFrame FromAxis(const Eigen::Vector3d& axis_in_camera);
};

/// Where the section's angular width comes from (docs/measurement.md).
enum class SectionWidth {
  kTangents,    ///< the tangents from the circle fit's centre through each line's outermost point
  kPixelEdges,  ///< the half-pixel edges of the runs, fitted along the edge window
  kCombined,    ///< both, weighted by their standard errors
};
const char* ToString(SectionWidth width);
/// "tangents", "pixel-edges" or "combined"; throws std::invalid_argument otherwise.
SectionWidth ParseSectionWidth(const std::string& name);

struct SectionParams {
  ChordModel model = ChordModel::kRayExact;  ///< LUT forward model (the accuracy benchmark's pick)
  bool align_to_trunk = true;  ///< false: the paper's "not transformed" variant (camera frame,
                               ///< heights by Eq. 7, width from the pixel count)
  double band_half_height_m = 0.01;  ///< the 2 cm band of Eq. (17), widened to 1.5 pixel
                                     ///< pitches where the image is coarser
  int min_scanlines = 1;
  int min_points = 8;
  double min_arc_coverage_deg = 100.0;
  double fit_tolerance_abs_cm = 2.0;   ///< allowed |d_circle - d_chord|: the largest of these
  double fit_tolerance_rel = 0.10;     ///< fraction of d
  double fit_tolerance_sigmas = 3.0;   ///< standard errors of the circle's diameter
  double fit_tolerance_max_rel = 0.5;  ///< but never more than this fraction of d (or the
                                       ///< absolute tolerance): a circle too uncertain to
                                       ///< check the chord within half of d does not pass it
  double max_outlier_fraction = 0.3;   ///< more arc points than this off the circle (> 3 sigma
                                       ///< or > r / 4 + 3 mm): fit_disagreement (not one
                                       ///< stem's section)
  SectionWidth width = SectionWidth::kCombined;  ///< where the angular width comes from
  /// The half-pixel edges are fitted by a straight line per side over the scan lines within
  /// this many pixel pitches of the height (at least the band, at most the cap below), which
  /// averages their quantisation where the edge crosses pixel columns (docs/measurement.md).
  /// 0: the band's lines alone.
  double edge_window_pitches = 10.0;
  double edge_window_max_half_height_m = 0.15;  ///< the window's cap (at most 0.25 m)
  CircleFitParams circle;
  int max_circle_points = 600;  ///< the circle fit uses an even subsample beyond this
  void Check() const;
};

struct SectionResult {
  MeasureStatus status = MeasureStatus::kNotRun;
  double height_m = 0.0;             ///< requested height along the axis
  double band_half_height_m = 0.0;   ///< as used
  int num_scanlines = 0;             ///< scan lines crossing the band
  int num_cut_scanlines = 0;         ///< of those, touching the image border
  int num_occluded_scanlines = 0;    ///< of those, with a nearer object beside an end: the
                                     ///< silhouette there is the occluder's, not the stem's
  int num_points = 0;                ///< arc points
  int num_outliers = 0;              ///< arc points left out of p~ (circle residual > 3 sigma)
  double chord_width_px = 0.0;       ///< N_BH: the band's width in pixels (Eq. 18)
  double mean_chord_depth_cm = 0.0;  ///< p~ (Eq. 20)
  double initial_diameter_cm = 0.0;  ///< d~ (Eq. 23)
  double diameter_cm = 0.0;          ///< after the LUT
  double centre_distance_m = 0.0;    ///< from the camera to the stem axis, perpendicular to it
  Eigen::Vector3d centre_in_camera = Eigen::Vector3d::Zero();  ///< chord + LUT section centre
  Eigen::Vector3d circle_centre_in_camera = Eigen::Vector3d::Zero();  ///< the circle fit's
  Eigen::Vector3d axis_in_camera = Eigen::Vector3d::Zero();  ///< the section plane's normal
  CircleFitResult circle;             ///< in the section's centre-aligned (x, z) coordinates
  double fit_tolerance_cm = 0.0;      ///< the tolerance the disagreement test used
  int num_soft_scanlines = 0;         ///< band lines with an end that no depth jump follows (a mask
                                      ///< stop on continuous surface, not a silhouette)
  int num_edge_lines = 0;             ///< scan lines of the edge window the edge fits used
  double edge_sigma_px = 0.0;         ///< standard error of the fitted edges' width, pixels
  double tangent_sigma_px = 0.0;      ///< standard error of the tangents' width, pixels
  double residual_correlation = 0.0;  ///< lag-one correlation of the circle's residuals along
                                      ///< the scan lines (0-0.95)
  double tangent_weight = 0.0;        ///< share of the tangents in the width (0-1)
  std::vector<Eigen::Vector2d> arc_points_m;      ///< (x, z) in the section plane, z towards the
                                                  ///< section centre, camera at the origin
  std::vector<Eigen::Vector2d> raw_arc_points_m;  ///< (x, z) of the same points in the camera
                                                  ///< frame, before the rotation
};

/// The allowed |d_circle - d_chord| in cm: the largest of fit_tolerance_abs_cm,
/// fit_tolerance_rel x d and fit_tolerance_sigmas x the circle's standard error, capped at
/// the larger of fit_tolerance_abs_cm and fit_tolerance_max_rel x d.
double FitTolerance(const SectionParams& params, double diameter_cm, double circle_sigma_cm);

/// One side's half-pixel edge positions `pos` (pixels along the scan lines) on the scan lines
/// `line`, fitted by a straight line and evaluated at `line0`. Lines off the fit by more than
/// a pixel and three robust sigmas (a knot, a mixed pixel) are dropped once. The standard
/// error is the larger of the residuals' and the quantisation's: a quantised straight edge
/// that crosses k pixel columns over the window has its fitted position off by at most
/// sqrt(1/12) / sqrt(1 + k) pixel in RMS (sqrt(1/12) when it crosses none, as for one line;
/// section_test checks this by simulation).
struct EdgeLine {
  bool ok = false;        ///< false: fewer than 3 lines, or all on one line
  double at_px = 0.0;     ///< the fitted edge at line0, pixels along the scan line
  double sigma_px = 0.0;  ///< its standard error, pixels
  int num_lines = 0;      ///< lines the fit kept
};
EdgeLine FitEdgeLine(const std::vector<double>& line, const std::vector<double>& pos, double line0);

/// What a section measurement needs from the earlier stages of a frame.
struct SectionInput {
  const OrganisedCloud* cloud = nullptr;
  const PixelMask* trunk = nullptr;
  const std::vector<float>* heights_m = nullptr;  ///< per pixel: along the axis (Eq. 10) when
                                                  ///< aligned, else Eq. 7; NaN off the trunk
  Intrinsics intrinsics;
  ScanAxis scan_axis = ScanAxis::kRows;
  StemFrame frame;
  /// The trunk's longest run on every scan line (TrunkRuns in scanlines.hpp); computed from
  /// the mask when null. Sharing them saves the three sections of a frame two image passes.
  const std::vector<ScanRun>* runs = nullptr;
};

/// Chord + LUT diameter at `height_m`, cross-checked by a circle fit:
///  - scan lines whose trunk run is centred within the band give the arc points and the two
///    tangent rays through the outer edges of their end pixels;
///  - in the stem frame, projected along the axis, the tangent rays give the angular width;
///    the section is turned so that its centre direction is +z, which makes the chord AB
///    perpendicular to z; N_BH = f (tan b_B - tan b_A), p~ = mean z of the arc points (Eq. 20);
///  - the width is then refined (params.width): the circle fit's tangents through each line's
///    outermost point, and the run edges (RunEdgePx) fitted along the edge window
///    (FitEdgeLine) and kept where they agree with the band's, weighted by their standard
///    errors (docs/measurement.md);
///  - l~ = p~ N_BH / f (Eq. 22), d~ (Eq. 23), d from the LUT.
SectionResult MeasureSection(const SectionInput& in,
                             double height_m,
                             const SectionParams& params = {});

}  // namespace forsense3d
