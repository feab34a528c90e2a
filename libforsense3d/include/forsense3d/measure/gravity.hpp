// The gravity direction a frame is measured with.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

#include "forsense3d/lifting/lifting.hpp"
#include "forsense3d/measure/ground_plane.hpp"

namespace forsense3d {

enum class GravityOrigin {
  kGiven,          ///< from the capture (frames.csv or capture.json)
  kDominantPlane,  ///< minus the normal of the cloud's dominant plane
  kImageAxis,      ///< the image +y axis (nothing better known)
  kNone,           ///< none known (the 2D method then takes the image's y axis as up)
};
const char* ToString(GravityOrigin origin);  ///< "given", "dominant_plane", "image_axis", "none"
/// One of those names; throws std::invalid_argument otherwise.
GravityOrigin ParseGravityOrigin(const std::string& name);

/// Angle (degrees) between gravity and the nearest image axis (+/-x, +/-y): 0 for a camera held
/// level in landscape or portrait, the pitch for a pitched camera, the roll for a rolled one;
/// NaN for a zero vector.
double CameraTiltDeg(const Eigen::Vector3d& gravity_down_in_camera);

struct GravityEstimate {
  Eigen::Vector3d down_in_camera = Eigen::Vector3d::UnitY();  ///< unit vector towards the ground
  GravityOrigin origin = GravityOrigin::kImageAxis;
};

/// The capture's gravity when given; else the dominant plane's downward normal when the plane
/// is within 45 degrees of an image axis direction (so a wall is not taken for the ground);
/// else the image +y axis.
GravityEstimate ResolveGravity(const std::optional<Eigen::Vector3d>& given,
                               const OrganisedCloud& cloud,
                               const GroundPlaneParams& plane_params = {});

}  // namespace forsense3d
