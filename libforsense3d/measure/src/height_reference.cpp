#include "forsense3d/measure/height_reference.hpp"

#include <cmath>
#include <stdexcept>

#include "forsense3d/core/enum_names.hpp"

namespace forsense3d {

constexpr EnumName<HeightReference> kHeightReferenceNames[] = {
    {HeightReference::kGround, "ground"},
    {HeightReference::kCamera, "camera"},
};

const char* ToString(HeightReference reference) { return NameOf(kHeightReferenceNames, reference); }

HeightReference ParseHeightReference(const std::string& name) {
  return ValueOf(kHeightReferenceNames, name, "height reference");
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
