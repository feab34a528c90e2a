#include "forsense3d/eval/bins.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace forsense3d {

std::string DistanceBin(double d) {
  if (!std::isfinite(d)) return "unknown";
  if (d < 1.0) return "<1 m";
  if (d >= 5.0) return ">=5 m";
  const int lo = static_cast<int>(std::floor(d));
  return std::to_string(lo) + "-" + std::to_string(lo + 1) + " m";
}

std::string TiltBin(double t) {
  if (!std::isfinite(t)) return "unknown";
  if (t >= 25.0) return ">=25 deg";
  const int lo = 5 * static_cast<int>(std::floor(t / 5.0));
  return std::to_string(lo) + "-" + std::to_string(lo + 5) + " deg";
}

std::string SweepBin(double sagitta_cm, double azimuth_deg) {
  if (!std::isfinite(sagitta_cm)) return "unknown";
  if (sagitta_cm < 0.5) return "straight";
  if (!std::isfinite(azimuth_deg)) return "unknown";
  const double a = std::fmod(std::fmod(azimuth_deg, 180.0) + 180.0, 180.0);  // [0, 180)
  const double off_sight = std::min(a, 180.0 - a);                           // [0, 90]
  if (off_sight <= 22.5) return "towards/away";
  if (off_sight >= 67.5) return "across";
  return "oblique";
}

bool BinLess(const std::string& a, const std::string& b) {
  auto key = [](const std::string& s) {
    if (s == "all") return -2.0;
    if (s == "unknown") return 1e9;
    if (s.rfind("<", 0) == 0) return -1.0;
    if (s.rfind(">=", 0) == 0) return 1e8;
    return std::atof(s.c_str());
  };
  const double ka = key(a), kb = key(b);
  return ka != kb ? ka < kb : a < b;
}

}  // namespace forsense3d
