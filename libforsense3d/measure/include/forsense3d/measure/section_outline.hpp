// One stem section seen from many posed views, fused into its outline: what a girth tape reads.
//
// A single view sees one width of an out-of-round section: its chord + LUT diameter is, to
// first order, the section's width across the line of sight (a 30 cm stem with 10% ovality
// reads from 28.5 to 31.5 cm as the view turns). A walk-by's views, placed in one world frame
// by their poses, see the front of the section from a range of directions, and together with
// the silhouettes (the ends of each view's arc, where its two tangent lines from the camera
// touch) they cover most of its outline. The outline is fitted as a closed curve about the
// section centre; its convex hull's perimeter / pi is the tape's reading (a tape spans the
// hollows between bark ridges). The curve's absolute size carries the depth noise of the raw
// points, so the estimate keeps only its shape: each view's calibrated diameter is scaled by
// the outline's (perimeter / pi) / (its width across that view's line of sight), and the median
// over the views is the tape diameter.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <vector>

#include "forsense3d/measure/status.hpp"

namespace forsense3d {

/// One view of the section, in the world frame of the poses.
struct OutlineView {
  std::vector<Eigen::Vector3f> points_in_world_m;  ///< the view's section arc points
  Eigen::Vector3d camera_in_world_m = Eigen::Vector3d::Zero();
  double diameter_m = 0.0;  ///< the view's chord + LUT diameter
};

struct SectionOutlineParams {
  double width_se_m = 0.003;  ///< smallest standard error taken for a view's diameter
  /// Prior standard deviation of e = (a - b) / (a + b) (ovality / 2), worth one view.
  double prior_eccentricity = 0.1;
  /// An outline more oval than this, or whose reading differs from the views' median diameter
  /// by more than max_correction (a fraction of it), is a failed fit: kFitDisagreement.
  double max_ovality = 0.3;
  double max_correction = 0.1;
  /// Fewer views: kTooFewPoints. The ellipse has five unknowns (centre, mean radius, e); a
  /// tree seen in a few frames only (hidden behind the row in front for most of the walk) is
  /// read from its per-frame median instead.
  int min_views = 6;
  /// Views whose directions span less (a camera held still) add nothing to one view's width:
  /// kTooFewPoints, degrees.
  double min_azimuth_range_deg = 10.0;
  double outlier_sigmas = 3.0;  ///< points farther from the curve are left out (MAD sigma)
  int outline_samples = 360;    ///< points of the outline polygon
  void Check() const;           ///< throws std::invalid_argument naming the bad field
};

struct SectionOutline {
  /// kOk; kTooFewPoints: fewer than min_views views, or their directions span less than
  /// min_azimuth_range_deg, or the fit failed; kFitDisagreement: an implausible outline (more
  /// oval than max_ovality, or its reading beyond max_correction of the views' median).
  MeasureStatus status = MeasureStatus::kNotRun;
  double tape_diameter_m = std::numeric_limits<double>::quiet_NaN();  ///< the estimate
  /// The fitted outline's own perimeter / pi (raw points: informative, noisier).
  double fitted_diameter_m = std::numeric_limits<double>::quiet_NaN();
  /// (largest - smallest width) / mean width of the fitted outline over all directions.
  double ovality = std::numeric_limits<double>::quiet_NaN();
  /// The directions, seen from the section centre, in which the views' cameras stood: the
  /// smallest arc holding them all, degrees.
  double azimuth_range_deg = std::numeric_limits<double>::quiet_NaN();
  int num_views = 0;
  int num_points = 0;  ///< used in the fit
  Eigen::Vector3d centre_in_world_m =
      Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  std::vector<Eigen::Vector3d> outline_in_world_m;  ///< the fitted curve, closed
};

/// Fuses the views of one section (a height of one tree) whose plane is perpendicular to
/// `axis_in_world` (unit, the stem's axis).
SectionOutline FuseSectionOutline(const std::vector<OutlineView>& views,
                                  const Eigen::Vector3d& axis_in_world,
                                  const SectionOutlineParams& params = {});

}  // namespace forsense3d
