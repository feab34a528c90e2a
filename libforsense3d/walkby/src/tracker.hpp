// The walk-by's tracker (private to the walk-by layer): every stem of a frame measured and
// placed, stems tracked along the recording into trees, trees finished as the walk passes
// them, forks, and the survey of the trees.
#pragma once

#include <Eigen/Core>
#include <array>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "forsense3d/walkby/measure_capture.hpp"
#include "frame_rows.hpp"

namespace forsense3d::detail {

/// Which heights a placed stem's breast-height centre counts from: 0 the ground, 1 the camera
/// (no ground in view: the section on the optical axis is taken for breast height, so the
/// centre sits at the camera's height, which may be metres from the ground's breast height).
int HeightReferenceIndex(const Frame3d& stem);

/// A tracked stem: its measurements, and where it stands.
struct Track {
  /// Its breast-height centres, summed per height reference (HeightReferenceIndex).
  std::array<Eigen::Vector3d, 2> sum_by_reference = {Eigen::Vector3d::Zero(),
                                                     Eigen::Vector3d::Zero()};
  std::array<int, 2> n_by_reference = {0, 0};
  int n = 0;
  int last_seen = -1;  ///< the frame it was last placed in
  std::vector<Frame3d> frames;
  /// Fork groups (TreeRow::fork_group) given to it in the frames that saw it forked, with
  /// their counts.
  std::map<int, int> fork_votes;
  void Add(const Eigen::Vector3d& centre, int reference) {
    sum_by_reference[static_cast<size_t>(reference)] += centre;
    ++n_by_reference[static_cast<size_t>(reference)];
    ++n;
  }
  /// The mean of all its centres: where it stands along the ground (the heights differ).
  Eigen::Vector3d Centre() const {
    return (sum_by_reference[0] + sum_by_reference[1]) / std::max(n, 1);
  }
  /// The mean of its centres with one height reference.
  Eigen::Vector3d CentreOf(int reference) const {
    const auto r = static_cast<size_t>(reference);
    return sum_by_reference[r] / std::max(n_by_reference[r], 1);
  }
  /// Where the tree stands: its centres measured from the ground, else those from the camera.
  Eigen::Vector3d Position() const { return CentreOf(n_by_reference[0] > 0 ? 0 : 1); }
  /// A frame whose heights count from the camera, in a track that saw the ground in others:
  /// its diameters are at the camera's height, not the named ones.
  bool HeightsAside(const Frame3d& f) const {
    return n_by_reference[0] > 0 && HeightReferenceIndex(f) == 1;
  }
  int ForkGroup() const {
    int best = 0, votes = 0;
    for (const auto& [group, n_votes] : fork_votes)
      if (n_votes > votes) best = group, votes = n_votes;
    return best;
  }
};

/// The camera's first posed frame in the capture, or null.
const CameraPoseInWorld* FirstPose(const Capture& capture);

/// The tracks' order along the camera's path from `from` to `to` (its first and its last or
/// current pose); the order they were made in (first seen) without poses, or where the camera
/// moved less than a metre.
std::vector<size_t> WalkingOrder(const std::vector<Track>& tracks,
                                 const CameraPoseInWorld* from,
                                 const std::optional<CameraPoseInWorld>& to);

/// The stems of one frame, measured (by any worker): each with a breast-height centre placed
/// in the world (with the frame's pose) or the camera frame; a stem without one (cut by the
/// border, hidden, its orientation unknown) cannot be placed and is left out.
struct FrameStems {
  std::vector<Frame3d> stems;
  std::vector<Eigen::Vector3d> centres;
  std::optional<FrameRow> without_tree;  ///< no stem placed: the frame's row, saying why
};

FrameStems MeasureStems(const Capture& capture,
                        size_t i,
                        DepthImage depth,
                        const MeasureOptions& options);

/// Poses estimated from the depth frames drift; the tracked stems hold them. Each frame's
/// placed stems are shifted by `shift_m` (the drift seen so far), and the offset of the stems
/// it matches to trees seen in three or more frames with the same height reference before,
/// from those trees' centres (their median, per axis; along the ground from all its centres,
/// up from those of the stem's height reference), is added to the shift by `gain`: along the
/// ground and up (a camera whose estimated height drifts sees its stems rise or sink).
struct StemAnchor {
  Eigen::Vector3d shift_m = Eigen::Vector3d::Zero();
  double gain = 0.5;
  double max_shift_m = 0.0;  ///< the largest |shift_m| (OdometrySummary)
};

/// A frame's view moved by `shift_m` in the world (its pose, its outline views).
void ShiftFrame(Frame3d& f, const Eigen::Vector3d& shift_m);

/// Each placed stem of a frame (in frame order) joins the track whose centre is nearest
/// along the ground (across `up_in_world`, the vertical of the centres' frame: a stem's
/// height depends on its height reference; within the radius; one stem per track in a frame)
/// or starts a new one. A stem near a track
/// another stem took in this frame is a second region of that stem and is left out, unless
/// the two are the stems of a fork. The frame's forks vote their tracks into one fork group
/// (the group either track has most votes for, or a new one from `fork_groups`).
void TrackStems(FrameStems&& frame,
                int frame_index,
                const Eigen::Vector3d& up_in_world,
                const MeasureOptions& options,
                std::vector<Track>& tracks,
                std::vector<FrameRow>& without_tree,
                StemAnchor* anchor,
                int& fork_groups);

/// A track seen forked in 2 or more frames and a fifth of them is a forked tree: its fork
/// group and the lower quartile of its frames' fork heights (a view along the parting sees
/// the stems part higher than one across it).
void AddForks(const Track& track, TreeRow& tree);

/// A finished track as tree `id`: its frames' rows, fused profile and plan into `rows`, its
/// tree row onto `trees`. Frames whose heights are aside (Track::HeightsAside) count as seen
/// but give the tree no value; their rows say so.
/// `up_in_world`: the vertical of the trees' positions, for the stem model in the survey's
/// frame (AddTreeProfileAndPlan).
void FinishTrack(Track& track,
                 const TreeId& id,
                 const MeasureOptions& options,
                 const Eigen::Vector3d& up_in_world,
                 std::vector<TreeRow>& trees,
                 CaptureMeasurement& rows);

/// A stem placed in fewer than options.min_tree_frames frames is no tree of the survey (a
/// fragment seen once, a region placed wrongly): its frames' rows go to `without_tree`, with
/// no tree id and saying why. True when it was dropped.
bool DropBriefTrack(Track& track,
                    const MeasureOptions& options,
                    std::vector<FrameRow>& without_tree);

/// Streaming (MeasureCapture's `rows_out`): the tracks not placed in the last
/// `finish_after_frames` frames are finished and their rows handed on, in walking order so far
/// (a track goes only when every track before it has gone).
/// A track closed: too brief, its frames' rows go to `no_tree_rows`; else it is the tree
/// numbered next (its rows into `rows`, its tree row into `trees`).
void CloseTrack(Track& track,
                const MeasureOptions& options,
                const Eigen::Vector3d& up_in_world,
                int& next_id,
                std::vector<TreeRow>& trees,
                CaptureMeasurement& rows,
                std::vector<FrameRow>& no_tree_rows);

void FinishPassedTracks(const CameraPoseInWorld* first_pose,
                        const std::optional<CameraPoseInWorld>& pose_now,
                        int frame_index,
                        const MeasureOptions& options,
                        const Eigen::Vector3d& up_in_world,
                        std::vector<Track>& tracks,
                        int& next_id,
                        std::vector<TreeRow>& trees,
                        const std::function<void(CaptureMeasurement&)>& rows_out);

/// The vertical of the trees' position frame: against the frames' gravity, turned into the
/// world by their poses (the camera frame's where there are none).
Eigen::Vector3d UpInPositionFrame(const Capture& capture);

/// The survey products of measure --all-trees: tags, rows and gaps, the plot's statistics and
/// positions on the Earth.
void AddSurvey(const Capture& capture, const MeasureOptions& options, CaptureMeasurement& out);

}  // namespace forsense3d::detail
