// Ground plane by RANSAC, refined by least squares on its inliers (Xiang et al.
// 2025, Eqs. 6-7).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "forsense3d/core/plane.hpp"
#include "forsense3d/measure/status.hpp"

namespace forsense3d {

struct GroundPlaneParams {
  double distance_threshold_m = 0.04;  ///< RANSAC inlier distance
  int max_iterations = 300;
  int max_points = 2000;         ///< RANSAC samples an even subsample of this many points at most
  int max_refine_points = 8000;  ///< and the least-squares plane one of this many at most
  int min_inliers = 80;
  double max_tilt_deg = 35.0;  ///< largest angle between the plane normal and -gravity
  void Check() const;
};

struct GroundPlaneResult {
  MeasureStatus status = MeasureStatus::kNotRun;  ///< kOk or kNoGround
  Plane plane;
  int num_points = 0;  ///< points given to RANSAC (after subsampling)
  int num_inliers = 0;
  double rms_m = 0.0;     ///< inlier distance RMS after the least-squares refinement
  double tilt_deg = 0.0;  ///< angle between the normal and -gravity
};

/// RANSAC (PCL SACSegmentation, deterministic) on an even subsample of at most max_points, then
/// a least-squares plane through the inliers of one of at most max_refine_points, twice. The normal
/// is oriented against `gravity_down`; a plane steeper than max_tilt_deg is not ground.
GroundPlaneResult FitGroundPlane(const std::vector<Eigen::Vector3f>& points_in_camera,
                                 const Eigen::Vector3d& gravity_down,
                                 const GroundPlaneParams& params = {});

/// A plane of the scene (FitScenePlanes).
struct ScenePlane {
  Plane plane;  ///< normal facing the camera (the origin on its positive side)
  int num_inliers = 0;
};

/// Up to `max_planes` planes of any orientation, found in turn (RANSAC and the least-squares
/// refinement, as FitGroundPlane) on the points no earlier plane holds, each holding at least
/// min_inliers and `min_fraction` of the (subsampled) points; largest first.
std::vector<ScenePlane> FitScenePlanes(const std::vector<Eigen::Vector3f>& points_in_camera,
                                       int max_planes,
                                       double min_fraction,
                                       const GroundPlaneParams& params = {});

}  // namespace forsense3d
