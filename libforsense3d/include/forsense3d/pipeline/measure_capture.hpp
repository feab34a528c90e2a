// Measuring a whole capture: every frame through the point-cloud method, then one value per
// tree, and the frames.csv / trees.csv / results.json outputs of `forsense3d measure`.
#pragma once

#include "forsense3d/io/capture.hpp"
#include "forsense3d/measure/aggregate.hpp"
#include "forsense3d/measure/frame.hpp"

#include <functional>
#include <string>
#include <vector>

namespace forsense3d {

struct MeasureOptions {
  FrameParams frame;
  AggregateRule rule = AggregateRule::kMedian;
  double iqr_k = 1.5;
};

/// One row of frames.csv: one frame, tree and method. Diameters are NaN unless that height's
/// status is ok.
struct FrameRow {
  std::string frame;
  int tree_id = 1;
  std::string method = "3d";
  std::string status;              ///< MeasureStatus name, or "unreadable_frame"
  std::string detail;              ///< why, when not ok
  double d030_cm = 0, dbh_cm = 0, d270_cm = 0;
  std::string d030_status, dbh_status, d270_status;
  double dbh_circle_fit_cm = 0, circle_rms_cm = 0, arc_coverage_deg = 0;
  double dbh_d_tilde_cm = 0, dbh_p_tilde_cm = 0, dbh_width_px = 0;
  double distance_m = 0, lean_deg = 0;  ///< camera to the stem axis; axis from vertical
  std::string gravity;             ///< GravityOrigin name
  int trunk_pixels = 0, ground_pixels = 0;  ///< sizes of the trunk and ground masks
  int trunk_seed_u = -1, trunk_seed_v = -1, ground_seed_u = -1, ground_seed_v = -1;
  double time_ms = 0;
};

/// One row of trees.csv: one tree and method.
struct TreeRow {
  int tree_id = 1;
  std::string method = "3d";
  int n_frames = 0;                ///< frames that show the tree
  int n_frames_ok = 0;             ///< of those, with an ok breast-height result
  Aggregate d030, dbh, d270, lean;
  double straightness_2d = 0, straightness_3d = 0;  ///< NaN until measured
  std::string quality;             ///< "good" (>= 3 ok frames), "few_frames", "no_ok_frames"
};

struct CaptureMeasurement {
  std::vector<FrameRow> frames;
  std::vector<TreeRow> trees;
  int num_unreadable = 0;
};

/// Measures every frame (a frame that cannot be read is recorded as "unreadable_frame" and
/// skipped); the capture is taken to hold one tree (id 1), aggregated with `options.rule`
/// after the IQR rule over the ok frames. `progress(done, total)` after each frame.
CaptureMeasurement MeasureCapture(const Capture& capture, const MeasureOptions& options = {},
                                  const std::function<void(int, int)>& progress = {});

/// Writes DIR/frames.csv, DIR/trees.csv and DIR/results.json (with the parameters), each
/// atomically. Throws std::runtime_error naming the file on failure.
void WriteMeasurement(const std::string& dir, const std::string& capture_path,
                      const CaptureMeasurement& m, const MeasureOptions& options);

/// The parameters as JSON text (for results.json and reproducibility).
std::string OptionsToJson(const MeasureOptions& options);

}  // namespace forsense3d
