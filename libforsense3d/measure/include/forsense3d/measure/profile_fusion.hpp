// Stem profiles of several views of one stem fused in one world frame, where the frames carry
// camera poses (odometry, SLAM or a synthetic scene): each view's section centre is sharp
// across its line of sight and loose along it, so views from different sides give together a
// centre line no single view gives.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <vector>

#include "forsense3d/core/camera.hpp"
#include "forsense3d/measure/stem_profile.hpp"

namespace forsense3d {

/// One view: its profile, the stem frame it was measured in and the camera's pose.
struct ProfileView {
  const StemProfile* profile = nullptr;
  Eigen::Matrix3d stem_from_camera = Eigen::Matrix3d::Identity();
  CameraPoseInWorld world_from_camera;
};

struct ProfileFusionParams {
  /// A section's standard error is never taken below this (a view's scatter can be tiny by
  /// chance), metres.
  double min_centre_se_m = 0.001;
  /// The standard error used where a section has none (too few neighbours), metres.
  double default_centre_se_m = 0.01;
  /// The standard error given to a centre along its view's axis: the views' heights agree to
  /// about this (each from its own ground plane and axis), metres.
  double axial_se_m = 0.02;
  void Check() const;  ///< throws std::invalid_argument naming the bad field
};

struct FusedSection {
  double height_m = 0.0;
  int num_views = 0;  ///< views with an ok section at this height
  double diameter_m = std::numeric_limits<double>::quiet_NaN();  ///< median of the views'
  Eigen::Vector3d centre_in_world =
      Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  /// The fused centre's standard error: the square root of the largest eigenvalue of its
  /// horizontal covariance (the loosest direction).
  double centre_se_m = std::numeric_limits<double>::quiet_NaN();
};

struct FusedProfile {
  std::vector<FusedSection> sections;  ///< every height any view has, ascending
  /// The sections as a StemProfile (centres in the world frame in place of the stem frame),
  /// for MeasureStemForm and BuildStemTaper.
  StemProfile AsStemProfile() const;
};

/// At each height, the views' centres in the world frame combined by their information
/// (inverse covariance: each view's across and towards standard errors about its own line of
/// sight, and ProfileFusionParams::axial_se_m along its axis), and the median diameter.
FusedProfile FuseProfiles(const std::vector<ProfileView>& views,
                          const ProfileFusionParams& params = {});

}  // namespace forsense3d
