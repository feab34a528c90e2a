// Accuracy plots from `forsense3d compare` (VTK charts rendered offscreen to PNG): estimate
// against truth per height with the 1:1 line and +/-5% (Xiang et al. 2025, Fig. 8b), error boxes
// per distance and tilt bin for each method (Xiang et al. 2025, Fig. 10), Bland-Altman per height,
// and straightness against its truth. Call EnsureDisplay() (viz/headless.hpp) first.
#pragma once

#include <string>
#include <vector>

#include "forsense3d/eval/compare.hpp"

namespace forsense3d::viz {

struct ComparePlotsParams {
  int width_px = 1000, height_px = 750;
  void Check() const;  ///< throws std::invalid_argument naming the bad field
};

struct PlotInfo {
  std::string path;
  std::string title;
  int num_points = 0;  ///< data points drawn (estimate-truth pairs, or errors in the boxes)
};

struct ComparePlotsResult {
  std::vector<PlotInfo> plots;
  double time_ms = 0.0;
};

/// Writes the plots of the frame-level values into DIR (created if missing), each atomically:
/// scatter_<h>.png, bland_altman_<h>.png, box_<h>_distance.png, box_<h>_tilt.png for h in
/// d030, dbh, d270, and straightness.png. Plots without any data are left out.
ComparePlotsResult WriteComparePlots(const Comparison& comparison,
                                     const std::string& dir,
                                     const ComparePlotsParams& params = {});

}  // namespace forsense3d::viz
