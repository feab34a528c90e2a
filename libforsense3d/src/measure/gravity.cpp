#include "forsense3d/measure/gravity.hpp"

#include <cmath>

namespace forsense3d {

const char* ToString(GravityOrigin origin) {
  switch (origin) {
    case GravityOrigin::kGiven: return "given";
    case GravityOrigin::kDominantPlane: return "dominant_plane";
    case GravityOrigin::kImageAxis: return "image_axis";
  }
  return "image_axis";
}

GravityEstimate ResolveGravity(const std::optional<Eigen::Vector3d>& given,
                               const OrganisedCloud& cloud, const GroundPlaneParams& params) {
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
