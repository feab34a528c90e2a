// A plane in the camera frame: the ground the stem stands on.
#pragma once

#include <Eigen/Core>

namespace forsense3d {

/// n . p + offset = 0 with n a unit normal pointing up (away from the ground, against gravity).
struct Plane {
  Eigen::Vector3d normal_up = Eigen::Vector3d::UnitZ();
  double offset_m = 0.0;
  /// Signed height of a point above the plane (Eq. 7 of Xiang et al. 2025).
  double Height(const Eigen::Vector3d& p) const { return normal_up.dot(p) + offset_m; }
};

}  // namespace forsense3d
