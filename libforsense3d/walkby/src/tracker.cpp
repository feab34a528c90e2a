#include "tracker.hpp"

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

namespace forsense3d::detail {

int HeightReferenceIndex(const Frame3d& stem) {
  return stem.row.height_reference == HeightReference::kCamera ? 1 : 0;
}

const CameraPoseInWorld* FirstPose(const Capture& capture) {
  for (const FrameInfo& f : capture.frames)
    if (f.world_from_camera) return &*f.world_from_camera;
  return nullptr;
}

std::vector<size_t> WalkingOrder(const std::vector<Track>& tracks,
                                 const CameraPoseInWorld* from,
                                 const std::optional<CameraPoseInWorld>& to) {
  std::vector<size_t> order(tracks.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = k;
  if (!from || !to) return order;
  for (const Track& t : tracks)
    if (!t.frames.front().world_from_camera) return order;
  const Eigen::Vector3d along = to->position_m - from->position_m;
  if (along.norm() < 1.0) return order;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return tracks[a].Centre().dot(along) < tracks[b].Centre().dot(along);
  });
  return order;
}

FrameStems MeasureStems(const Capture& capture,
                        size_t i,
                        DepthImage depth,
                        const MeasureOptions& options) {
  std::string problem;
  const RgbImage colour = ColourFor(capture, i, options, &problem);
  const LiftedFrame lifted =
      LiftFrameFor(std::move(depth), capture.info.depth, options.frame, capture.info.rgb);
  const std::vector<FrameMeasurement> stems = MeasureFrameTrees(lifted,
                                                                capture.Gravity(i),
                                                                options.frame,
                                                                options.max_trees_per_frame,
                                                                capture.info.rgb,
                                                                colour.empty() ? nullptr : &colour);
  const std::optional<CameraPoseInWorld>& pose = capture.frames[i].world_from_camera;
  FrameStems out;
  for (const FrameMeasurement& m : stems) {
    const Eigen::Vector3d c = m.breast_height().centre_in_camera;
    if (!(c.z() > 0.0) || !c.allFinite()) continue;
    out.centres.push_back(pose ? Eigen::Vector3d(pose->rotation * c + pose->position_m) : c);
    out.stems.push_back(FromMeasurement(capture, i, m, problem, options));
  }
  // A frame without a tree is recorded as such: its row (no tree id) says why.
  if (out.stems.empty()) {
    FrameRow r = RowOf3d(capture.frames[i].name, stems.front());
    r.tree_id = "";
    if (r.status == MeasureStatus::kOk) r.status = MeasureStatus::kNoTrunk;
    if (r.detail.empty()) r.detail = "no stem could be placed in this frame";
    out.without_tree = r;
  }
  return out;
}

void ShiftFrame(Frame3d& f, const Eigen::Vector3d& shift_m) {
  if (f.world_from_camera) f.world_from_camera->position_m += shift_m;
  for (OutlineView& v : f.outline_views) {
    v.camera_in_world_m += shift_m;
    for (Eigen::Vector3f& p : v.points_in_world_m) p += shift_m.cast<float>();
  }
}

void TrackStems(FrameStems&& frame,
                int frame_index,
                const Eigen::Vector3d& up_in_world,
                const MeasureOptions& options,
                std::vector<Track>& tracks,
                std::vector<FrameRow>& without_tree,
                StemAnchor* anchor,
                int& fork_groups) {
  const Eigen::Vector3d& up = up_in_world;
  auto along_ground = [&](const Eigen::Vector3d& v) -> Eigen::Vector3d {
    return v - up * up.dot(v);
  };
  std::vector<bool> taken(tracks.size(), false);
  std::vector<int> taken_by_fork(tracks.size(), 0);  // the fork id of the stem that took it
  std::map<int, std::vector<size_t>> forks;          // fork id -> its stems' tracks
  std::vector<double> offsets[3];  // anchor: matched stems' offsets from their trees
  for (size_t s = 0; s < frame.stems.size(); ++s) {
    if (anchor) {
      frame.centres[s] += anchor->shift_m;
      ShiftFrame(frame.stems[s], anchor->shift_m);
    }
    const Eigen::Vector3d& p = frame.centres[s];
    const int reference = HeightReferenceIndex(frame.stems[s]);
    size_t best = tracks.size();
    double best_d = options.track_radius_m;
    bool near_taken = false;  // a second region of a stem already placed in this frame
    const int fork_id = frame.stems[s].fork_id;
    for (size_t k = 0; k < tracks.size(); ++k) {
      const double d = along_ground(tracks[k].Centre() - p).norm();
      if (d >= options.track_radius_m) continue;
      if (taken[k])
        near_taken = near_taken || fork_id == 0 || taken_by_fork[k] != fork_id;
      else if (d < best_d)
        best_d = d, best = k;
    }
    if (best == tracks.size() && near_taken) continue;
    if (best == tracks.size()) {
      tracks.emplace_back();
      taken.push_back(false);
      taken_by_fork.push_back(0);
    }
    Track& track = tracks[best];
    taken[best] = true;
    taken_by_fork[best] = fork_id;
    if (fork_id != 0) forks[fork_id].push_back(best);
    if (anchor && track.n_by_reference[static_cast<size_t>(reference)] >= 3) {
      // Along the ground from all the tree's centres, up from those of the same reference.
      const Eigen::Vector3d off_ground = along_ground(track.Centre() - p);
      const Eigen::Vector3d off_up = up * up.dot(track.CentreOf(reference) - p);
      const Eigen::Vector3d off = off_ground + off_up;
      for (int c = 0; c < 3; ++c) offsets[c].push_back(off[c]);
    }
    track.Add(p, reference);
    track.last_seen = frame_index;
    track.frames.push_back(std::move(frame.stems[s]));
  }
  for (const auto& [id, members] : forks) {
    int group = 0, votes = 0;
    for (size_t k : members) {
      const int g = tracks[k].ForkGroup();
      if (g != 0 && tracks[k].fork_votes[g] > votes) group = g, votes = tracks[k].fork_votes[g];
    }
    if (group == 0) group = ++fork_groups;
    for (size_t k : members) ++tracks[k].fork_votes[group];
  }
  if (anchor && !offsets[0].empty()) {
    for (int c = 0; c < 3; ++c) anchor->shift_m[c] += anchor->gain * MedianOfFinite(offsets[c]);
    anchor->max_shift_m = std::max(anchor->max_shift_m, anchor->shift_m.norm());
  }
  if (frame.without_tree) without_tree.push_back(*frame.without_tree);
}

void AddForks(const Track& track, TreeRow& tree) {
  std::vector<double> heights;
  for (const Frame3d& f : track.frames)
    if (std::isfinite(f.row.fork_height_m)) heights.push_back(f.row.fork_height_m);
  const int seen = static_cast<int>(heights.size());
  if (seen < 2 || 5 * seen < static_cast<int>(track.frames.size())) return;
  tree.forked = true;
  tree.fork_group = track.ForkGroup();
  std::sort(heights.begin(), heights.end());
  tree.fork_height_m = QuantileOfSorted(heights, 0.25);
}

void FinishTrack(Track& track,
                 const TreeId& id,
                 const MeasureOptions& options,
                 const Eigen::Vector3d& up_in_world,
                 std::vector<TreeRow>& trees,
                 CaptureMeasurement& rows) {
  MethodValues values{Method::k3d};
  for (Frame3d& f3 : track.frames) {
    f3.row.tree_id = id;
    for (ProfileRow& r : f3.profile) r.tree_id = id;
    if (track.HeightsAside(f3)) {
      f3.row.detail = std::string(
                          "no ground in view: its heights count from the camera, while other "
                          "frames of this tree saw the ground; not used for the tree") +
                      (f3.row.detail.empty() ? "" : "; " + f3.row.detail);
      values.AddSeen();
    } else {
      values.Add(f3.row);
    }
    rows.frames.push_back(f3.row);
    rows.profiles.insert(rows.profiles.end(), f3.profile.begin(), f3.profile.end());
    for (LogRow r : LogRows(f3.row.frame, LogPlan::kFrame, f3.plan)) {
      r.tree_id = id;
      rows.logs.push_back(r);
    }
  }
  TreeRow tree = values.Tree(options.rule, options.rule, options.iqr_k);
  tree.tree_id = id;
  const Eigen::Vector3d at = track.Position();
  tree.position_m = {at.x(), at.y(), at.z()};
  tree.position_frame = !track.frames.front().world_from_camera   ? PositionFrame::kCamera
                        : track.frames.front().pose_from_odometry ? PositionFrame::kOdometry
                                                                  : PositionFrame::kWorld;
  // The tree's outlines, forks, profile and plan from the frames its heights are those of.
  std::vector<Frame3d> used;
  used.reserve(track.frames.size());
  for (Frame3d& f3 : track.frames)
    if (!track.HeightsAside(f3)) used.push_back(std::move(f3));
  track.frames = std::move(used);
  AddOutlines(track.frames, tree);
  AddForks(track, tree);
  AddTreeProfileAndPlan(track.frames, tree, rows, &up_in_world);
  trees.push_back(tree);
}

bool DropBriefTrack(Track& track,
                    const MeasureOptions& options,
                    std::vector<FrameRow>& without_tree) {
  if (track.n >= options.min_tree_frames) return false;
  for (const Frame3d& f : track.frames) {
    FrameRow r = f.row;
    r.tree_id = "";
    r.detail = "a stem placed in " + std::to_string(track.n) + " frame" +
               (track.n == 1 ? "" : "s") + " only: not counted as a tree" +
               (r.detail.empty() ? "" : "; " + r.detail);
    without_tree.push_back(r);
  }
  return true;
}

void CloseTrack(Track& track,
                const MeasureOptions& options,
                const Eigen::Vector3d& up_in_world,
                int& next_id,
                std::vector<TreeRow>& trees,
                CaptureMeasurement& rows,
                std::vector<FrameRow>& no_tree_rows) {
  if (!DropBriefTrack(track, options, no_tree_rows))
    FinishTrack(track, std::to_string(next_id++), options, up_in_world, trees, rows);
}

void FinishPassedTracks(const CameraPoseInWorld* first_pose,
                        const std::optional<CameraPoseInWorld>& pose_now,
                        int frame_index,
                        const MeasureOptions& options,
                        const Eigen::Vector3d& up_in_world,
                        std::vector<Track>& tracks,
                        int& next_id,
                        std::vector<TreeRow>& trees,
                        const std::function<void(CaptureMeasurement&)>& rows_out) {
  std::vector<uint8_t> done(tracks.size(), 0);
  bool any = false;
  for (size_t k : WalkingOrder(tracks, first_pose, pose_now)) {
    if (frame_index - tracks[k].last_seen < options.finish_after_frames) break;
    CaptureMeasurement rows;
    CloseTrack(tracks[k], options, up_in_world, next_id, trees, rows, rows.frames);
    rows_out(rows);
    done[k] = 1;
    any = true;
  }
  if (!any) return;
  std::vector<Track> open;
  for (size_t k = 0; k < tracks.size(); ++k)
    if (!done[k]) open.push_back(std::move(tracks[k]));
  tracks = std::move(open);
}

Eigen::Vector3d UpInPositionFrame(const Capture& capture) {
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  bool posed = false;
  for (size_t i = 0; i < capture.frames.size();
       i += std::max<size_t>(1, capture.frames.size() / 50)) {
    const std::optional<Eigen::Vector3d> g = capture.Gravity(i);
    if (!g) continue;
    const std::optional<CameraPoseInWorld>& pose = capture.frames[i].world_from_camera;
    if (pose) {
      up -= pose->rotation * g->normalized();
      posed = true;
    } else if (!posed) {
      up -= g->normalized();
    }
  }
  return up.norm() > 0.0 ? Eigen::Vector3d(up.normalized()) : Eigen::Vector3d(0.0, -1.0, 0.0);
}

void AddSurvey(const Capture& capture, const MeasureOptions& options, CaptureMeasurement& out) {
  bool any = false;
  for (const TreeRow& t : out.trees) any = any || t.position_frame.has_value();
  if (!any) return;
  const Eigen::Vector3d up = UpInPositionFrame(capture);
  if (!options.tags_text.empty()) {
    const std::vector<std::string> w = ApplyTags(out.trees, options.tags_text);
    out.warnings.insert(out.warnings.end(), w.begin(), w.end());
  }
  out.survey = ComputeSurveyStats(out.trees, up, options.survey);
  std::optional<GeoReference> geo = options.geo;
  // The GPS track given, else the recording's own (a 3D Scanner App export's fixes).
  const std::vector<GpsFix>& gps_track =
      !options.gps_track.empty() ? options.gps_track : capture.gps_track;
  if (!geo && !gps_track.empty()) {
    std::vector<std::pair<double, Eigen::Vector3d>> camera_track;
    for (const FrameInfo& f : capture.frames)
      if (f.timestamp_s && f.world_from_camera)
        camera_track.emplace_back(*f.timestamp_s, f.world_from_camera->position_m);
    std::string why;
    if (const std::optional<GpsFit> fit = FitGeoReferenceToGps(gps_track, camera_track, up, &why)) {
      geo = fit->geo;
      out.survey->gps_fixes_used = fit->fixes_used;
      out.survey->gps_rms_m = fit->rms_m;
    } else {
      out.warnings.push_back("GPS track not used: " + why);
    }
  }
  if (geo) {
    GeoReferenceTrees(out.trees, up, *geo);
    out.survey->geo_referenced = true;
    out.survey->origin_latitude_deg = geo->origin_latitude_deg;
    out.survey->origin_longitude_deg = geo->origin_longitude_deg;
    out.survey->heading_deg = geo->heading_deg;
  }
}

}  // namespace forsense3d::detail
