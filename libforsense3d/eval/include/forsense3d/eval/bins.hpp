// The bins the accuracy tables and plots group values by: camera distance, camera tilt.
#pragma once

#include <string>

namespace forsense3d {

/// The bin of a distance ("<1 m", "1-2 m", ..., ">=5 m"; "unknown" for NaN) and of a tilt
/// ("0-5 deg", ..., ">=25 deg"), as the tables and plots group them.
std::string DistanceBin(double distance_m);
std::string TiltBin(double tilt_deg);
/// The bin of a stem's bow seen from the camera: "straight" when its maximum sagitta is under
/// 0.5 cm, else by the sweep azimuth (0 towards the camera, 90 to its right): "towards/away"
/// within 22.5 degrees of the line of sight, "across" within 22.5 degrees of the image
/// plane, "oblique" between; "unknown" when either is NaN.
std::string SweepBin(double max_sagitta_cm, double sweep_azimuth_deg);
/// Bins in reading order: by their lower bound, "<..." first, "unknown" last.
bool BinLess(const std::string& a, const std::string& b);

}  // namespace forsense3d
