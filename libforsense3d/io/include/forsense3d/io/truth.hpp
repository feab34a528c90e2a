// truth.json: ground truth that synthetic (or reference-measured) captures carry.
#pragma once

#include <array>
#include <limits>
#include <string>
#include <vector>

#include "forsense3d/core/tree_id.hpp"

namespace forsense3d {

/// Reference values of one tree. A value the file does not give is NaN.
/// Diameters are of the cross-section perpendicular to the stem axis at the height measured
/// along the axis from the ground; an elliptical section's value is the mean of two
/// perpendicular caliper readings along its major and minor axes.
struct TreeTruth {
  TreeId tree_id;                ///< the tree's tag (a number or any text)
  double d030_cm = 0.0;          ///< diameter at 0.3 m
  double dbh_cm = 0.0;           ///< diameter at dbh_height_m (1.4 m unless said)
  double d270_cm = 0.0;          ///< diameter at 2.7 m
  double straightness_3d = 0.0;  ///< 1 - MD/DMD over 0.3-2.7 m of the 3D centre line
  double lean_deg = 0.0;         ///< angle of the stem axis from the vertical
  double base_x_m = 0.0;         ///< where the axis meets the ground (scene frame; informative)
  double base_y_m = 0.0;
  double base_z_m = 0.0;
  double dbh_height_m = 1.4;  ///< where dbh_cm is measured (1.3 m for some references)
  /// MD of straightness_3d in cm: the 3D centre line's largest distance from the line joining
  /// its centres at 0.3 and 2.7 m; NaN when not given.
  double max_sagitta_cm = std::numeric_limits<double>::quiet_NaN();
  /// What a girth tape around the bark reads at 0.3 m, dbh_height_m and 2.7 m, as a diameter
  /// (girth / pi: the perimeter of the section's convex hull, which the tape spans); NaN when
  /// not given.
  std::array<double, 3> tape_cm = {std::numeric_limits<double>::quiet_NaN(),
                                   std::numeric_limits<double>::quiet_NaN(),
                                   std::numeric_limits<double>::quiet_NaN()};
  /// The centre of the section at dbh_height_m (scene frame, metres: where a survey places the
  /// tree); NaN when not given.
  std::array<double, 3> dbh_centre_m = {std::numeric_limits<double>::quiet_NaN(),
                                        std::numeric_limits<double>::quiet_NaN(),
                                        std::numeric_limits<double>::quiet_NaN()};
  int row = 0;  ///< the planted row the tree stands in (1, 2, ...); 0 when not given
  /// Stems of one forked tree (parted below breast height, so each is measured as a tree)
  /// share a fork group; 0 when not forked or not given. fork_height_m: where they part, along
  /// the vertical from the ground; NaN when not given.
  int fork_group = 0;
  double fork_height_m = std::numeric_limits<double>::quiet_NaN();
};

/// A planting position of a row where no tree stands (a gap a survey should report).
struct GapTruth {
  int row = 0;
  double x_m = 0.0, y_m = 0.0;  ///< scene frame
};

/// Which trees a frame sees.
struct FrameTruth {
  std::string frame;             ///< frame name (file name without extension)
  std::vector<TreeId> tree_ids;  ///< trees with enough stem pixels in view
  std::vector<int> stem_pixels;  ///< per tree_ids entry, the number of its stem pixels
  /// Per tree_ids entry, the horizontal distance from the camera to the stem axis at 1.4 m;
  /// empty when the file does not give it.
  std::vector<double> distances_m;
  double camera_height_m = std::numeric_limits<double>::quiet_NaN();  ///< camera above the
                                                                      ///< ground; NaN: not given
  /// Per tree_ids entry, seen from this frame's camera (degrees from above: 0 towards the
  /// camera, 90 to its right, 180 away, 270 to its left): where the stem's MD points, and
  /// where its axis leans; NaN for a straight or upright stem; empty when not given.
  std::vector<double> sweep_azimuth_deg;
  std::vector<double> lean_azimuth_deg;
  /// Per tree_ids entry, the lowest and highest height along the stem axis of its pixels in
  /// view (informative: whether the frame can see 0.3-2.7 m); empty when not given.
  std::vector<std::array<double, 2>> stem_span_m;
};

struct CaptureTruth {
  std::vector<TreeTruth> trees;
  std::vector<FrameTruth> frames;
  std::vector<GapTruth> gaps;  ///< empty when the file gives none
  std::string generator;       ///< what produced it (free text)

  const TreeTruth* FindTree(const TreeId& tree_id) const;
};

/// JSON text of truth.json.
std::string TruthToJson(const CaptureTruth& truth);
/// Parses truth.json; tree ids may be numbers or strings. Throws CaptureError (io/capture.hpp)
/// naming `path` and the entry when it is malformed.
CaptureTruth ReadTruth(const std::string& path);

}  // namespace forsense3d
