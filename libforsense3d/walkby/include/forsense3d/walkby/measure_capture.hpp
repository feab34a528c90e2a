// Measuring a whole capture: every frame through the point-cloud method, the 2D depth-image
// method or both, then one value per tree and method (results/results.hpp; written and read
// by results/results_io.hpp).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "forsense3d/io/capture.hpp"
#include "forsense3d/measure/aggregate.hpp"
#include "forsense3d/measure/bucking.hpp"
#include "forsense3d/measure/frame.hpp"
#include "forsense3d/measure/method_2d.hpp"
#include "forsense3d/results/results.hpp"
#include "forsense3d/walkby/odometry.hpp"
#include "forsense3d/walkby/survey.hpp"

namespace forsense3d {

/// Which methods `measure` runs.
enum class MethodSelection {
  k3d,   ///< the point-cloud method (Xiang et al. 2025 and its extensions)
  k2d,   ///< the 2D depth-image method (the ForSense paper)
  kAll,  ///< both, side by side
};
const char* ToString(MethodSelection methods);
/// "3d", "2d" or "all"; throws std::invalid_argument naming the choices otherwise.
MethodSelection ParseMethodSelection(const std::string& text);

struct MeasureOptions {
  MethodSelection methods = MethodSelection::k3d;
  FrameParams frame;                             ///< the point-cloud method
  Method2dParams method_2d;                      ///< the 2D method
  AggregateRule rule = AggregateRule::kMedian;   ///< point-cloud diameters, lean, straightness
  AggregateRule rule_2d = AggregateRule::kMean;  ///< 2D diameters (the ForSense paper)
  AggregateRule rule_2d_straightness = AggregateRule::kMinimum;  ///< the ForSense paper
  double iqr_k = 1.5;
  BuckingParams bucking;            ///< log products, kerf and trim for the bucking plans
  double fixed_log_length_m = 2.4;  ///< the fixed-length rule each plan is compared with
  /// Every stem in each frame (MeasureFrameTrees), tracked across frames by its breast-height
  /// centre: in the world frame where the frames have camera poses, else in the camera frame
  /// (a camera held still). Trees are numbered in walking order: along the camera's path
  /// where the frames have poses, else as first seen. Off: the stem in the middle of the view,
  /// as one tree "1".
  bool all_trees = false;
  double track_radius_m = 0.6;  ///< a stem this near a tree's centre is that tree
  /// A stem placed in fewer frames is no tree (its frame rows stay, without a tree id, saying
  /// why).
  int min_tree_frames = 3;
  int max_trees_per_frame = 12;
  /// With all_trees: the survey's rows, gaps and plot statistics (CaptureMeasurement::survey),
  /// the user's tags (ApplyTags: a list in walking order or a CSV of tag and position; empty:
  /// none) and, where given, latitude and longitude.
  SurveyParams survey;
  std::string tags_text;
  std::optional<GeoReference> geo;
  /// Or a GPS track on the recording's clock: the GeoReference fitted to the camera's path
  /// (FitGeoReferenceToGps; ignored where `geo` is given).
  std::vector<GpsFix> gps_track;
  /// With all_trees, where the recording has no camera poses (a D455's): estimate them from
  /// the depth frames (walkby/odometry.hpp; CaptureMeasurement::odometry), the tracked stems
  /// holding the estimate's drift where it moves them (trees' position_frame "odometry").
  bool estimate_poses = true;
  OdometryParams odometry;
  /// Share of the tracked stems' offset from the estimated poses' placing removed each frame.
  double stem_correction_gain = 0.5;
  /// Frames measured at once by this many workers (the results are the same for any number).
  int threads = 1;
  /// Streaming (MeasureCapture's rows_out): a tree not placed in this many frames is finished.
  int finish_after_frames = 150;
  /// Throws std::invalid_argument naming the first bad field (MeasureCapture calls it before
  /// any worker starts).
  void Check() const;
};

/// Measures every frame with the selected methods (a frame that cannot be read is recorded as
/// kUnreadableFrame and skipped); the capture is taken to hold one tree (id "1"). Per method,
/// a frame row each, then one tree row: the IQR rule over the frames whose breast-height
/// result is ok, then the method's rule. The point-cloud method adds each frame's stem profile
/// and optimal bucking plan (profiles, logs), the tree's profile fused over its ok frames (the
/// median diameter at each height) and the tree's plan: that of the ok frame whose
/// straightness is nearest the tree's (the centre lines of different views are not in one
/// frame until frames carry poses). `progress(done, total)` after each frame. With
/// options.all_trees the point-cloud method measures every stem and each tracked stem is a
/// tree (the 2D method still measures the middle one, as tree "1").
///
/// Streaming, for recordings of any length in bounded memory (with options.all_trees):
/// `rows_out`, when given, receives each tree's frame, profile and log rows (and its stem
/// model) as soon as the tree has not been placed for options.finish_after_frames frames, and
/// the frames without a tree as they come; the trees are then numbered in the order they are
/// handed on (walking order along the path so far). The returned measurement holds the tree
/// rows, the survey and the rows not yet handed on.
///
/// With options.all_trees on a recording without camera poses (and options.estimate_poses),
/// the poses are first estimated from the depth frames (EstimateCameraPoses, reporting to
/// `odometry_progress(frames done, total)`), and the tracked stems hold their drift: each
/// frame's stems are shifted by the drift seen so far, and by the part
/// (options.stem_correction_gain) of their median offset (along the ground and up) from the
/// trees they match that is left; stems match trees by their distance along the ground. Where ICP
/// fails, the camera keeps its last motion and the stems alone hold it.
/// CaptureMeasurement::odometry says how the poses were found.
CaptureMeasurement MeasureCapture(const Capture& capture,
                                  const MeasureOptions& options = {},
                                  const std::function<void(int, int)>& progress = {},
                                  const std::function<void(CaptureMeasurement&)>& rows_out = {},
                                  const std::function<void(int, int)>& odometry_progress = {});

/// The options as JSON text: results.json's "parameters" and the results database's.
std::string OptionsToJson(const MeasureOptions& options);

/// results.json of a measurement made with `options` (ResultsJsonText, results/results_io.hpp).
std::string ResultsJson(const std::string& capture_path,
                        const CaptureMeasurement& m,
                        const MeasureOptions& options);

/// The results files of a measurement made with `options` (WriteMeasurementFiles,
/// results/results_io.hpp).
void WriteMeasurement(const std::string& dir,
                      const std::string& capture_path,
                      const CaptureMeasurement& m,
                      const MeasureOptions& options);

}  // namespace forsense3d
