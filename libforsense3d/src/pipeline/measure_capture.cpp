#include "forsense3d/pipeline/measure_capture.hpp"

#include <oneapi/tbb/parallel_pipeline.h>
#include <oneapi/tbb/task_arena.h>

#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>
#include <utility>

#include "forsense3d/core/robust_stats.hpp"
#include "forsense3d/measure/profile_fusion.hpp"
#include "forsense3d/measure/section_outline.hpp"
#include "forsense3d/pipeline/stem_model.hpp"

namespace forsense3d {

const char* ToString(MethodSelection methods) {
  switch (methods) {
    case MethodSelection::k3d:
      return "3d";
    case MethodSelection::k2d:
      return "2d";
    case MethodSelection::kAll:
      return "all";
  }
  return "3d";
}

MethodSelection ParseMethodSelection(const std::string& text) {
  if (text == "3d") return MethodSelection::k3d;
  if (text == "2d") return MethodSelection::k2d;
  if (text == "all") return MethodSelection::kAll;
  throw std::invalid_argument("unknown method \"" + text + "\" (use 3d, 2d or all)");
}

namespace {

/// The point-cloud method's row of one frame.
FrameRow RowOf3d(const std::string& name, const FrameMeasurement& m) {
  FrameRow r;
  r.frame = name;
  r.method = Method::k3d;
  r.status = m.status;
  r.detail = m.status_detail;
  for (size_t h = 0; h < kNumHeights; ++h) {
    const SectionResult& s = m.sections[h];
    if (s.ok()) r.diameter_cm[h] = 100.0 * s.diameter_m();
    r.height_status[h] = s.status;
  }
  for (const SectionResult& s : m.protocol_sections) {
    r.protocol_heights_m.push_back(s.height_m);
    r.protocol_diameter_cm.push_back(s.ok() ? 100.0 * s.diameter_m() : kNotMeasured);
    r.protocol_status.push_back(s.status);
  }
  const SectionResult& b = m.breast_height();
  if (b.circle.converged) {
    r.dbh_circle_fit_cm = 100.0 * b.circle.diameter_m;
    r.circle_rms_cm = 100.0 * b.circle.rms_m;
    r.arc_coverage_deg = b.circle.arc_coverage_deg;
  }
  if (b.chord.initial_diameter_m > 0.0) {
    r.dbh_d_tilde_cm = 100.0 * b.chord.initial_diameter_m;
    r.dbh_p_tilde_cm = 100.0 * b.chord.mean_chord_depth_m;
    r.dbh_width_px = b.width.chord_width_px;
  }
  if (b.centre_distance_m() > 0.0) r.distance_m = b.centre_distance_m();
  if (m.orientation.status == MeasureStatus::kOk) {
    r.lean_deg = m.lean_deg;
    r.lean_azimuth_deg = m.lean_azimuth_deg;
  }
  r.profile_top_m = m.profile.top_height_m;
  r.fork_height_m = m.trunk.fork_height_m;
  if (m.volume.status == MeasureStatus::kOk) {
    r.volume_m3 = m.volume.gross_m3;
    r.span_volume_m3 = m.volume.span_gross_m3;
    r.harvestable_m3 = m.volume.harvestable_m3;
  }
  if (m.form.status != MeasureStatus::kNotRun) r.straightness_status = m.form.status;
  if (m.form.status == MeasureStatus::kOk) {
    r.straightness = m.form.straightness;
    r.max_sagitta_cm = 100.0 * m.form.max_sagitta_m;
    r.sweep_cm_per_m = m.form.sweep_cm_per_m;
    r.sweep_direction = m.form.sweep_direction;
    r.sinuosity = m.form.sinuosity;
  }
  r.gravity = m.gravity.origin;
  if (m.status != MeasureStatus::kNoData) r.height_reference = m.height_reference;
  r.trunk_pixels = m.trunk.mask.empty() ? 0 : m.trunk.mask.Count();
  r.ground_pixels = m.ground_region.mask.empty() ? 0 : m.ground_region.mask.Count();
  r.trunk_seed_px = {m.trunk.seed.u_px, m.trunk.seed.v_px};
  r.ground_seed_px = {m.ground_region.seed.u_px, m.ground_region.seed.v_px};
  r.time_ms = m.timings.total_ms;
  return r;
}

/// The 2D method's row of one frame.
FrameRow RowOf2d(const std::string& name, const Method2dResult& m, bool gravity_given) {
  FrameRow r;
  r.frame = name;
  r.method = Method::k2d;
  r.status = m.status;
  r.detail = m.status_detail;
  for (size_t h = 0; h < kNumHeights; ++h) {
    const Section2d& s = m.sections[h];
    if (s.status == MeasureStatus::kOk) r.diameter_cm[h] = s.row.diameter_cm;
    r.height_status[h] = s.status;
    r.section_rows_px[h] = s.row.row;
  }
  r.straightness_status = m.straightness_status;
  if (m.straightness_status == MeasureStatus::kOk) {
    r.straightness = m.straightness;
    r.max_sagitta_cm = 100.0 * m.md_m;
  }
  const Row2d& b = m.sections[kBreastHeightSection].row;
  if (b.first_col >= 0) r.dbh_width_px = b.last_col - b.first_col + 1;
  if (m.stem_distance_m > 0.0) r.distance_m = m.stem_distance_m;
  r.gravity = gravity_given ? GravityOrigin::kGiven : GravityOrigin::kNone;
  r.height_reference = HeightReference::kCamera;  // its middle row is breast height
  r.time_ms = m.time_ms;
  return r;
}

/// Per-frame values of one method, gathered for its tree row.
struct MethodValues {
  Method method = Method::k3d;
  int frames = 0, ok = 0;
  std::array<std::vector<double>, kNumHeights> diameters;
  std::vector<double> lean, straightness, sagitta, sweep, sinuosity, span_volume, harvestable;
  std::string height_reference;  ///< of the ok frames; "mixed" when they differ
  std::vector<double> protocol_heights;
  std::vector<std::vector<double>> protocol;  ///< per protocol height

  void Add(const FrameRow& r) {
    ++frames;
    if (protocol_heights.empty() && !r.protocol_heights_m.empty()) {
      protocol_heights = r.protocol_heights_m;
      protocol.resize(protocol_heights.size());
    }
    for (size_t k = 0; k < protocol.size() && k < r.protocol_diameter_cm.size(); ++k)
      if (r.ProtocolHeightOk(k)) protocol[k].push_back(r.protocol_diameter_cm[k]);
    if (!r.ok()) {
      // A frame that is not ok never enters a tree's value, except a height it measured where
      // only its breast height was out of view.
      for (size_t h = 0; h < kNumHeights; ++h)
        if (r.HeightOk(h)) diameters[h].push_back(r.diameter_cm[h]);
      return;
    }
    ++ok;
    const std::string ref = r.height_reference ? ToString(*r.height_reference) : "";
    height_reference = ok == 1 || ref == height_reference ? ref : "mixed";
    for (size_t h = 0; h < kNumHeights; ++h) diameters[h].push_back(r.diameter_cm[h]);
    lean.push_back(r.lean_deg);
    straightness.push_back(r.straightness);
    sagitta.push_back(r.max_sagitta_cm);
    sweep.push_back(r.sweep_cm_per_m);
    sinuosity.push_back(r.sinuosity);
    span_volume.push_back(r.span_volume_m3);
    harvestable.push_back(r.harvestable_m3);
  }
  TreeRow Tree(AggregateRule diameter_rule, AggregateRule straightness_rule, double k) const {
    TreeRow t;
    t.method = method;
    t.n_frames = frames;
    t.n_frames_ok = ok;
    for (size_t h = 0; h < kNumHeights; ++h)
      t.diameter_cm[h] = AggregateIqr(diameters[h], diameter_rule, k);
    t.lean_deg = AggregateIqr(lean, diameter_rule, k);
    t.straightness = AggregateIqr(straightness, straightness_rule, k);
    t.max_sagitta_cm = AggregateIqr(sagitta, diameter_rule, k);
    if (method == Method::k3d) {
      t.sweep_cm_per_m = AggregateIqr(sweep, diameter_rule, k);
      t.sinuosity = AggregateIqr(sinuosity, diameter_rule, k);
      t.span_volume_m3 = AggregateIqr(span_volume, diameter_rule, k);
      t.harvestable_m3 = AggregateIqr(harvestable, diameter_rule, k);
    }
    t.diameter_rule = diameter_rule;
    t.straightness_rule = straightness_rule;
    t.quality = QualityOf(ok);
    t.height_reference = height_reference;
    t.protocol_heights_m = protocol_heights;
    for (const std::vector<double>& v : protocol)
      t.protocol_diameter_cm.push_back(AggregateIqr(v, diameter_rule, k));
    return t;
  }
};

/// The row of a frame that could not be read (kUnreadableFrame) or whose measuring failed
/// (kError).
FrameRow UnreadableRow(const std::string& name,
                       Method method,
                       const std::string& why,
                       MeasureStatus status = MeasureStatus::kUnreadableFrame) {
  FrameRow r;
  r.frame = name;
  r.method = method;
  r.status = status;
  r.detail = status == MeasureStatus::kError ? "error: " + why : why;
  return r;
}

/// The profile rows of one frame.
std::vector<ProfileRow> ProfileRows(const std::string& frame, const StemProfile& profile) {
  std::vector<ProfileRow> rows;
  for (const ProfileSection& s : profile.sections) {
    ProfileRow r;
    r.frame = frame;
    r.height_m = s.height_m;
    r.status = s.status;
    if (s.status == MeasureStatus::kOk) {
      r.diameter_cm = 100.0 * s.diameter_m;
      for (int k = 0; k < 3; ++k) {
        r.centre_in_camera_m[k] = s.centre_in_camera[k];
        r.centre_in_stem_m[k] = s.centre_in_stem[k];
      }
      r.centre_se_across_cm = 100.0 * s.centre_se_across_m;
      r.centre_se_towards_cm = 100.0 * s.centre_se_towards_m;
    }
    rows.push_back(r);
  }
  return rows;
}

/// The log rows of a plan.
std::vector<LogRow> LogRows(const std::string& frame, const char* plan, const BuckingPlan& p) {
  std::vector<LogRow> rows;
  for (size_t i = 0; i < p.logs.size(); ++i) {
    const BuckedLog& l = p.logs[i];
    LogRow r;
    r.frame = frame;
    r.plan = plan;
    r.log = static_cast<int>(i) + 1;
    r.product = l.product_name;
    r.from_m = l.from_m;
    r.to_m = l.to_m;
    r.cut_m = l.cut_m;
    r.length_m = l.length_m;
    r.small_end_diameter_cm = l.small_end_diameter_cm;
    r.volume_m3 = l.volume_m3;
    r.sweep_cm_per_m = l.sweep_cm_per_m;
    r.straightness = l.straightness;
    r.value = l.value;
    rows.push_back(r);
  }
  return rows;
}

/// One point-cloud frame's results: its row, its profile rows and its optimal plan.
struct Frame3d {
  FrameRow row;
  std::vector<ProfileRow> profile;
  BuckingPlan plan;
  StemProfile sections;  ///< for the fusion of views with poses
  StemTaper taper;       ///< for the stem model
  Eigen::Matrix3d stem_from_camera = Eigen::Matrix3d::Identity();
  std::optional<CameraPoseInWorld> world_from_camera;
  bool pose_from_odometry = false;  ///< FrameInfo::pose_from_odometry
  /// With a pose: each height's view for the fused section outline, and the stem axis.
  std::array<OutlineView, kNumHeights> outline_views;
  Eigen::Vector3d axis_in_world = Eigen::Vector3d::Zero();
  int fork_id = 0;  ///< TrunkSegmentation::fork_id: its fork sibling in the frame has the same
};

/// A posed view of the sections at 0.3 m, DBH and 2.7 m for the fused outline: each ok
/// section's arc points in the world frame (at most 96, evenly taken), its diameter and the
/// camera's position.
void AddOutlineViews(const FrameMeasurement& m, const CameraPoseInWorld& pose, Frame3d& out) {
  constexpr size_t kMaxPoints = 96;
  for (size_t h = 0; h < kNumHeights; ++h) {
    const SectionResult& s = m.sections[h];
    if (!s.ok()) continue;
    OutlineView& view = out.outline_views[h];
    const std::vector<Eigen::Vector2d>& pts = s.arc.points_in_stem_m;
    const size_t step = std::max<size_t>(1, (pts.size() + kMaxPoints - 1) / kMaxPoints);
    for (size_t i = 0; i < pts.size(); i += step)
      view.points_in_world_m.push_back(
          (pose.rotation * ArcPointInCamera(s.arc, pts[i]) + pose.position_m).cast<float>());
    view.camera_in_world_m = pose.position_m;
    view.diameter_m = s.diameter_m();
  }
  if (m.orientation.status == MeasureStatus::kOk)
    out.axis_in_world = pose.rotation * m.orientation.axis_in_camera.normalized();
}

/// The tree's sections fused into their outlines (measure/section_outline.hpp) over its ok
/// posed frames.
void AddOutlines(const std::vector<Frame3d>& frames, TreeRow& tree) {
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();
  for (const Frame3d& f : frames) {
    if (!f.row.ok() || !f.world_from_camera) continue;
    axis += axis.dot(f.axis_in_world) < 0.0 ? -f.axis_in_world : f.axis_in_world;
  }
  if (!(axis.norm() > 0.0)) return;
  for (size_t h = 0; h < kNumHeights; ++h) {
    std::vector<OutlineView> views;
    for (const Frame3d& f : frames)
      if (f.row.ok() && f.world_from_camera && !f.outline_views[h].points_in_world_m.empty())
        views.push_back(f.outline_views[h]);
    const SectionOutline o = FuseSectionOutline(views, axis.normalized());
    if (o.status != MeasureStatus::kOk) continue;
    tree.outline_cm[h] = 100.0 * o.tape_diameter_m;
    if (h == kBreastHeightSection) tree.outline_azimuth_range_deg = o.azimuth_range_deg;
  }
}

/// Frame `i`'s colour image for GrabCut when asked for; `problem` says why there is none.
RgbImage ColourFor(const Capture& capture,
                   size_t i,
                   const MeasureOptions& options,
                   std::string* problem) {
  const FrameInfo& f = capture.frames[i];
  RgbImage colour;
  if (options.frame.grabcut && !f.rgb_path.empty()) {
    try {
      colour = ReadRgbFrame(capture, i);
    } catch (const CaptureError& e) {
      *problem = std::string(e.what()) + "; measured without GrabCut";
    }
  }
  return colour;
}

/// A point-cloud measurement of frame `i` as its rows, profile and plan.
Frame3d FromMeasurement(const Capture& capture,
                        size_t i,
                        const FrameMeasurement& m,
                        const std::string& colour_problem,
                        const MeasureOptions& options) {
  const FrameInfo& f = capture.frames[i];
  Frame3d out;
  out.row = RowOf3d(f.name, m);
  out.fork_id = m.trunk.fork_id;
  if (!colour_problem.empty())
    out.row.detail =
        out.row.detail.empty() ? colour_problem : out.row.detail + "; " + colour_problem;
  out.profile = ProfileRows(f.name, m.profile);
  out.sections = m.profile;
  out.taper = m.taper;
  out.stem_from_camera = StemFrame::FromAxis(m.orientation.axis_in_camera).stem_from_camera;
  out.world_from_camera = f.world_from_camera;
  out.pose_from_odometry = f.pose_from_odometry;
  if (f.world_from_camera) AddOutlineViews(m, *f.world_from_camera, out);
  if (m.taper.status == MeasureStatus::kOk) {
    out.plan = OptimiseBucking(m.taper, options.bucking);
    out.row.bucking_value = out.plan.total_value;
    out.row.fixed_logs_value =
        BuckFixedLengths(m.taper, options.fixed_log_length_m, options.bucking).total_value;
  }
  return out;
}

/// The point-cloud row of frame `i` (the stem in the middle of the view).
Frame3d Measure3d(const Capture& capture,
                  size_t i,
                  const DepthImage& depth,
                  const MeasureOptions& options) {
  std::string problem;
  const RgbImage colour = ColourFor(capture, i, options, &problem);
  const FrameMeasurement m = MeasureFrame(depth,
                                          capture.info.depth,
                                          capture.Gravity(i),
                                          options.frame,
                                          capture.info.rgb,
                                          colour.empty() ? nullptr : &colour);
  return FromMeasurement(capture, i, m, problem, options);
}

/// A tracked stem: its measurements, and where it stands.
struct Track {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();  ///< of its breast-height centres
  int n = 0;
  int last_seen = -1;  ///< the frame it was last placed in
  std::vector<Frame3d> frames;
  /// Fork groups (TreeRow::fork_group) given to it in the frames that saw it forked, with
  /// their counts.
  std::map<int, int> fork_votes;
  Eigen::Vector3d Centre() const { return sum / std::max(n, 1); }
  int ForkGroup() const {
    int best = 0, votes = 0;
    for (const auto& [group, n_votes] : fork_votes)
      if (n_votes > votes) best = group, votes = n_votes;
    return best;
  }
};

/// The camera's first posed frame in the capture, or null.
const CameraPoseInWorld* FirstPose(const Capture& capture) {
  for (const FrameInfo& f : capture.frames)
    if (f.world_from_camera) return &*f.world_from_camera;
  return nullptr;
}

/// The tracks' order along the camera's path from `from` to `to` (its first and its last or
/// current pose); the order they were made in (first seen) without poses, or where the camera
/// moved less than a metre.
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
                        const DepthImage& depth,
                        const MeasureOptions& options) {
  std::string problem;
  const RgbImage colour = ColourFor(capture, i, options, &problem);
  const LiftedFrame lifted =
      LiftFrameFor(depth, capture.info.depth, options.frame, capture.info.rgb);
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

/// Poses estimated from the depth frames drift; the tracked stems hold them. Each frame's
/// placed stems are shifted by `shift_m` (the drift seen so far), and the offset of the stems
/// it matches to trees seen in three or more frames before, from those trees' centres (their
/// median, per axis), is added to the shift by `gain`: along the ground and up (a camera whose
/// estimated height drifts sees its stems rise or sink). Stems are matched to tracks by their
/// distance along the ground, which the height's drift leaves alone.
struct StemAnchor {
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  ///< the vertical in the poses' world
  Eigen::Vector3d shift_m = Eigen::Vector3d::Zero();
  double gain = 0.5;
  double max_shift_m = 0.0;  ///< the largest |shift_m| (OdometrySummary)
};

/// A frame's view moved by `shift_m` in the world (its pose, its outline views).
void ShiftFrame(Frame3d& f, const Eigen::Vector3d& shift_m) {
  if (f.world_from_camera) f.world_from_camera->position_m += shift_m;
  for (OutlineView& v : f.outline_views) {
    v.camera_in_world_m += shift_m;
    for (Eigen::Vector3f& p : v.points_in_world_m) p += shift_m.cast<float>();
  }
}

/// Each placed stem of a frame (in frame order) joins the track whose centre is nearest
/// (within the radius; one stem per track in a frame) or starts a new one. A stem near a track
/// another stem took in this frame is a second region of that stem and is left out, unless
/// the two are the stems of a fork. The frame's forks vote their tracks into one fork group
/// (the group either track has most votes for, or a new one from `fork_groups`).
void TrackStems(FrameStems&& frame,
                int frame_index,
                const MeasureOptions& options,
                std::vector<Track>& tracks,
                std::vector<FrameRow>& without_tree,
                StemAnchor* anchor,
                int& fork_groups) {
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
    size_t best = tracks.size();
    double best_d = options.track_radius_m;
    bool near_taken = false;  // a second region of a stem already placed in this frame
    const int fork_id = frame.stems[s].fork_id;
    for (size_t k = 0; k < tracks.size(); ++k) {
      Eigen::Vector3d apart = tracks[k].Centre() - p;
      if (anchor) apart -= anchor->up * anchor->up.dot(apart);
      const double d = apart.norm();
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
    taken[best] = true;
    taken_by_fork[best] = fork_id;
    if (fork_id != 0) forks[fork_id].push_back(best);
    if (anchor && tracks[best].n >= 3) {
      const Eigen::Vector3d off = tracks[best].Centre() - p;
      for (int c = 0; c < 3; ++c) offsets[c].push_back(off[c]);
    }
    tracks[best].sum += p;
    ++tracks[best].n;
    tracks[best].last_seen = frame_index;
    tracks[best].frames.push_back(std::move(frame.stems[s]));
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
    const DepthImage depth = ReadDepthFrame(capture, i);
    if (run_3d && options.all_trees)
      w.stems = MeasureStems(capture, i, depth, options);
    else if (run_3d)
      w.single = Measure3d(capture, i, depth, options);
    if (run_2d) {
      const std::optional<Eigen::Vector3d> gravity = capture.Gravity(i);
      const Method2dResult m =
          MeasureFrame2d(depth, capture.info.depth, gravity, options.method_2d);
      w.row_2d = RowOf2d(capture.frames[i].name, m, gravity.has_value());
    }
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

/// The tree's profile fused over its ok frames: at each height the median of the frames' ok
/// diameters, with their spread / sqrt(n) as its standard error.
std::vector<ProfileRow> FusedDiameters(const std::vector<const Frame3d*>& ok_frames) {
  std::map<long, std::vector<double>> by_height;  // keyed by height in mm
  for (const Frame3d* f : ok_frames)
    for (const ProfileRow& r : f->profile) {
      std::vector<double>& v = by_height[std::lround(1000.0 * r.height_m)];
      if (r.status == MeasureStatus::kOk) v.push_back(r.diameter_cm);
    }
  std::vector<ProfileRow> rows;
  for (const auto& [mm, ds] : by_height) {
    ProfileRow r;
    r.height_m = mm / 1000.0;
    r.n_frames = static_cast<int>(ds.size());
    r.status = ds.empty() ? MeasureStatus::kHeightOutOfView : MeasureStatus::kOk;
    if (!ds.empty()) {
      r.diameter_cm = MedianOfFinite(ds);
      double mean = 0.0, ss = 0.0;
      for (double d : ds) mean += d / ds.size();
      for (double d : ds) ss += (d - mean) * (d - mean);
      if (ds.size() > 1) r.diameter_se_cm = std::sqrt(ss / (ds.size() - 1) / ds.size());
    }
    rows.push_back(r);
  }
  return rows;
}

/// Where every ok frame has a camera pose (two or more), the fused rows' centres in the world
/// frame (FuseProfiles: each view's centre weighed by its standard errors about its own line
/// of sight) and their standard error.
void AddFusedCentres(const std::vector<const Frame3d*>& ok_frames, std::vector<ProfileRow>& rows) {
  if (ok_frames.size() < 2) return;
  std::vector<ProfileView> views;
  for (const Frame3d* f : ok_frames) {
    if (!f->world_from_camera) return;
    views.push_back(ProfileView{&f->sections, f->stem_from_camera, *f->world_from_camera});
  }
  const FusedProfile fused = FuseProfiles(views);
  for (ProfileRow& r : rows)
    for (const FusedSection& s : fused.sections)
      if (std::abs(s.height_m - r.height_m) < 1e-6 && s.num_views > 0) {
        for (int k = 0; k < 3; ++k) r.centre_in_world_m[k] = s.centre_in_world[k];
        r.centre_se_world_cm = 100.0 * s.centre_se_m;
      }
}

/// The tree's fused profile and its plan: that of the ok frame whose straightness is nearest
/// the tree's (the frame that sees the most stem when none has one).
void AddTreeProfileAndPlan(const std::vector<Frame3d>& frames,
                           const TreeRow& tree,
                           CaptureMeasurement& out) {
  std::vector<const Frame3d*> ok;
  for (const Frame3d& f : frames)
    if (f.row.ok()) ok.push_back(&f);
  std::vector<ProfileRow> fused = FusedDiameters(ok);
  AddFusedCentres(ok, fused);
  for (ProfileRow r : fused) {
    r.tree_id = tree.tree_id;
    out.profiles.push_back(r);
  }
  const Frame3d* pick = nullptr;
  double best = std::numeric_limits<double>::infinity();
  for (const Frame3d* f : ok) {
    if (f->plan.status != MeasureStatus::kOk) continue;
    const double gap = std::isfinite(tree.straightness.value) && std::isfinite(f->row.straightness)
                           ? std::abs(f->row.straightness - tree.straightness.value)
                           : 1e3 - f->row.profile_top_m;
    if (gap < best) {
      best = gap;
      pick = f;
    }
  }
  if (!pick) return;
  for (LogRow r : LogRows(pick->row.frame, "tree", pick->plan)) {
    r.tree_id = tree.tree_id;
    out.logs.push_back(r);
  }
  out.stem_models.push_back(
      {tree.tree_id,
       pick->row.frame,
       StemModelPly(pick->taper, pick->stem_from_camera.transpose(), pick->plan.logs)});
}

/// A track seen forked in 2 or more frames and a fifth of them is a forked tree: its fork
/// group and the lower quartile of its frames' fork heights (a view along the parting sees
/// the stems part higher than one across it).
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

/// A finished track as tree `id`: its frames' rows, fused profile and plan into `rows`, its
/// tree row onto `trees`.
void FinishTrack(Track& track,
                 const TreeId& id,
                 const MeasureOptions& options,
                 std::vector<TreeRow>& trees,
                 CaptureMeasurement& rows) {
  MethodValues values{Method::k3d};
  for (Frame3d& f3 : track.frames) {
    f3.row.tree_id = id;
    for (ProfileRow& r : f3.profile) r.tree_id = id;
    values.Add(f3.row);
    rows.frames.push_back(f3.row);
    rows.profiles.insert(rows.profiles.end(), f3.profile.begin(), f3.profile.end());
    for (LogRow r : LogRows(f3.row.frame, "frame", f3.plan)) {
      r.tree_id = id;
      rows.logs.push_back(r);
    }
  }
  TreeRow tree = values.Tree(options.rule, options.rule, options.iqr_k);
  tree.tree_id = id;
  const Eigen::Vector3d at = track.Centre();
  tree.position_m = {at.x(), at.y(), at.z()};
  tree.position_frame = !track.frames.front().world_from_camera   ? "camera"
                        : track.frames.front().pose_from_odometry ? "odometry"
                                                                  : "world";
  AddOutlines(track.frames, tree);
  AddForks(track, tree);
  AddTreeProfileAndPlan(track.frames, tree, rows);
  trees.push_back(tree);
}

/// A stem placed in fewer than options.min_tree_frames frames is no tree of the survey (a
/// fragment seen once, a region placed wrongly): its frames' rows go to `without_tree`, with
/// no tree id and saying why. True when it was dropped.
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

/// Streaming (MeasureCapture's `rows_out`): the tracks not placed in the last
/// `finish_after_frames` frames are finished and their rows handed on, in walking order so far
/// (a track goes only when every track before it has gone).
void FinishPassedTracks(const CameraPoseInWorld* first_pose,
                        const std::optional<CameraPoseInWorld>& pose_now,
                        int frame_index,
                        const MeasureOptions& options,
                        std::vector<Track>& tracks,
                        int& next_id,
                        std::vector<TreeRow>& trees,
                        const std::function<void(CaptureMeasurement&)>& rows_out) {
  std::vector<uint8_t> done(tracks.size(), 0);
  bool any = false;
  for (size_t k : WalkingOrder(tracks, first_pose, pose_now)) {
    if (frame_index - tracks[k].last_seen < options.finish_after_frames) break;
    CaptureMeasurement rows;
    if (!DropBriefTrack(tracks[k], options, rows.frames))
      FinishTrack(tracks[k], std::to_string(next_id++), options, trees, rows);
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

/// The vertical of the trees' position frame: against the frames' gravity, turned into the
/// world by their poses (the camera frame's where there are none).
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

/// The survey products of measure --all-trees: tags, rows and gaps, the plot's statistics and
/// positions on the Earth.
void AddSurvey(const Capture& capture, const MeasureOptions& options, CaptureMeasurement& out) {
  bool any = false;
  for (const TreeRow& t : out.trees) any = any || !t.position_frame.empty();
  if (!any) return;
  const Eigen::Vector3d up = UpInPositionFrame(capture);
  if (!options.tags_text.empty()) {
    const std::vector<std::string> w = ApplyTags(out.trees, options.tags_text);
    out.warnings.insert(out.warnings.end(), w.begin(), w.end());
  }
  out.survey = ComputeSurveyStats(out.trees, up, options.survey);
  std::optional<GeoReference> geo = options.geo;
  if (!geo && !options.gps_track.empty()) {
    std::vector<std::pair<double, Eigen::Vector3d>> camera_track;
    for (const FrameInfo& f : capture.frames)
      if (f.timestamp_s && f.world_from_camera)
        camera_track.emplace_back(*f.timestamp_s, f.world_from_camera->position_m);
    std::string why;
    if (const std::optional<GpsFit> fit =
            FitGeoReferenceToGps(options.gps_track, camera_track, up, &why)) {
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

CaptureMeasurement MeasureFrames(const Capture& capture,
                                 const MeasureOptions& options,
                                 const std::function<void(int, int)>& progress,
                                 const std::function<void(CaptureMeasurement&)>& rows_out,
                                 StemAnchor* anchor) {
  CaptureMeasurement out;
  const bool run_3d = options.methods != MethodSelection::k2d;
  const bool run_2d = options.methods != MethodSelection::k3d;
  MethodValues values_3d{Method::k3d}, values_2d{Method::k2d};
  std::vector<Frame3d> frames_3d;
  std::vector<Track> tracks;           // options.all_trees
  std::vector<FrameRow> without_tree;  // options.all_trees: frames where no stem was placed
  int next_id = 1;                     // options.all_trees: the next tree's number
  int fork_groups = 0;                 // options.all_trees: fork groups given so far
  const CameraPoseInWorld* first_pose = FirstPose(capture);
  const int n = static_cast<int>(capture.frames.size());
  // Frames are read and measured by a oneTBB pipeline in an arena of `threads` workers, and used
  // in frame order (the tracking, the finished trees, the rows handed on), so the results do not
  // depend on the number of workers. Any exception (a frame's own is its row already; this is
  // one from handing rows on, or from the tracking) cancels the frames in flight and reaches the
  // caller once they have stopped.
  const int threads = std::max(1, options.threads);
  auto use = [&](int i, FrameWork& w) {
    const FrameInfo& f = capture.frames[static_cast<size_t>(i)];
    if (!w.unreadable.empty() || !w.error.empty()) {
      const bool error = w.unreadable.empty();
      const std::string& why = error ? w.error : w.unreadable;
      const MeasureStatus status = error ? MeasureStatus::kError : MeasureStatus::kUnreadableFrame;
      if (run_3d && options.all_trees) {
        FrameRow r = UnreadableRow(f.name, Method::k3d, why, status);
        r.tree_id = "";  // no tree can be told in a frame that cannot be read
        without_tree.push_back(r);
      } else if (run_3d) {
        out.frames.push_back(UnreadableRow(f.name, Method::k3d, why, status));
      }
      if (run_2d) out.frames.push_back(UnreadableRow(f.name, Method::k2d, why, status));
      ++(error ? out.num_errors : out.num_unreadable);
    } else {
      if (w.stems)
        TrackStems(std::move(*w.stems), i, options, tracks, without_tree, anchor, fork_groups);
      if (w.single) {
        Frame3d& f3 = *w.single;
        values_3d.Add(f3.row);
        out.frames.push_back(f3.row);
        out.profiles.insert(out.profiles.end(), f3.profile.begin(), f3.profile.end());
        const std::vector<LogRow> logs = LogRows(f.name, "frame", f3.plan);
        out.logs.insert(out.logs.end(), logs.begin(), logs.end());
        frames_3d.push_back(std::move(f3));
      }
      if (w.row_2d) {
        values_2d.Add(*w.row_2d);
        out.frames.push_back(std::move(*w.row_2d));
      }
    }
    if (rows_out && run_3d && options.all_trees) {
      FinishPassedTracks(first_pose,
                         capture.frames[static_cast<size_t>(i)].world_from_camera,
                         i,
                         options,
                         tracks,
                         next_id,
                         out.trees,
                         rows_out);
      if (!without_tree.empty()) {
        CaptureMeasurement rows;
        rows.frames = std::move(without_tree);
        without_tree.clear();
        rows_out(rows);
      }
    }
    if (progress) progress(i + 1, n);
  };
  // Only frame numbers travel through the pipeline; each frame's work waits in a slot of ours
  // (at most `tokens` frames are in flight, so frame i's slot i % tokens is its own until it has
  // been used). A cancelled pipeline does not destroy the items in flight: here they are freed
  // with the slots.
  const int tokens = 4 * threads;
  std::vector<FrameWork> slots(static_cast<size_t>(tokens));
  auto slot = [&](int i) -> FrameWork& { return slots[static_cast<size_t>(i % tokens)]; };
  int next_frame = 0;
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_pipeline(
        static_cast<size_t>(tokens),
        tbb::make_filter<void, int>(tbb::filter_mode::serial_in_order, [&](tbb::flow_control& fc) {
          if (next_frame >= n) fc.stop();
          return next_frame++;
        }) & tbb::make_filter<int, int>(tbb::filter_mode::parallel, [&](int i) {
          slot(i) = MeasureOneFrame(capture, static_cast<size_t>(i), options);
          return i;
        }) & tbb::make_filter<int, void>(tbb::filter_mode::serial_in_order, [&](int i) {
          FrameWork w = std::move(slot(i));
          slot(i) = FrameWork{};
          use(i, w);
        }));
  });
  if (run_3d && options.all_trees) {
    // Trees in walking order: along the camera's path where the frames have poses (trees
    // side by side in two rows are seen at different times), else as first seen (the tracks'
    // order).
    const CameraPoseInWorld* last_pose = nullptr;
    for (const FrameInfo& fi : capture.frames)
      if (fi.world_from_camera) last_pose = &*fi.world_from_camera;
    for (size_t k :
         WalkingOrder(tracks,
                      first_pose,
                      last_pose ? std::optional<CameraPoseInWorld>(*last_pose) : std::nullopt))
      if (!DropBriefTrack(tracks[k], options, without_tree))
        FinishTrack(tracks[k], std::to_string(next_id++), options, out.trees, out);
    out.frames.insert(out.frames.end(), without_tree.begin(), without_tree.end());
    AddSurvey(capture, options, out);
  } else if (run_3d) {
    out.trees.push_back(values_3d.Tree(options.rule, options.rule, options.iqr_k));
    AddOutlines(frames_3d, out.trees.back());
    AddTreeProfileAndPlan(frames_3d, out.trees.back(), out);
  }
  if (run_2d)
    out.trees.push_back(
        values_2d.Tree(options.rule_2d, options.rule_2d_straightness, options.iqr_k));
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
  anchor.up = UpInPositionFrame(posed);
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
