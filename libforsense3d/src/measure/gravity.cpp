#include "forsense3d/measure/gravity.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace forsense3d {

const char* ToString(GravityOrigin origin) {
  switch (origin) {
    case GravityOrigin::kGiven:
      return "recording";
    case GravityOrigin::kGround:
      return "ground";
    case GravityOrigin::kStemAxis:
      return "stem_axis";
    case GravityOrigin::kAssumed:
      return "assumed";
    case GravityOrigin::kNone:
      return "none";
  }
  return "assumed";
}

GravityOrigin ParseGravityOrigin(const std::string& name) {
  for (GravityOrigin o : {GravityOrigin::kGiven,
                          GravityOrigin::kGround,
                          GravityOrigin::kStemAxis,
                          GravityOrigin::kAssumed,
                          GravityOrigin::kNone})
    if (name == ToString(o)) return o;
  // The names results written before the scene's gravity estimate used.
  if (name == "given") return GravityOrigin::kGiven;
  if (name == "dominant_plane") return GravityOrigin::kGround;
  if (name == "image_axis") return GravityOrigin::kAssumed;
  throw std::invalid_argument("unknown gravity origin \"" + name + "\"");
}

double CameraTiltDeg(const Eigen::Vector3d& g) {
  const double n = g.norm();
  if (!(n > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  const double c = std::min(1.0, std::max(std::abs(g.x()), std::abs(g.y())) / n);
  return std::acos(c) * 180.0 / M_PI;
}

}  // namespace forsense3d
