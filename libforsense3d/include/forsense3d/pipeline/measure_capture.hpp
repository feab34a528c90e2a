// Measuring a whole capture: every frame through the point-cloud method, the 2D depth-image
// method or both, then one value per tree and method, and the frames.csv / trees.csv /
// results.json outputs of `forsense3d measure`.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "forsense3d/io/capture.hpp"
#include "forsense3d/measure/aggregate.hpp"
#include "forsense3d/measure/frame.hpp"
#include "forsense3d/measure/method_2d.hpp"

namespace forsense3d {

/// Which methods `measure` runs.
enum class MethodSelection {
  k3d,   ///< the point-cloud method (seed 001 and its extensions)
  k2d,   ///< the 2D depth-image method (seed 000)
  kAll,  ///< both, side by side
};
const char* ToString(MethodSelection methods);
/// "3d", "2d" or "all"; throws std::invalid_argument naming the choices otherwise.
MethodSelection ParseMethodSelection(const std::string& text);

struct MeasureOptions {
  MethodSelection methods = MethodSelection::k3d;
  FrameParams frame;                                             ///< the point-cloud method
  Method2dParams method_2d;                                      ///< the 2D method
  AggregateRule rule = AggregateRule::kMedian;                   ///< point-cloud diameters and lean
  AggregateRule rule_2d = AggregateRule::kMean;                  ///< 2D diameters (seed 000)
  AggregateRule rule_2d_straightness = AggregateRule::kMinimum;  ///< seed 000
  double iqr_k = 1.5;
};

/// One row of frames.csv: one frame, tree and method. Diameters are NaN unless that height's
/// status is ok.
struct FrameRow {
  std::string frame;
  int tree_id = 1;
  std::string method = "3d";
  std::string status;  ///< MeasureStatus name, or "unreadable_frame"
  std::string detail;  ///< why, when not ok
  double d030_cm = 0, dbh_cm = 0, d270_cm = 0;
  std::string d030_status, dbh_status, d270_status;
  double straightness = 0;          ///< 1 - MD/DMD over 0.3-2.7 m; NaN when not measured
  std::string straightness_status;  ///< empty when the method does not measure it
  double dbh_circle_fit_cm = 0, circle_rms_cm = 0, arc_coverage_deg = 0;
  double dbh_d_tilde_cm = 0, dbh_p_tilde_cm = 0, dbh_width_px = 0;
  double distance_m = 0;                  ///< 3d: camera to the stem axis; 2d: depth at the centre
  double lean_deg = 0;                    ///< stem axis from the vertical (3d only)
  int section_rows_px[3] = {-1, -1, -1};  ///< 2d: the upright rows taken as 0.3/1.4/2.7 m
  std::string gravity;                    ///< GravityOrigin name
  int trunk_pixels = 0, ground_pixels = 0;  ///< sizes of the trunk and ground masks
  int trunk_seed_u = -1, trunk_seed_v = -1, ground_seed_u = -1, ground_seed_v = -1;
  double time_ms = 0;
};

/// One row of trees.csv: one tree and method.
struct TreeRow {
  int tree_id = 1;
  std::string method = "3d";
  int n_frames = 0;     ///< frames that show the tree
  int n_frames_ok = 0;  ///< of those, with an ok breast-height result
  Aggregate d030, dbh, d270, lean;
  Aggregate straightness;                        ///< value NaN when the method does not measure it
  std::string diameter_rule, straightness_rule;  ///< "median", "mean", "minimum"
  std::string quality;  ///< "good" (>= 3 ok frames), "few_frames", "no_ok_frames"
};

struct CaptureMeasurement {
  std::vector<FrameRow> frames;
  std::vector<TreeRow> trees;
  int num_unreadable = 0;
};

/// Measures every frame with the selected methods (a frame that cannot be read is recorded as
/// "unreadable_frame" and skipped); the capture is taken to hold one tree (id 1). Per method,
/// a frame row each, then one tree row: the IQR rule over the frames whose breast-height
/// result is ok, then the method's rule. `progress(done, total)` after each frame.
CaptureMeasurement MeasureCapture(const Capture& capture,
                                  const MeasureOptions& options = {},
                                  const std::function<void(int, int)>& progress = {});

/// Writes DIR/frames.csv, DIR/trees.csv and DIR/results.json (with the parameters), each
/// atomically. Throws std::runtime_error naming the file on failure.
void WriteMeasurement(const std::string& dir,
                      const std::string& capture_path,
                      const CaptureMeasurement& m,
                      const MeasureOptions& options);

/// The parameters as JSON text (for results.json and reproducibility).
std::string OptionsToJson(const MeasureOptions& options);

}  // namespace forsense3d
