#include "forsense3d/measure/scanlines.hpp"

#include <cmath>

namespace forsense3d {

ScanAxis ChooseScanAxis(const Eigen::Vector3d& g) {
  return std::abs(g.y()) >= std::abs(g.x()) ? ScanAxis::kRows : ScanAxis::kColumns;
}

std::vector<ScanRun> LongestRuns(const ScanGrid& grid, const std::vector<uint8_t>& mask,
                             const std::vector<uint8_t>* bridgeable, int max_gap) {
  std::vector<ScanRun> runs;
  const int n = grid.line_length();
  for (int line = 0; line < grid.num_lines(); ++line) {
    ScanRun best{line, 0, -1};
    int start = -1, last_on = -1;
    for (int s = 0; s <= n; ++s) {
      const bool on = s < n && mask[grid.Index(line, s)] != 0;
      if (on) {
        if (start < 0) start = s;
        last_on = s;
        continue;
      }
      if (start < 0) continue;
      // A short gap of bridgeable pixels followed by more of the run does not end it.
      bool bridged = false;
      if (bridgeable && s < n && s - last_on <= max_gap && (*bridgeable)[grid.Index(line, s)]) {
        int t = s;
        while (t < n && t - last_on <= max_gap && !mask[grid.Index(line, t)] &&
               (*bridgeable)[grid.Index(line, t)])
          ++t;
        bridged = t < n && t - last_on <= max_gap + 1 && mask[grid.Index(line, t)];
        if (bridged) s = t - 1;  // continue at the next run pixel
      }
      if (bridged) continue;
      if (last_on - start + 1 > best.length()) best = ScanRun{line, start, last_on};
      start = -1;
    }
    if (best.length() > 0) runs.push_back(best);
  }
  return runs;
}

std::vector<ScanRun> TrunkRuns(const OrganisedCloud& cloud, const std::vector<uint8_t>& trunk,
                               ScanAxis axis) {
  std::vector<uint8_t> no_depth(cloud.points_in_camera.size());
  for (size_t i = 0; i < no_depth.size(); ++i)
    no_depth[i] = !(cloud.points_in_camera[i].z() == cloud.points_in_camera[i].z());
  return LongestRuns(ScanGrid{axis, cloud.width_px, cloud.height_px}, trunk, &no_depth,
                     kMaxRunGapPx);
}

}  // namespace forsense3d
