// Camera poses from the depth frames alone, for recordings that carry none (a RealSense
// D455's bag): frame-to-frame point-to-plane ICP on the ground, the stems and everything else
// in view, chained from the first readable frame, its tilt held to the frames' gravity
// (docs/walk-by.md, "Poses from the depth frames").
#pragma once
#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "forsense3d/core/camera.hpp"

namespace forsense3d {

struct Capture;

struct OdometryParams {
  int downsample = 2;              ///< ICP on every n-th pixel in u and in v
  double min_depth_m = 0.3;        ///< nearer pixels are left out
  double max_depth_m = 4.0;        ///< farther ones too (stereo error grows as z^2)
  double max_depth_diff_m = 0.07;  ///< correspondences farther apart are dropped
  double points_fraction = 0.15;   ///< share of each pyramid level's pixels used
  /// ICP iterations per pyramid level, the finest first (OpenCV's default: 7, 7, 7, 10).
  std::vector<int> icp_iterations = {7, 7, 7, 10};
  double max_step_translation_m = 0.3;  ///< a step that moves farther has failed
  double max_step_rotation_deg = 10.0;  ///< or turns farther
  /// A direction of the step (a shift, or a turn times the points' range) that the view
  /// constrains less than this (mean squared constraint per point, 0-1; a flat ground gives
  /// ~0 along itself) is taken from the previous motion instead (degenerate ICP).
  double min_constraint = 0.02;
  /// (OpenCV's ICP also refuses a result 0.15 m or 15 degrees from the keyframe.)
  double keyframe_distance_m = 0.12;  ///< a frame this far from the keyframe becomes one
  double keyframe_turn_deg = 5.0;     ///< or one turned this far
  /// Share of the camera's tilt against the frame's gravity removed at each frame (a
  /// complementary filter: the accelerometer's noise is averaged, the ICP's tilt drift held).
  double gravity_gain = 0.05;
  /// The ICP's iterations in OpenCV's own loop (rgbd::ICPOdometry::compute) instead of this
  /// module's, which computes the same steps from the points the loop uses, listed once per
  /// frame, instead of passing over every pixel of the level at each iteration. Kept to check
  /// one against the other (odometry_test, odometry_drift --baseline-opencv-icp-loop).
  bool opencv_icp_loop = false;
  int chunk_frames = 64;  ///< frames a worker chains from identity (results do not depend
                          ///< on the number of workers)
  void Check() const;     ///< throws std::invalid_argument naming the bad field
};

/// How one frame's pose was found.
enum class OdometryStep {
  kFirst,       ///< the first readable frame: the world is its camera frame
  kIcp,         ///< by ICP against the previous readable frame
  kKept,        ///< ICP failed: the previous step's motion was kept (constant velocity)
  kUnreadable,  ///< the frame could not be read: no pose
};
const char* ToString(OdometryStep step);

struct OdometryResult {
  /// Per frame of the capture: the camera in the odometry's world (the first readable frame's
  /// camera frame); null where the frame could not be read.
  std::vector<std::optional<CameraPoseInWorld>> world_from_camera;
  std::vector<OdometryStep> steps;  ///< per frame: how its pose was found
  int num_icp = 0;                  ///< steps measured by ICP
  int num_remapped = 0;         ///< ICP steps with a direction the view left free, from the motion
  int num_kept = 0;             ///< steps where ICP failed and the motion was kept
  int num_unreadable = 0;       ///< frames without a pose
  double path_length_m = 0.0;   ///< the camera's path, summed over the steps
  double mean_icp_rms_m = 0.0;  ///< mean of the ICP steps' point-to-plane residual
};

/// One step: where the camera of `to` stands in the camera frame of `from` (previous_from_
/// current), by ICP started from `guess`; null when ICP fails or moves beyond the limits.
/// `rms_m`, when given, receives the residual of the accepted step.
std::optional<CameraPoseInWorld> EstimateOdometryStep(const DepthImage& from,
                                                      const DepthImage& to,
                                                      const Intrinsics& depth_intrinsics,
                                                      const OdometryParams& params,
                                                      const CameraPoseInWorld& guess = {},
                                                      double* rms_m = nullptr);

/// Every frame's pose by frame-to-keyframe steps, chained, `threads` workers each chaining runs of
/// params.chunk_frames frames. `progress(frames done, total)` after each run (from the
/// workers, one call at a time).
OdometryResult EstimateCameraPoses(const Capture& capture,
                                   const OdometryParams& params,
                                   int threads = 1,
                                   const std::function<void(int, int)>& progress = {});

/// The drift of `estimated` against `truth` (both per frame; frames without either are left
/// out), after placing the estimate's first frame on the truth's: the camera's position error
/// at the last frame, and the largest, over the path length; and the relative error over
/// stretches of `segment_m` of path (TUM's relative pose error, in translation): for each
/// frame, the error of the camera's motion to the frame segment_m farther along, as a share
/// of segment_m, its median over the frames.
struct OdometryDrift {
  double path_length_m = 0.0;          ///< the truth's path
  double end_error_m = 0.0;            ///< at the last frame with both
  double max_error_m = 0.0;            ///< at any frame
  double end_heading_error_deg = 0.0;  ///< the camera's turn about the vertical at the end
  double segment_m = 0.0;
  double segment_error_percent = 0.0;  ///< median relative error over segment_m stretches
  int num_segments = 0;
  double end_error_percent() const {
    return path_length_m > 0 ? 100.0 * end_error_m / path_length_m : 0.0;
  }
};
OdometryDrift MeasureOdometryDrift(const std::vector<std::optional<CameraPoseInWorld>>& estimated,
                                   const std::vector<std::optional<CameraPoseInWorld>>& truth,
                                   const Eigen::Vector3d& up_in_truth = Eigen::Vector3d::UnitZ(),
                                   double segment_m = 5.0);

}  // namespace forsense3d
