// The bins the accuracy tables and plots group values by: camera distance, camera tilt.
#pragma once

#include <string>

namespace forsense3d {

/// The bin of a distance ("<1 m", "1-2 m", ..., ">=5 m"; "unknown" for NaN) and of a tilt
/// ("0-5 deg", ..., ">=25 deg"), as the tables and plots group them.
std::string DistanceBin(double distance_m);
std::string TiltBin(double tilt_deg);
/// Bins in reading order: by their lower bound, "<..." first, "unknown" last.
bool BinLess(const std::string& a, const std::string& b);

}  // namespace forsense3d
