// Gravity from the scene, for frames whose recording has none (no IMU stream): ground-plane
// candidates from the whole cloud and the stem's own axis, chosen by their consistency.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "forsense3d/core/plane.hpp"
#include "forsense3d/lifting/lifting.hpp"
#include "forsense3d/measure/gravity.hpp"
#include "forsense3d/measure/ground_plane.hpp"
#include "forsense3d/measure/normals.hpp"
#include "forsense3d/measure/segmentation.hpp"

namespace forsense3d {

struct SceneGravityParams {
  int max_planes = 4;                ///< RANSAC planes found in turn, each on what is left
  double min_plane_fraction = 0.05;  ///< a candidate holds this share of the valid points
  double max_stem_tilt_deg = 15.0;   ///< a stem stands within this angle of its ground's normal
  double min_camera_height_m = 0.1;  ///< the camera stands this high above a ground candidate,
  double max_camera_height_m = 3.0;  ///< and no higher than this
  double max_below_ground_m = 0.05;  ///< the stem's lowest points (2nd percentile) lie at most
                                     ///< this far below a ground candidate
  /// The stem's normals turn about its axis: the smallest eigenvalue of their scatter matrix
  /// (along the axis) at most this share of the middle one (across the view).
  double max_axis_eigen_ratio = 0.6;
  double min_arc_eigen_share = 0.02;  ///< and the middle one at least this share of the total
  /// Its points lie one radius behind their normals from the axis (FitNormalCircle): a radius
  /// in [min_radius_m, max_radius_m], the points within max_circle_rms_fraction of it (RMS).
  double min_radius_m = 0.005;
  double max_radius_m = 1.5;
  double max_circle_rms_fraction = 3.0;
  int iterations = 2;       ///< re-segmentations with the axis found as "up"
  GroundPlaneParams plane;  ///< the RANSAC of each candidate
  void Check() const;
};

/// A plane of the scene tried as the ground.
struct GroundCandidate {
  Plane plane;          ///< normal towards the camera's side
  int num_inliers = 0;  ///< of the subsampled points
  double camera_height_m = 0.0;
  double stem_tilt_deg = -1.0;  ///< angle between the stem's axis and the normal (-1: no stem)
  double stem_lowest_m = 0.0;   ///< the stem's lowest points above it
  bool consistent = false;      ///< camera above it, the stem standing on it, upright
};

/// The stem's axis from its surface normals: a cylinder's normals are all perpendicular to its
/// axis, which is then the eigenvector of the smallest eigenvalue of their scatter matrix
/// sum(n n^T). `found` when the normals turn about it (not a plane) and the points lie one
/// radius behind their normals from one line (a convex cylinder seen from outside, not two
/// planes meeting).
struct NormalAxis {
  bool found = false;
  Eigen::Vector3d axis_in_camera = Eigen::Vector3d::Zero();  ///< unit, sign arbitrary
  int num_normals = 0;
  double eigen_ratio = 0.0;   ///< smallest / middle eigenvalue
  double arc_share = 0.0;     ///< middle eigenvalue / trace
  double radius_m = 0.0;      ///< of the circle the points and normals make across the axis
  double circle_rms_m = 0.0;  ///< the points' distance from that circle (RMS)
};
NormalAxis AxisFromNormals(const OrganisedCloud& cloud,
                           const NormalImage& normals,
                           const PixelMask& region,
                           const SceneGravityParams& params = {});

struct SceneGravityResult {
  GravityEstimate gravity;  ///< kGround, kStemAxis or kAssumed
  bool found_stem = false;  ///< a stem region in the central window whose normals give an axis
  Eigen::Vector3d stem_axis_in_camera = Eigen::Vector3d::Zero();  ///< upwards when found
  NormalAxis stem;
  std::vector<GroundCandidate> candidates;  ///< largest first
  int chosen_candidate = -1;                ///< the ground's index in candidates (kGround)
  std::string detail;                       ///< one line: what decided
};

/// Gravity for a frame without one (camera frame, pointing down):
///  - the stem: the trunk of the central window (SegmentTrunk) grown with the image's y and
///    then x axis taken as up, over a plane below every point; its axis from its normals
///    (AxisFromNormals), and the trunk grown again with that axis as up (params.iterations);
///  - ground candidates: up to max_planes RANSAC planes of the whole cloud, each holding
///    min_plane_fraction of the points, the camera between min_ and max_camera_height_m above;
///  - with a stem, the largest candidate whose normal is within max_stem_tilt_deg of the
///    stem's axis and below the stem's lowest points is the ground (kGround); with none, the
///    stem's axis is (kStemAxis), signed by the image's "down" (the image axis nearest it,
///    +y or +x), the weak prior;
///  - without a stem, the largest candidate within 45 degrees of the image's y axis (kGround),
///    else the image's +y axis (kAssumed): a frame to be found without a trunk anyway.
SceneGravityResult EstimateSceneGravity(const OrganisedCloud& cloud,
                                        const NormalImage& normals,
                                        const SegmentationParams& segmentation = {},
                                        const SceneGravityParams& params = {});

/// A plane with the normal `up` below every valid point of `cloud` (the lowest 1 m above it):
/// the trunk is grown over it where no ground is known.
Plane PlaneBelowEverything(const OrganisedCloud& cloud, const Eigen::Vector3d& up);

}  // namespace forsense3d
