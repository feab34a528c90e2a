#include "forsense3d/measure/gravity.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "forsense3d/core/enum_names.hpp"

namespace forsense3d {

constexpr EnumName<GravityOrigin> kGravityOriginNames[] = {
    {GravityOrigin::kGiven, "recording"},
    {GravityOrigin::kGround, "ground"},
    {GravityOrigin::kStemAxis, "stem_axis"},
    {GravityOrigin::kAssumed, "assumed"},
    {GravityOrigin::kNone, "none"},
};
// The names results written before the scene's gravity estimate use.
constexpr EnumName<GravityOrigin> kOlderGravityOriginNames[] = {
    {GravityOrigin::kGiven, "given"},
    {GravityOrigin::kGround, "dominant_plane"},
    {GravityOrigin::kAssumed, "image_axis"},
};

const char* ToString(GravityOrigin origin) { return NameOf(kGravityOriginNames, origin); }

GravityOrigin ParseGravityOrigin(const std::string& name) {
  for (const EnumName<GravityOrigin>& older : kOlderGravityOriginNames)
    if (name == older.name) return older.value;
  return ValueOf(kGravityOriginNames, name, "gravity origin");
}

double CameraTiltDeg(const Eigen::Vector3d& g) {
  const double n = g.norm();
  if (!(n > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  const double c = std::min(1.0, std::max(std::abs(g.x()), std::abs(g.y())) / n);
  return std::acos(c) * 180.0 / M_PI;
}

}  // namespace forsense3d
