#include "frame_rows.hpp"

#include <oneapi/tbb/parallel_pipeline.h>
#include <oneapi/tbb/task_arena.h>

#include <Eigen/Geometry>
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
  r.ground_pixels = m.ground_region.num_pixels;
  r.trunk_seed_px = {m.trunk.seed.u_px, m.trunk.seed.v_px};
  r.ground_seed_px = {m.ground_region.seed.u_px, m.ground_region.seed.v_px};
  r.time_ms = m.timings.total_ms;
  return r;
}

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

FrameRow UnreadableRow(const std::string& name,
                       Method method,
                       const std::string& why,
                       MeasureStatus status) {
  FrameRow r;
  r.frame = name;
  r.method = method;
  r.status = status;
  r.detail = status == MeasureStatus::kError ? "error: " + why : why;
  return r;
}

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

std::vector<LogRow> LogRows(const std::string& frame, LogPlan plan, const BuckingPlan& p) {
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

Frame3d Measure3d(const Capture& capture,
                  size_t i,
                  DepthImage depth,
                  const MeasureOptions& options) {
  std::string problem;
  const RgbImage colour = ColourFor(capture, i, options, &problem);
  const FrameMeasurement m = MeasureFrame(std::move(depth),
                                          capture.info.depth,
                                          capture.Gravity(i),
                                          options.frame,
                                          capture.info.rgb,
                                          colour.empty() ? nullptr : &colour);
  return FromMeasurement(capture, i, m, problem, options);
}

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
    r.height_m = static_cast<double>(mm) / 1000.0;
    r.n_frames = static_cast<int>(ds.size());
    r.status = ds.empty() ? MeasureStatus::kHeightOutOfView : MeasureStatus::kOk;
    if (!ds.empty()) {
      r.diameter_cm = MedianOfFinite(ds);
      double mean = 0.0, ss = 0.0;
      for (double d : ds) mean += d / static_cast<double>(ds.size());
      for (double d : ds) ss += (d - mean) * (d - mean);
      if (ds.size() > 1) {
        const double n = static_cast<double>(ds.size());
        r.diameter_se_cm = std::sqrt(ss / (n - 1.0) / n);
      }
    }
    rows.push_back(r);
  }
  return rows;
}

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

Eigen::Matrix3d SurveyFromWorld(const Eigen::Vector3d& up_in_world) {
  return Eigen::Quaterniond::FromTwoVectors(up_in_world.normalized(), Eigen::Vector3d::UnitZ())
      .toRotationMatrix();
}

void AddTreeProfileAndPlan(const std::vector<Frame3d>& frames,
                           const TreeRow& tree,
                           CaptureMeasurement& out,
                           const Eigen::Vector3d* up_in_world) {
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
  for (LogRow r : LogRows(pick->row.frame, LogPlan::kTree, pick->plan)) {
    r.tree_id = tree.tree_id;
    out.logs.push_back(r);
  }
  StemModelFile model;
  model.tree_id = tree.tree_id;
  model.frame = pick->row.frame;
  const Eigen::Matrix3d camera_from_stem = pick->stem_from_camera.transpose();
  if (up_in_world && pick->world_from_camera) {
    const Eigen::Matrix3d survey_from_world = SurveyFromWorld(*up_in_world);
    model.mesh =
        StemModelMesh(pick->taper,
                      survey_from_world * pick->world_from_camera->rotation * camera_from_stem,
                      survey_from_world * pick->world_from_camera->position_m,
                      pick->plan.logs);
    model.in_survey_frame = true;
  } else {
    model.mesh =
        StemModelMesh(pick->taper, camera_from_stem, Eigen::Vector3d::Zero(), pick->plan.logs);
  }
  out.stem_models.push_back(std::move(model));
}

}  // namespace forsense3d::detail
