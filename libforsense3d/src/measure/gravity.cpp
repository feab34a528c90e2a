#include "forsense3d/measure/gravity.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace forsense3d {

const char* ToString(GravityOrigin origin) {
  switch (origin) {
    case GravityOrigin::kGiven:
      return "given";
    case GravityOrigin::kDominantPlane:
      return "dominant_plane";
    case GravityOrigin::kImageAxis:
      return "image_axis";
    case GravityOrigin::kNone:
      return "none";
  }
  return "image_axis";
}

GravityOrigin ParseGravityOrigin(const std::string& name) {
  for (GravityOrigin o : {GravityOrigin::kGiven,
                          GravityOrigin::kDominantPlane,
                          GravityOrigin::kImageAxis,
                          GravityOrigin::kNone})
    if (name == ToString(o)) return o;
  throw std::invalid_argument("unknown gravity origin \"" + name + "\"");
}

double CameraTiltDeg(const Eigen::Vector3d& g) {
  const double n = g.norm();
  if (!(n > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  const double c = std::min(1.0, std::max(std::abs(g.x()), std::abs(g.y())) / n);
  return std::acos(c) * 180.0 / M_PI;
}

GravityEstimate ResolveGravity(const std::optional<Eigen::Vector3d>& given,
                               const OrganisedCloud& cloud,
                               const GroundPlaneParams& params) {
  GravityEstimate g;
  if (given && given->allFinite() && given->norm() > 0.0) {
    g.down_in_camera = given->normalized();
    g.origin = GravityOrigin::kGiven;
    return g;
  }
  if (const auto plane = FitDominantPlane(cloud.points_in_camera, params)) {
    const Eigen::Vector3d down = -plane->normal_up;
    // The ground lies below the camera: along an image axis (portrait or landscape), not
    // ahead of it like a wall.
    const double best_axis = std::max(std::abs(down.x()), std::abs(down.y()));
    if (best_axis > std::cos(45.0 * M_PI / 180.0)) {
      g.down_in_camera = down;
      g.origin = GravityOrigin::kDominantPlane;
      return g;
    }
  }
  return g;
}

}  // namespace forsense3d
