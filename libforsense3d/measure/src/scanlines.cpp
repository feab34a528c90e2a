#include "forsense3d/measure/scanlines.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "forsense3d/core/pixel_mask.hpp"

namespace forsense3d {

ScanAxis ChooseScanAxis(const Eigen::Vector3d& g) {
  return std::abs(g.y()) >= std::abs(g.x()) ? ScanAxis::kRows : ScanAxis::kColumns;
}

namespace {

/// The lines and positions along them that hold the mask's pixels ([lo, hi] each; empty when
/// hi < lo), from one row-major pass: scanning a stem's lines across the whole image (column
/// by column in portrait) costs more than the runs.
struct MaskBounds {
  int line_lo = 0, line_hi = -1, s_lo = 0, s_hi = -1;
};
MaskBounds BoundsOf(const ScanGrid& grid, const std::vector<uint8_t>& mask) {
  int u_lo = grid.width_px, u_hi = -1, v_lo = grid.height_px, v_hi = -1;
  for (int v = 0; v < grid.height_px; ++v) {
    const uint8_t* row = &mask[static_cast<size_t>(v) * grid.width_px];
    const uint8_t* end = row + grid.width_px;
    const uint8_t* first = FirstSet(row, end);
    if (first == end) continue;
    const uint8_t* last = end - 1;
    while (!*last) --last;
    u_lo = std::min(u_lo, static_cast<int>(first - row));
    u_hi = std::max(u_hi, static_cast<int>(last - row));
    v_lo = std::min(v_lo, v);
    v_hi = v;
  }
  MaskBounds b;
  if (u_hi < 0) return b;
  if (grid.axis == ScanAxis::kRows)
    b = {v_lo, v_hi, u_lo, u_hi};
  else
    b = {u_lo, u_hi, v_lo, v_hi};
  return b;
}

}  // namespace

std::vector<ScanRun> LongestRuns(const ScanGrid& grid,
                                 const std::vector<uint8_t>& mask,
                                 const std::vector<uint8_t>* bridgeable,
                                 int max_gap) {
  std::vector<ScanRun> runs;
  const int n = grid.line_length();
  const MaskBounds bounds = BoundsOf(grid, mask);
  for (int line = bounds.line_lo; line <= bounds.line_hi; ++line) {
    ScanRun best{line, 0, -1};
    int start = -1, last_on = -1;
    for (int s = bounds.s_lo; s <= n; ++s) {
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

std::vector<ScanRun> TrunkRuns(const OrganisedCloud& cloud,
                               const std::vector<uint8_t>& trunk,
                               ScanAxis axis) {
  const ScanGrid grid{axis, cloud.width_px, cloud.height_px};
  const int n = grid.line_length();
  auto z_at = [&](int line, int s) { return cloud.points_in_camera[grid.Index(line, s)].z(); };
  std::vector<ScanRun> runs;
  const MaskBounds bounds = BoundsOf(grid, trunk);
  for (int line = bounds.line_lo; line <= bounds.line_hi; ++line) {
    ScanRun best{line, 0, -1}, cur{line, 0, -1};
    for (int s = bounds.s_lo; s <= bounds.s_hi; ++s) {
      if (!trunk[grid.Index(line, s)]) continue;
      int e = s;  // the segment [s, e] of trunk pixels
      while (e + 1 < n && trunk[grid.Index(line, e + 1)]) ++e;
      bool joins = false;
      if (cur.length() > 0 && s - cur.last - 1 <= kMaxRunGapPx) {
        // The gap joins the segments when each of its pixels has no depth (a dropout) or lies
        // at the stem's depth, between the depths of the two ends (a speckle the trunk
        // condition missed inside the silhouette): not the background between two objects.
        const float za = z_at(line, cur.last), zb = z_at(line, s);
        // Both ends on one surface: a ramp of mixed pixels between a nearer and a farther
        // object is not bridged.
        joins = std::abs(za - zb) <= 2.0f * std::max(0.03f, 0.03f * std::min(za, zb));
        for (int t = cur.last + 1; t < s && joins; ++t) {
          const float z = z_at(line, t);
          if (!(z == z)) continue;
          const float w = static_cast<float>(t - cur.last) / static_cast<float>(s - cur.last);
          const float expect = za + w * (zb - za);
          joins = std::abs(z - expect) <= std::max(0.03f, 0.03f * expect);
        }
      }
      if (joins) {
        cur.last = e;
      } else {
        if (cur.length() > best.length()) best = cur;
        cur = ScanRun{line, s, e};
      }
      s = e;
    }
    if (cur.length() > best.length()) best = cur;
    if (best.length() > 0) runs.push_back(best);
  }
  return runs;
}

float DepthBeyond(
    const OrganisedCloud& cloud, const ScanGrid& grid, int line, int end, int outward, int steps) {
  for (int step = 1; step <= steps; ++step) {
    const int s = end + outward * step;
    if (s < 0 || s >= grid.line_length()) break;
    const float z = cloud.points_in_camera[grid.Index(line, s)].z();
    if (z == z) return z;
  }
  return std::numeric_limits<float>::quiet_NaN();
}

double RunEdgePx(const OrganisedCloud& cloud,
                 const std::vector<uint8_t>& trunk,
                 const ScanGrid& grid,
                 int line,
                 int end,
                 int outward) {
  const double plain = end + 0.5 * outward;
  const int s1 = end + outward, s2 = s1 + outward;
  if (s1 < 0 || s1 >= grid.line_length() || trunk[grid.Index(line, s1)]) return plain;
  auto z_at = [&](int s) { return cloud.points_in_camera[grid.Index(line, s)].z(); };
  const float z_end = z_at(end), z1 = z_at(s1);
  if (!(z_end == z_end) || !(z1 == z1)) return plain;
  const bool has_s2 = s2 >= 0 && s2 < grid.line_length() && !trunk[grid.Index(line, s2)];
  const float z2 = has_s2 ? z_at(s2) : std::numeric_limits<float>::quiet_NaN();
  // The background: the deeper of the two pixels beyond (the first of them may be mixed too).
  float z = std::numeric_limits<float>::quiet_NaN();
  for (int s = s2; s != s2 + 2 * outward; s += outward)
    if (s >= 0 && s < grid.line_length() && z_at(s) == z_at(s) && !(z_at(s) <= z)) z = z_at(s);
  const float jump = z - z_end;
  if (!(jump > EdgeJumpM(z_end))) return plain;  // no silhouette behind (or no depth)
  auto mixed = [&](float zq) { return zq > z_end + 0.1f * jump && zq < z - 0.1f * jump; };
  if (!mixed(z1)) return plain;
  // Two mixed pixels in a row: the stem's last one (its centre hit the stem, left out of the
  // run) and the background's first (its centre missed): the silhouette lies between them.
  return z2 == z2 && mixed(z2) ? end + 1.5 * outward : end + 1.0 * outward;
}

}  // namespace forsense3d
