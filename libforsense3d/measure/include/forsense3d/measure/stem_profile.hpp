// The stem profile of one frame: chord sections every few centimetres along the axis, from
// 0.3 m up to where the frame stops seeing the stem whole, each with its diameter and its
// centre in 3D (the depth towards the camera from the chord geometry). The first step of
// straightness in 3D, which the ForSense paper ("Measuring tree stem diameters and
// straightness with depth-image computer vision") names as its next step.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "forsense3d/measure/chord.hpp"
#include "forsense3d/measure/section_arc.hpp"
#include "forsense3d/measure/status.hpp"

namespace forsense3d {

struct StemProfileParams {
  double start_m = 0.3;        ///< the lowest section, along the axis from the ground
  double step_m = 0.05;        ///< between sections
  double max_height_m = 30.0;  ///< never above this
  SectionArcParams arc;        ///< the band and edge window of each section
  /// The centres' standard errors come from their scatter about a local quadratic over this
  /// half window (at least 6 ok sections in it; else the error is NaN).
  double error_half_window_m = 0.25;
  ChordModel model = ChordModel::kRayExact;
  std::string lut_cache_dir;  ///< where the chord LUTs are kept (SectionParams::lut_cache_dir)
  void Check() const;         ///< throws std::invalid_argument naming the bad field
};

/// One section of the profile. Values are NaN unless the status is ok.
struct ProfileSection {
  double height_m = 0.0;
  MeasureStatus status = MeasureStatus::kNotRun;
  double diameter_m = std::numeric_limits<double>::quiet_NaN();  ///< chord + LUT
  /// The section's centre: the chord solution's, on the arc's centre bearing at the chord's
  /// centre distance. Its component along the line of sight comes from the arc points' depths
  /// through the chord geometry (Eqs. 19-23), which every arc point informs; the circle fit's
  /// centre rests on a partial arc and is noisier along the line of sight.
  Eigen::Vector3d centre_in_camera =
      Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  /// The same in the stem frame (x across the view, y along the axis, z away from the camera).
  Eigen::Vector3d centre_in_stem =
      Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  /// Standard error of the centre across the view (stem x) and along the line of sight
  /// (stem z): the RMS scatter of the ok centres within params.error_half_window_m about their
  /// local quadratic, scaled for the fit's three degrees of freedom. It measures the noise of
  /// one section's centre, not a bias common to its neighbours.
  double centre_se_across_m = std::numeric_limits<double>::quiet_NaN();
  double centre_se_towards_m = std::numeric_limits<double>::quiet_NaN();
  int num_scanlines = 0;  ///< band lines measured
};

struct StemProfile {
  std::vector<ProfileSection> sections;  ///< from start_m upwards, every step_m, up to the top
                                         ///< of the trunk mask
  /// The highest ok section: the frame sees the stem whole up to here (sections above are cut
  /// by the image edge or out of view); NaN when none is ok. Values above it are not the
  /// frame's to give.
  double top_height_m = std::numeric_limits<double>::quiet_NaN();
  int num_ok = 0;
};

/// Sections from params.start_m up in steps of params.step_m (ChordCentreOfArc at each), to
/// the top of the trunk mask; a section without a trustworthy arc keeps its status and no
/// values.
StemProfile MeasureStemProfile(const SectionInput& in, const StemProfileParams& params = {});

}  // namespace forsense3d
