#include "forsense3d/walkby/measure_capture.hpp"

#include <oneapi/tbb/parallel_pipeline.h>
#include <oneapi/tbb/task_arena.h>

#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>
#include <utility>

#include "forsense3d/core/enum_names.hpp"
#include "forsense3d/core/robust_stats.hpp"
#include "forsense3d/measure/profile_fusion.hpp"
#include "forsense3d/measure/section_outline.hpp"
#include "forsense3d/results/stem_model.hpp"
#include "frame_rows.hpp"
#include "tracker.hpp"

namespace forsense3d {

constexpr EnumName<MethodSelection> kMethodSelectionNames[] = {
    {MethodSelection::k3d, "3d"},
    {MethodSelection::k2d, "2d"},
    {MethodSelection::kAll, "all"},
};

const char* ToString(MethodSelection methods) { return NameOf(kMethodSelectionNames, methods); }

MethodSelection ParseMethodSelection(const std::string& text) {
  return ValueOf(kMethodSelectionNames, text, "method");
}

namespace {

using namespace detail;

/// One frame's results with every selected method, made by any worker and used in frame
/// order.
struct FrameWork {
  std::optional<Frame3d> single;    ///< the stem in the middle of the view
  std::optional<FrameStems> stems;  ///< all_trees
  std::optional<FrameRow> row_2d;
  std::string unreadable;  ///< why the frame could not be read; empty when it could
  std::string error;       ///< why measuring it failed unexpectedly; empty when it did not
};

FrameWork MeasureOneFrame(const Capture& capture, size_t i, const MeasureOptions& options) {
  FrameWork w;
  const bool run_3d = options.methods != MethodSelection::k2d;
  const bool run_2d = options.methods != MethodSelection::k3d;
  try {
    DepthImage depth = ReadDepthFrame(capture, i);
    if (run_2d) {  // first: a walk-by's 3D measuring takes the frame over
      const std::optional<Eigen::Vector3d> gravity = capture.Gravity(i);
      const Method2dResult m =
          MeasureFrame2d(depth, capture.info.depth, gravity, options.method_2d);
      w.row_2d = RowOf2d(capture.frames[i].name, m, gravity.has_value());
    }
    if (run_3d && options.all_trees)
      w.stems = MeasureStems(capture, i, std::move(depth), options);
    else if (run_3d)
      w.single = Measure3d(capture, i, std::move(depth), options);
  } catch (const CaptureError& e) {
    w = FrameWork{};
    w.unreadable = e.what();
  } catch (const std::exception& e) {
    // Anything else (OpenCV, memory, a stage's check): this frame's error, not the capture's.
    w = FrameWork{};
    w.error = e.what();
    if (w.error.empty()) w.error = "an exception without a message";
  } catch (...) {
    w = FrameWork{};
    w.error = "an exception of unknown type";
  }
  return w;
}
}  // namespace

void MeasureOptions::Check() const {
  frame.Check();
  method_2d.Check();
  bucking.Check();
  survey.Check();
  odometry.Check();
  auto bad = [](const char* what) {
    throw std::invalid_argument(std::string("MeasureOptions: ") + what);
  };
  if (!(iqr_k >= 0.0 && std::isfinite(iqr_k))) bad("iqr_k must be finite and >= 0");
  if (!(fixed_log_length_m > 0.0 && std::isfinite(fixed_log_length_m)))
    bad("fixed_log_length_m must be finite and positive");
  if (!(track_radius_m > 0.0 && std::isfinite(track_radius_m)))
    bad("track_radius_m must be finite and positive");
  if (min_tree_frames < 1) bad("min_tree_frames must be >= 1");
  if (max_trees_per_frame < 1) bad("max_trees_per_frame must be >= 1");
  if (!(stem_correction_gain >= 0.0 && stem_correction_gain <= 1.0))
    bad("stem_correction_gain must be in [0, 1]");
  if (threads < 1) bad("threads must be >= 1");
  if (finish_after_frames < 1) bad("finish_after_frames must be >= 1");
}

namespace {

/// One capture's frames measured and used in frame order: the rows, the trees tracked (with
/// options.all_trees) or the one tree, the finished trees handed on as the walk passes them.
class FramesRun {
 public:
  FramesRun(const Capture& capture,
            const MeasureOptions& options,
            const std::function<void(int, int)>& progress,
            const std::function<void(CaptureMeasurement&)>& rows_out,
            StemAnchor* anchor)
      : capture_(capture),
        options_(options),
        progress_(progress),
        rows_out_(rows_out),
        anchor_(anchor),
        run_3d_(options.methods != MethodSelection::k2d),
        run_2d_(options.methods != MethodSelection::k3d),
        walk_(run_3d_ && options.all_trees),
        first_pose_(FirstPose(capture)),
        up_in_world_(walk_ ? UpInPositionFrame(capture) : Eigen::Vector3d::UnitZ()),
        n_(static_cast<int>(capture.frames.size())) {}

  /// Frames are read and measured by a oneTBB pipeline in an arena of `threads` workers, and
  /// used in frame order (the tracking, the finished trees, the rows handed on), so the results
  /// do not depend on the number of workers. Any exception (a frame's own is its row already;
  /// this is one from handing rows on, or from the tracking) cancels the frames in flight and
  /// reaches the caller once they have stopped.
  CaptureMeasurement Run() {
    const int threads = std::max(1, options_.threads);
    // Only frame numbers travel through the pipeline; each frame's work waits in a slot of ours
    // (at most `tokens` frames are in flight, so frame i's slot i % tokens is its own until it
    // has been used). A cancelled pipeline does not destroy the items in flight: here they are
    // freed with the slots. The frames are used in order, so a slow frame holds those after
    // it: with 4 tokens per worker the workers stood idle 14% of a walk-by, with 16 about 5%
    // (docs/walk-by.md). A slot holds a frame's measurements, not its cloud.
    const int tokens = 16 * threads;
    std::vector<FrameWork> slots(static_cast<size_t>(tokens));
    auto slot = [&](int i) -> FrameWork& { return slots[static_cast<size_t>(i % tokens)]; };
    int next_frame = 0;
    tbb::task_arena arena(threads);
    arena.execute([&] {
      tbb::parallel_pipeline(
          static_cast<size_t>(tokens),
          tbb::make_filter<void,
                           int>(tbb::filter_mode::serial_in_order, [&](tbb::flow_control& fc) {
            if (next_frame >= n_) fc.stop();
            return next_frame++;
          }) & tbb::make_filter<int, int>(tbb::filter_mode::parallel, [&](int i) {
            slot(i) = MeasureOneFrame(capture_, static_cast<size_t>(i), options_);
            return i;
          }) & tbb::make_filter<int, void>(tbb::filter_mode::serial_in_order, [&](int i) {
            FrameWork w = std::move(slot(i));
            slot(i) = FrameWork{};
            Use(i, w);
          }));
    });
    FinishTrees();
    return std::move(out_);
  }

 private:
  /// A frame that could not be read, or whose measuring failed: its rows say why.
  void UseFailed(const FrameInfo& f, const FrameWork& w) {
    const bool error = w.unreadable.empty();
    const std::string& why = error ? w.error : w.unreadable;
    const MeasureStatus status = error ? MeasureStatus::kError : MeasureStatus::kUnreadableFrame;
    if (walk_) {
      FrameRow r = UnreadableRow(f.name, Method::k3d, why, status);
      r.tree_id = "";  // no tree can be told in a frame that cannot be read
      without_tree_.push_back(r);
    } else if (run_3d_) {
      out_.frames.push_back(UnreadableRow(f.name, Method::k3d, why, status));
    }
    if (run_2d_) out_.frames.push_back(UnreadableRow(f.name, Method::k2d, why, status));
    ++(error ? out_.num_errors : out_.num_unreadable);
  }

  /// A measured frame: its stems tracked, or its one stem's rows, profile and plan kept.
  void UseMeasured(int i, const FrameInfo& f, FrameWork& w) {
    if (w.stems)
      TrackStems(std::move(*w.stems),
                 i,
                 up_in_world_,
                 options_,
                 tracks_,
                 without_tree_,
                 anchor_,
                 fork_groups_);
    if (w.single) {
      Frame3d& f3 = *w.single;
      values_3d_.Add(f3.row);
      out_.frames.push_back(f3.row);
      out_.profiles.insert(out_.profiles.end(), f3.profile.begin(), f3.profile.end());
      const std::vector<LogRow> logs = LogRows(f.name, LogPlan::kFrame, f3.plan);
      out_.logs.insert(out_.logs.end(), logs.begin(), logs.end());
      frames_3d_.push_back(std::move(f3));
    }
    if (w.row_2d) {
      values_2d_.Add(*w.row_2d);
      out_.frames.push_back(std::move(*w.row_2d));
    }
  }

  /// Frame i in frame order; in a streamed walk, the trees the walk has passed and the rows of
  /// no tree are handed on.
  void Use(int i, FrameWork& w) {
    const FrameInfo& f = capture_.frames[static_cast<size_t>(i)];
    if (!w.unreadable.empty() || !w.error.empty())
      UseFailed(f, w);
    else
      UseMeasured(i, f, w);
    if (rows_out_ && walk_) {
      FinishPassedTracks(first_pose_,
                         f.world_from_camera,
                         i,
                         options_,
                         up_in_world_,
                         tracks_,
                         next_id_,
                         out_.trees,
                         rows_out_);
      if (!without_tree_.empty()) {
        CaptureMeasurement rows;
        rows.frames = std::move(without_tree_);
        without_tree_.clear();
        rows_out_(rows);
      }
    }
    if (progress_) progress_(i + 1, n_);
  }

  /// The trees: in a walk, the tracks finished in walking order (along the camera's path where
  /// the frames have poses, as trees side by side in two rows are seen at different times;
  /// else as first seen) and the survey; else the one tree. The 2D method's tree.
  void FinishTrees() {
    if (walk_) {
      const CameraPoseInWorld* last_pose = nullptr;
      for (const FrameInfo& fi : capture_.frames)
        if (fi.world_from_camera) last_pose = &*fi.world_from_camera;
      for (size_t k :
           WalkingOrder(tracks_,
                        first_pose_,
                        last_pose ? std::optional<CameraPoseInWorld>(*last_pose) : std::nullopt))
        CloseTrack(tracks_[k], options_, up_in_world_, next_id_, out_.trees, out_, without_tree_);
      out_.frames.insert(out_.frames.end(), without_tree_.begin(), without_tree_.end());
      AddSurvey(capture_, options_, out_);
    } else if (run_3d_) {
      out_.trees.push_back(values_3d_.Tree(options_.rule, options_.rule, options_.iqr_k));
      AddOutlines(frames_3d_, out_.trees.back());
      AddTreeProfileAndPlan(frames_3d_, out_.trees.back(), out_);
    }
    if (run_2d_)
      out_.trees.push_back(
          values_2d_.Tree(options_.rule_2d, options_.rule_2d_straightness, options_.iqr_k));
  }

  const Capture& capture_;
  const MeasureOptions& options_;
  const std::function<void(int, int)>& progress_;
  const std::function<void(CaptureMeasurement&)>& rows_out_;
  StemAnchor* const anchor_;
  const bool run_3d_, run_2d_, walk_;
  const CameraPoseInWorld* const first_pose_;
  const Eigen::Vector3d up_in_world_;  // walk_: the vertical of the trees' positions
  const int n_;
  CaptureMeasurement out_;
  MethodValues values_3d_{Method::k3d};
  MethodValues values_2d_{Method::k2d};
  std::vector<Frame3d> frames_3d_;
  std::vector<Track> tracks_;           // walk_
  std::vector<FrameRow> without_tree_;  // walk_: frames where no stem was placed
  int next_id_ = 1;                     // walk_: the next tree's number
  int fork_groups_ = 0;                 // walk_: fork groups given so far
};

CaptureMeasurement MeasureFrames(const Capture& capture,
                                 const MeasureOptions& options,
                                 const std::function<void(int, int)>& progress,
                                 const std::function<void(CaptureMeasurement&)>& rows_out,
                                 StemAnchor* anchor) {
  CaptureMeasurement out = FramesRun(capture, options, progress, rows_out, anchor).Run();
  out.sensor = capture.info.sensor;
  out.device = capture.info.device;
  return out;
}

}  // namespace

CaptureMeasurement MeasureCapture(const Capture& capture,
                                  const MeasureOptions& options,
                                  const std::function<void(int, int)>& progress,
                                  const std::function<void(CaptureMeasurement&)>& rows_out,
                                  const std::function<void(int, int)>& odometry_progress) {
  options.Check();  // before any worker starts: a bad option is the caller's error
  const bool walk = options.all_trees && options.methods != MethodSelection::k2d;
  if (!walk || !options.estimate_poses || FirstPose(capture) || capture.frames.size() < 2)
    return MeasureFrames(capture, options, progress, rows_out, nullptr);
  // No recorded poses: estimated from the depth frames, and held by the tracked stems.
  const OdometryResult odometry = EstimateCameraPoses(
      capture, options.odometry, std::max(1, options.threads), odometry_progress);
  Capture posed = capture;
  for (size_t i = 0; i < posed.frames.size(); ++i) {
    posed.frames[i].world_from_camera = odometry.world_from_camera[i];
    posed.frames[i].pose_from_odometry = true;
  }
  StemAnchor anchor;
  anchor.gain = options.stem_correction_gain;
  CaptureMeasurement out = MeasureFrames(posed, options, progress, rows_out, &anchor);
  OdometrySummary& s = out.odometry.emplace();
  s.frames = static_cast<int>(capture.frames.size());
  s.icp_steps = odometry.num_icp;
  s.kept_steps = odometry.num_kept;
  s.unreadable = odometry.num_unreadable;
  s.path_length_m = odometry.path_length_m;
  s.mean_icp_rms_m = odometry.mean_icp_rms_m;
  s.world_from_camera = odometry.world_from_camera;
  s.max_stem_correction_m = anchor.max_shift_m;
  if (odometry.num_kept > 0)
    out.warnings.push_back(std::to_string(odometry.num_kept) + " of " + std::to_string(s.frames) +
                           " frames: the camera's motion could not be measured from the depth "
                           "(ICP failed); the previous motion was kept");
  return out;
}

}  // namespace forsense3d
