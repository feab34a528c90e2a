// The gravity direction a frame is measured with.
#pragma once

#include <Eigen/Core>
#include <string>

namespace forsense3d {

/// Where a frame's gravity came from (frames.csv's gravity_source).
enum class GravityOrigin {
  kGiven,     ///< "recording": from the capture (an IMU: frames.csv, capture.json, a bag)
  kGround,    ///< "ground": minus the normal of a ground plane found in the scene, consistent
              ///< with the stem standing on it (scene_gravity.hpp)
  kStemAxis,  ///< "stem_axis": along the stem's own axis (no ground consistent with it in view);
              ///< the lean is then not measurable
  kAssumed,   ///< "assumed": the image's +y axis, nothing in the scene says better
  kNone,      ///< "none": none known (the 2D method then takes the image's y axis as up)
};
/// "recording", "ground", "stem_axis", "assumed", "none".
const char* ToString(GravityOrigin origin);
/// One of those names (or the older "given", "dominant_plane", "image_axis"); throws
/// std::invalid_argument otherwise.
GravityOrigin ParseGravityOrigin(const std::string& name);

/// Angle (degrees) between gravity and the nearest image axis (+/-x, +/-y): 0 for a camera held
/// level in landscape or portrait, the pitch for a pitched camera, the roll for a rolled one;
/// NaN for a zero vector.
double CameraTiltDeg(const Eigen::Vector3d& gravity_down_in_camera);

struct GravityEstimate {
  Eigen::Vector3d down_in_camera = Eigen::Vector3d::UnitY();  ///< unit vector towards the ground
  GravityOrigin origin = GravityOrigin::kAssumed;
};

}  // namespace forsense3d
