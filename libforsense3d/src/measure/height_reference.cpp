#include "forsense3d/measure/height_reference.hpp"

#include <cmath>
#include <stdexcept>

namespace forsense3d {

const char* ToString(HeightReference reference) {
  return reference == HeightReference::kCamera ? "camera" : "ground";
}

HeightReference ParseHeightReference(const std::string& name) {
  if (name == "ground") return HeightReference::kGround;
  if (name == "camera") return HeightReference::kCamera;
  throw std::invalid_argument("unknown height reference \"" + name + "\" (ground or camera)");
}

Eigen::Vector3d OpticalAxisMeetsLine(const Eigen::Vector3d& c, const Eigen::Vector3d& axis) {
  // Closest points of the lines c + t a and s z: minimise |c + t a - s z|^2 over (t, s).
  const Eigen::Vector3d a = axis.normalized(), z = Eigen::Vector3d::UnitZ();
  const double az = a.dot(z), det = 1.0 - az * az;
  if (det < 1e-9) return c;
  const double t = (az * c.dot(z) - c.dot(a)) / det;
  return c + t * a;
}

Plane CameraReferencePlane(const Eigen::Vector3d& p,
                           const Eigen::Vector3d& axis,
                           const Eigen::Vector3d& up,
                           double height_m) {
  Plane plane;
  plane.normal_up = up.normalized();
  const double cos_lean = plane.normal_up.dot(axis.normalized());
  if (!(cos_lean > 1e-6))
    throw std::invalid_argument("CameraReferencePlane: the axis must point up");
  plane.offset_m = height_m * cos_lean - plane.normal_up.dot(p);
  return plane;
}

}  // namespace forsense3d
