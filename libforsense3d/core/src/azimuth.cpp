#include "forsense3d/core/azimuth.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

namespace forsense3d {

double AzimuthSeenFromCamera(const Eigen::Vector3d& v, const Eigen::Vector3d& down_in_camera) {
  const Eigen::Vector3d u = -down_in_camera.normalized();
  const Eigen::Vector3d h = v - v.dot(u) * u;
  const Eigen::Vector3d forward = Eigen::Vector3d::UnitZ() - u.z() * u;
  if (h.norm() < 1e-9 * std::max(v.norm(), 1e-300) || forward.norm() < 1e-9)
    return std::numeric_limits<double>::quiet_NaN();
  const Eigen::Vector3d towards = -forward.normalized();
  const Eigen::Vector3d right = u.cross(towards);  // the camera's right (+x, level)
  const double az = std::atan2(h.dot(right), h.dot(towards)) * 180.0 / M_PI;
  return az < 0.0 ? az + 360.0 : az;
}

}  // namespace forsense3d
