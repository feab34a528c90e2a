// Image lines that cross the stem: rows when the stem stands along the image columns, columns
// when the camera was held in portrait. Both stem methods walk the trunk along these lines.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "forsense3d/core/camera.hpp"
#include "forsense3d/lifting/lifting.hpp"

namespace forsense3d {

enum class ScanAxis {
  kRows,     ///< the stem runs along v: each image row crosses it
  kColumns,  ///< the stem runs along u: each image column crosses it
};

/// Rows when gravity projects more onto the image y axis than the x axis, else columns.
ScanAxis ChooseScanAxis(const Eigen::Vector3d& gravity_down_in_camera);

/// Geometry of the scan lines of a w x h image.
struct ScanGrid {
  ScanAxis axis = ScanAxis::kRows;
  int width_px = 0;
  int height_px = 0;

  int num_lines() const { return axis == ScanAxis::kRows ? height_px : width_px; }
  int line_length() const { return axis == ScanAxis::kRows ? width_px : height_px; }
  /// Pixel (u, v) of position s on line `line`.
  void Pixel(int line, int s, int* u, int* v) const {
    if (axis == ScanAxis::kRows) {
      *u = s;
      *v = line;
    } else {
      *u = line;
      *v = s;
    }
  }
  size_t Index(int line, int s) const {
    return axis == ScanAxis::kRows ? static_cast<size_t>(line) * width_px + s
                                   : static_cast<size_t>(s) * width_px + line;
  }
  /// Focal length (pixels) across the scan lines, along the stem.
  double FocalAlongStemPx(const Intrinsics& k) const {
    return axis == ScanAxis::kRows ? k.fy_px : k.fx_px;
  }
  /// Focal length (pixels) along the scan lines, across the stem.
  double FocalAlongLinesPx(const Intrinsics& k) const {
    return axis == ScanAxis::kRows ? k.fx_px : k.fy_px;
  }
  /// The ray (z = 1) through position s of line `line`; both may be fractional (half-pixel
  /// edges, a line between two lines).
  Eigen::Vector3d Ray(const Intrinsics& k, double line, double s) const {
    return axis == ScanAxis::kRows ? PixelRay(k, s, line) : PixelRay(k, line, s);
  }
};

/// Gaps up to this long (dropout holes, speckle; see TrunkRuns) do not split a trunk run.
inline constexpr int kMaxRunGapPx = 8;

/// A run of mask pixels on one scan line, with any bridged gaps: positions [first, last].
struct ScanRun {
  int line = 0;
  int first = 0;
  int last = -1;
  int length() const { return last - first + 1; }
  int centre() const { return (first + last) / 2; }
};

/// The longest run of set pixels of `mask` (row-major w x h) on each line; lines with none are
/// left out. Gaps of at most `max_gap` pixels that are all set in `bridgeable` do not end a
/// run (GrabCut's refinement uses it without; TrunkRuns bridges by depth instead).
std::vector<ScanRun> LongestRuns(const ScanGrid& grid,
                                 const std::vector<uint8_t>& mask,
                                 const std::vector<uint8_t>* bridgeable = nullptr,
                                 int max_gap = 0);

/// The trunk's runs both methods walk: the longest run of `trunk_mask` (row-major, the cloud's
/// size) on each scan line. A gap of up to kMaxRunGapPx pixels does not end a run when each of
/// its pixels has no depth or lies within max(3 cm, 3%) of the depth interpolated between the
/// gap's ends (speckle inside the silhouette that the trunk condition missed).
std::vector<ScanRun> TrunkRuns(const OrganisedCloud& cloud,
                               const std::vector<uint8_t>& trunk_mask,
                               ScanAxis axis);

/// The depth step beyond a run end that makes it an object's edge (a silhouette against the
/// background behind, or an occluder in front): max(5 cm, 3%) of the end's depth z.
inline float EdgeJumpM(float z_m) { return z_m * 0.03f > 0.05f ? z_m * 0.03f : 0.05f; }

/// Depth of the first pixel with depth among the `steps` pixels beyond position `end` of line
/// `line` (outward -1 or +1; pixels without depth are looked past); NaN when there is none
/// before the image border.
float DepthBeyond(
    const OrganisedCloud& cloud, const ScanGrid& grid, int line, int end, int outward, int steps);

/// Where the silhouette lies along line `line`, in pixels, beyond the run end `end` (outward
/// -1 or +1): half a pixel beyond the end pixel; the centre of the next pixel when that one is
/// mixed (not trunk, its depth inside the middle 80% of the jump from the end pixel to the
/// background, a jump of over max(5 cm, 3%)); and the boundary between the next two pixels
/// when both are mixed. A mixed pixel's footprint straddles the silhouette, or its centre hit
/// the stem and it was left out of the run; two in a row are the stem's last pixel and the
/// background's first, and the silhouette lies between their centres. The background is the
/// deeper of the two pixels beyond the next one.
double RunEdgePx(const OrganisedCloud& cloud,
                 const std::vector<uint8_t>& trunk,
                 const ScanGrid& grid,
                 int line,
                 int end,
                 int outward);

}  // namespace forsense3d
