// Diameter of one cross-section of the trunk: chord + LUT (Xiang, Fei and Zhang, "Single Shot
// High-Accuracy Diameter at Breast Height Measurement with Smartphone Embedded Sensors",
// Sensors 2025, 25, 5060, Eqs. 13-24) with a circle-fit cross-check. The stages: the arc
// (section_arc.hpp), the width estimates (section_width.hpp), the chord solution (chord.hpp),
// the circle fit (circle_fit.hpp).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "forsense3d/measure/chord.hpp"
#include "forsense3d/measure/circle_fit.hpp"
#include "forsense3d/measure/section_arc.hpp"
#include "forsense3d/measure/section_width.hpp"
#include "forsense3d/measure/status.hpp"

namespace forsense3d {

struct SectionParams {
  ChordModel model = ChordModel::kRayExact;  ///< LUT forward model (the accuracy benchmark's pick)
  /// Where the chord LUTs are kept between runs (ChordLut::Default); empty: built in memory.
  std::string lut_cache_dir;
  SectionArcParams arc;  ///< band, edge window, alignment (arc.align_to_trunk = false: the
                         ///< paper's "not transformed" variant, width from the pixel count)
  SectionWidth width = SectionWidth::kCombined;  ///< where the angular width comes from
  double min_arc_coverage_deg = 100.0;
  double fit_tolerance_abs_m = 0.02;  ///< allowed |d_circle - d_chord|: the largest of these
  double fit_tolerance_rel = 0.10;    ///< fraction of d, where an end of a band line is soft
  /// The same where every band line ends at a silhouette (a depth jump at both ends, so the
  /// chord's width is sound): the front arc of an oval section whose axis across the view is
  /// a and along the line of sight b curves with radius a^2 / b, so the circle reads a / b of
  /// the chord's diameter, and real stems are some 20% out of round (the section outline calls
  /// 30% a failed fit).
  double fit_tolerance_rel_silhouettes = 0.20;
  double fit_tolerance_sigmas = 3.0;   ///< standard errors of the circle's diameter
  double fit_tolerance_max_rel = 0.5;  ///< but never more than this fraction of d (or the
                                       ///< absolute tolerance): a circle too uncertain to
                                       ///< check the chord within half of d does not pass it
  double max_outlier_fraction = 0.3;   ///< more arc points than this off the circle (> 3 sigma
                                       ///< or > r / 4 + 3 mm): fit_disagreement (not one
                                       ///< stem's section)
  /// A stem narrower than this (pixels across, N_BH) is kTooNarrow: a pixel of its edges is a
  /// third of its width.
  double min_width_px = 3.0;
  /// Below this width the circle fit cannot resolve the arc's curvature from the few noisy
  /// points of each line (its coverage, outliers and disagreement are not tested; the chord
  /// and LUT stand on the width and the mean depth alone).
  double min_circle_check_width_px = 10.0;
  CircleFitParams circle;
  int max_circle_points = 600;  ///< the circle fit uses an even subsample beyond this
  void Check() const;
};

/// How the angular width was made (SectionParams::width).
struct SectionWidthResult {
  double chord_width_px = 0.0;        ///< N_BH: the width in pixels (Eq. 18)
  int num_edge_lines = 0;             ///< scan lines of the edge window the edge fits used
  double edge_sigma_px = 0.0;         ///< standard error of the fitted edges' width, pixels
  double tangent_sigma_px = 0.0;      ///< standard error of the tangents' width, pixels
  double residual_correlation = 0.0;  ///< lag-one correlation of the circle's residuals along
                                      ///< the scan lines (0-0.95)
  double tangent_weight = 0.0;        ///< share of the tangents in the width (0-1)
};

struct SectionResult {
  MeasureStatus status = MeasureStatus::kNotRun;
  double height_m = 0.0;  ///< requested height along the axis
  SectionArc arc;         ///< band lines, their ends and the arc points
  SectionWidthResult width;
  ChordSolution chord;           ///< p~, d~, d and the centre distance
  int num_outliers = 0;          ///< arc points left out of p~ (circle residual > 3 sigma)
  CircleFitResult circle;        ///< in the section's centre-aligned (x, z) coordinates
  double fit_tolerance_m = 0.0;  ///< the tolerance the disagreement test used
  Eigen::Vector3d centre_in_camera = Eigen::Vector3d::Zero();  ///< chord + LUT section centre
  Eigen::Vector3d circle_centre_in_camera = Eigen::Vector3d::Zero();  ///< the circle fit's
  Eigen::Vector3d axis_in_camera = Eigen::Vector3d::Zero();  ///< the section plane's normal
  bool ok() const { return status == MeasureStatus::kOk; }
  double diameter_m() const { return chord.diameter_m; }  ///< after the LUT (0 when out of it)
  double centre_distance_m() const { return chord.centre_distance_m; }  ///< camera to the axis
};

/// The allowed |d_circle - d_chord| in metres: the largest of fit_tolerance_abs_m,
/// fit_tolerance_rel x d (fit_tolerance_rel_silhouettes where every band line ends at a
/// silhouette) and fit_tolerance_sigmas x the circle's standard error, capped at the larger of
/// fit_tolerance_abs_m and fit_tolerance_max_rel x d.
double FitTolerance(const SectionParams& params,
                    double diameter_m,
                    double circle_sigma_m,
                    bool all_silhouettes = false);

/// The camera-frame point of (x, z) in the arc's section plane (the stem frame's, or the
/// unaligned one), at the arc's height above the ground (SectionArc::height_gradient); at the
/// arc points' mean position along the axis where the height does not change along it.
Eigen::Vector3d ArcPointInCamera(const SectionArc& arc, const Eigen::Vector2d& xz_in_section_plane);

/// A section's centre from its arc alone, without the circle fit or the width refinement: the
/// half-pixel width (the edge window's fit where it agrees), the chord solution, and the centre
/// on the centre bearing at the chord's centre distance. Cheap enough for many heights along
/// the stem.
struct ArcCentre {
  MeasureStatus status = MeasureStatus::kNotRun;  ///< kOk, the arc's own status, or kOutOfLut
  ChordSolution chord;
  Eigen::Vector2d centre_in_section_plane_m = Eigen::Vector2d::Zero();  ///< (x, z), stem frame
  Eigen::Vector3d centre_in_camera = Eigen::Vector3d::Zero();
};
ArcCentre ChordCentreOfArc(const SectionArc& arc,
                           const Intrinsics& intrinsics,
                           ScanAxis scan_axis,
                           const ChordLut& lut);

/// Chord + LUT diameter at `height_m`, cross-checked by a circle fit:
///  - GatherSectionArc: the band's scan lines and their arc points, turned to the section's
///    centre bearing so that the chord AB is perpendicular to z;
///  - the angular width from the half-pixel edges (MeasurePixelEdgeWidth), l~ = p~ x width
///    (Eq. 22), d~ (Eq. 23), d from the LUT (SolveChord);
///  - a circle fit started from the chord's circle; points off it leave p~;
///  - the width refined (params.width): the circle's tangents (FitTangentsToCircle) and the
///    pixel edges, weighted by their standard errors (CombineWidths), and the chord solved
///    again;
///  - the status: low arc coverage, or fit disagreement (many points off the circle, or the
///    circle's diameter beyond FitTolerance of the chord's).
SectionResult MeasureSection(const SectionInput& in,
                             double height_m,
                             const SectionParams& params = {});

}  // namespace forsense3d
