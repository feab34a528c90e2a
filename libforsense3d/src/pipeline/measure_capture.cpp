#include "forsense3d/pipeline/measure_capture.hpp"

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "forsense3d/io/atomic_write.hpp"
#include "io/csv.hpp"

using nlohmann::json;

namespace forsense3d {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

double OkOrNan(const SectionResult& s, double v) {
  return s.status == MeasureStatus::kOk ? v : kNan;
}

FrameRow RowOf(const std::string& name, const FrameMeasurement& m) {
  FrameRow r;
  r.frame = name;
  r.straightness = kNan;
  r.status = ToString(m.status);
  r.detail = m.status_detail;
  const SectionResult &a = m.sections[0], &b = m.sections[1], &c = m.sections[2];
  r.d030_cm = OkOrNan(a, a.diameter_cm);
  r.dbh_cm = OkOrNan(b, b.diameter_cm);
  r.d270_cm = OkOrNan(c, c.diameter_cm);
  r.d030_status = ToString(a.status);
  r.dbh_status = ToString(b.status);
  r.d270_status = ToString(c.status);
  const bool fit = b.circle.converged;
  r.dbh_circle_fit_cm = fit ? 100.0 * b.circle.diameter_m : kNan;
  r.circle_rms_cm = fit ? 100.0 * b.circle.rms_m : kNan;
  r.arc_coverage_deg = fit ? b.circle.arc_coverage_deg : kNan;
  const bool chord = b.initial_diameter_cm > 0.0;
  r.dbh_d_tilde_cm = chord ? b.initial_diameter_cm : kNan;
  r.dbh_p_tilde_cm = chord ? b.mean_chord_depth_cm : kNan;
  r.dbh_width_px = chord ? b.chord_width_px : kNan;
  r.distance_m = b.centre_distance_m > 0.0 ? b.centre_distance_m : kNan;
  r.lean_deg = m.orientation.status == MeasureStatus::kOk ? m.lean_deg : kNan;
  r.gravity = ToString(m.gravity.origin);
  r.trunk_pixels = m.trunk.mask.data.empty() ? 0 : m.trunk.mask.Count();
  r.ground_pixels = m.ground_region.mask.data.empty() ? 0 : m.ground_region.mask.Count();
  r.trunk_seed_u = m.trunk.seed.u_px;
  r.trunk_seed_v = m.trunk.seed.v_px;
  r.ground_seed_u = m.ground_region.seed.u_px;
  r.ground_seed_v = m.ground_region.seed.v_px;
  r.time_ms = m.timings.total_ms;
  return r;
}

std::string Num(double v, int digits) {
  if (!std::isfinite(v)) return "";
  std::ostringstream ss;
  ss << std::fixed << std::setprecision(digits) << v;
  return ss.str();
}

json JNum(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

}  // namespace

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

const char* RuleName(AggregateRule rule) {
  return rule == AggregateRule::kMedian ? "median"
         : rule == AggregateRule::kMean ? "mean"
                                        : "minimum";
}

/// Per-frame values of one method, gathered for its tree row.
struct MethodValues {
  std::string method;
  int frames = 0, ok = 0;
  std::vector<double> d030, dbh, d270, lean, straightness;

  void Add(const FrameRow& r) {
    ++frames;
    if (r.status != "ok") return;  // a frame that is not ok never enters a tree's value
    ++ok;
    d030.push_back(r.d030_cm);
    dbh.push_back(r.dbh_cm);
    d270.push_back(r.d270_cm);
    lean.push_back(r.lean_deg);
    straightness.push_back(r.straightness);
  }
  TreeRow Tree(AggregateRule diameter_rule, AggregateRule straightness_rule, double k) const {
    TreeRow t;
    t.method = method;
    t.n_frames = frames;
    t.n_frames_ok = ok;
    t.d030 = AggregateIqr(d030, diameter_rule, k);
    t.dbh = AggregateIqr(dbh, diameter_rule, k);
    t.d270 = AggregateIqr(d270, diameter_rule, k);
    t.lean = AggregateIqr(lean, diameter_rule, k);
    t.straightness = AggregateIqr(straightness, straightness_rule, k);
    t.diameter_rule = RuleName(diameter_rule);
    t.straightness_rule = RuleName(straightness_rule);
    t.quality = ok == 0 ? "no_ok_frames" : ok < 3 ? "few_frames" : "good";
    return t;
  }
};

FrameRow EmptyRow(const std::string& name, const std::string& method) {
  FrameRow r;
  r.frame = name;
  r.method = method;
  r.d030_cm = r.dbh_cm = r.d270_cm = r.straightness = kNan;
  r.dbh_circle_fit_cm = r.circle_rms_cm = r.arc_coverage_deg = kNan;
  r.dbh_d_tilde_cm = r.dbh_p_tilde_cm = r.dbh_width_px = kNan;
  r.distance_m = r.lean_deg = kNan;
  return r;
}

FrameRow RowOf2d(const std::string& name, const Method2dResult& m, bool gravity_given) {
  FrameRow r = EmptyRow(name, "2d");
  r.status = ToString(m.status);
  r.detail = m.status_detail;
  double* values[3] = {&r.d030_cm, &r.dbh_cm, &r.d270_cm};
  std::string* statuses[3] = {&r.d030_status, &r.dbh_status, &r.d270_status};
  for (size_t i = 0; i < 3; ++i) {
    const Section2d& s = m.sections[i];
    *values[i] = s.status == MeasureStatus::kOk ? s.row.diameter_cm : kNan;
    *statuses[i] = ToString(s.status);
    r.section_rows_px[i] = s.row.row;
  }
  r.straightness_status = ToString(m.straightness_status);
  r.straightness = m.straightness_status == MeasureStatus::kOk ? m.straightness : kNan;
  const Row2d& b = m.sections[1].row;
  if (b.first_col >= 0) r.dbh_width_px = b.last_col - b.first_col + 1;
  if (m.stem_distance_m > 0.0) r.distance_m = m.stem_distance_m;
  r.gravity = gravity_given ? "given" : "none";
  r.time_ms = m.time_ms;
  return r;
}

}  // namespace

CaptureMeasurement MeasureCapture(const Capture& capture,
                                  const MeasureOptions& options,
                                  const std::function<void(int, int)>& progress) {
  CaptureMeasurement out;
  const bool run_3d = options.methods != MethodSelection::k2d;
  const bool run_2d = options.methods != MethodSelection::k3d;
  MethodValues values_3d{"3d"}, values_2d{"2d"};
  const int n = static_cast<int>(capture.frames.size());
  for (int i = 0; i < n; ++i) {
    const FrameInfo& f = capture.frames[static_cast<size_t>(i)];
    const std::optional<Eigen::Vector3d> gravity = capture.Gravity(static_cast<size_t>(i));
    try {
      const DepthImage depth = ReadDepthFrame(capture, static_cast<size_t>(i));
      if (run_3d) {
        RgbImage colour;
        std::string colour_problem;
        if (options.frame.grabcut && !f.rgb_path.empty()) {
          try {
            colour = ReadRgbFrame(capture, static_cast<size_t>(i));
          } catch (const CaptureError& e) {
            colour_problem = std::string(e.what()) + "; measured without GrabCut";
          }
        }
        const FrameMeasurement m = MeasureFrame(depth,
                                                capture.info.depth,
                                                gravity,
                                                options.frame,
                                                capture.info.rgb,
                                                colour.empty() ? nullptr : &colour);
        FrameRow row = RowOf(f.name, m);
        if (!colour_problem.empty())
          row.detail = row.detail.empty() ? colour_problem : row.detail + "; " + colour_problem;
        values_3d.Add(row);
        out.frames.push_back(std::move(row));
      }
      if (run_2d) {
        const Method2dResult m =
            MeasureFrame2d(depth, capture.info.depth, gravity, options.method_2d);
        FrameRow row = RowOf2d(f.name, m, gravity.has_value());
        values_2d.Add(row);
        out.frames.push_back(std::move(row));
      }
    } catch (const CaptureError& e) {
      for (const char* method : {"3d", "2d"}) {
        if ((method[0] == '3' && !run_3d) || (method[0] == '2' && !run_2d)) continue;
        FrameRow row = EmptyRow(f.name, method);
        row.status = "unreadable_frame";
        row.detail = e.what();
        out.frames.push_back(std::move(row));
      }
      ++out.num_unreadable;
    }
    if (progress) progress(i + 1, n);
  }
  if (run_3d)
    out.trees.push_back(values_3d.Tree(options.rule, AggregateRule::kMinimum, options.iqr_k));
  if (run_2d)
    out.trees.push_back(
        values_2d.Tree(options.rule_2d, options.rule_2d_straightness, options.iqr_k));
  return out;
}

std::string OptionsToJson(const MeasureOptions& o) {
  const FrameParams& f = o.frame;
  json j;
  j["methods"] = ToString(o.methods);
  j["aggregate"] = {{"rule", RuleName(o.rule)},
                    {"rule_2d", RuleName(o.rule_2d)},
                    {"rule_2d_straightness", RuleName(o.rule_2d_straightness)},
                    {"iqr_k", o.iqr_k}};
  const Method2dParams& m2 = o.method_2d;
  j["method_2d"] = {{"crop_fraction", m2.crop_fraction},
                    {"depth_cutoff_fraction", m2.depth_cutoff_fraction},
                    {"breast_height_m", m2.breast_height_m},
                    {"heights_m", m2.heights_m},
                    {"centre_window_px", m2.centre_window_px},
                    {"min_run_px", m2.min_run_px},
                    {"max_gap_px", m2.max_gap_px},
                    {"reject_cut_runs", m2.reject_cut_runs},
                    {"min_straightness_rows", m2.min_straightness_rows}};
  j["upsample_to_rgb"] = f.upsample_to_rgb;
  j["upsample"] = {{"max_relative_step", f.upsample.max_relative_step},
                   {"min_valid_weight", f.upsample.min_valid_weight}};
  j["min_valid_fraction"] = f.min_valid_fraction;
  j["section_heights_m"] = f.section_heights_m;
  j["grabcut"] = {{"enabled", f.grabcut},
                  {"iterations", f.grabcut_params.iterations},
                  {"max_side_px", f.grabcut_params.max_side_px},
                  {"band_px", f.grabcut_params.band_px}};
  j["normals"] = {{"step_px", f.normals.step_px},
                  {"smooth_radius_px", f.normals.smooth_radius_px},
                  {"max_relative_spread", f.normals.max_relative_spread}};
  j["ground_plane"] = {{"distance_threshold_m", f.ground.distance_threshold_m},
                       {"max_iterations", f.ground.max_iterations},
                       {"max_points", f.ground.max_points},
                       {"min_inliers", f.ground.min_inliers},
                       {"max_tilt_deg", f.ground.max_tilt_deg}};
  const SegmentationParams& s = f.segmentation;
  j["segmentation"] = {{"eps_trunk", s.eps_trunk},
                       {"eps_ground", s.eps_ground},
                       {"seed_window_fraction", s.seed_window_fraction},
                       {"ground_grow_eps", s.ground_grow_eps},
                       {"depth_step_abs_m", s.depth_step_abs_m},
                       {"depth_step_rel", s.depth_step_rel},
                       {"min_height_m", s.min_height_m},
                       {"min_trunk_span_m", s.min_trunk_span_m},
                       {"min_trunk_like_fraction", s.min_trunk_like_fraction},
                       {"max_seed_attempts", s.max_seed_attempts},
                       {"min_region_pixels", s.min_region_pixels}};
  const OrientationParams& r = f.orientation;
  j["orientation"] = {{"stripes_bottom_m", r.stripes_bottom_m},
                      {"stripe_height_m", r.stripe_height_m},
                      {"num_stripes", r.num_stripes},
                      {"min_points_per_stripe", r.min_points_per_stripe},
                      {"breast_height_m", r.breast_height_m},
                      {"max_stripe_disagreement_deg", r.max_stripe_disagreement_deg},
                      {"max_lean_deg", r.max_lean_deg}};
  const SectionParams& c = f.section;
  j["section"] = {{"model", ToString(c.model)},
                  {"align_to_trunk", c.align_to_trunk},
                  {"band_half_height_m", c.band_half_height_m},
                  {"min_scanlines", c.min_scanlines},
                  {"min_points", c.min_points},
                  {"min_arc_coverage_deg", c.min_arc_coverage_deg},
                  {"fit_tolerance_abs_cm", c.fit_tolerance_abs_cm},
                  {"fit_tolerance_rel", c.fit_tolerance_rel},
                  {"fit_tolerance_sigmas", c.fit_tolerance_sigmas},
                  {"fit_tolerance_max_rel", c.fit_tolerance_max_rel},
                  {"max_outlier_fraction", c.max_outlier_fraction},
                  {"width", ToString(c.width)},
                  {"edge_window_pitches", c.edge_window_pitches},
                  {"edge_window_max_half_height_m", c.edge_window_max_half_height_m},
                  {"max_circle_points", c.max_circle_points},
                  {"circle_loss_scale_m", c.circle.loss_scale_m},
                  {"circle_max_iterations", c.circle.max_iterations}};
  return j.dump(2);
}

void WriteMeasurement(const std::string& dir,
                      const std::string& capture_path,
                      const CaptureMeasurement& m,
                      const MeasureOptions& options) {
  std::ostringstream frames;
  frames << "frame,tree_id,method,status,d030_cm,dbh_cm,d270_cm,straightness,dbh_circle_fit_cm,"
            "circle_rms_cm,arc_coverage_deg,distance_m,lean_deg,d030_status,dbh_status,"
            "d270_status,straightness_status,dbh_d_tilde_cm,dbh_p_tilde_cm,dbh_width_px,gravity,"
            "time_ms,detail\n";
  json jframes = json::array();
  for (const FrameRow& r : m.frames) {
    frames << detail::CsvField(r.frame) << ',' << r.tree_id << ',' << r.method << ',' << r.status
           << ',' << Num(r.d030_cm, 2) << ',' << Num(r.dbh_cm, 2) << ',' << Num(r.d270_cm, 2) << ','
           << Num(r.straightness, 4) << ',' << Num(r.dbh_circle_fit_cm, 2) << ','
           << Num(r.circle_rms_cm, 3) << ',' << Num(r.arc_coverage_deg, 1) << ','
           << Num(r.distance_m, 3) << ',' << Num(r.lean_deg, 2) << ',' << r.d030_status << ','
           << r.dbh_status << ',' << r.d270_status << ',' << r.straightness_status << ','
           << Num(r.dbh_d_tilde_cm, 3) << ',' << Num(r.dbh_p_tilde_cm, 3) << ','
           << Num(r.dbh_width_px, 2) << ',' << r.gravity << ',' << Num(r.time_ms, 1) << ','
           << detail::CsvField(r.detail) << '\n';
    jframes.push_back({{"frame", r.frame},
                       {"tree_id", r.tree_id},
                       {"method", r.method},
                       {"status", r.status},
                       {"detail", r.detail},
                       {"d030_cm", JNum(r.d030_cm)},
                       {"dbh_cm", JNum(r.dbh_cm)},
                       {"d270_cm", JNum(r.d270_cm)},
                       {"straightness", JNum(r.straightness)},
                       {"straightness_status", r.straightness_status},
                       {"section_rows_px", r.section_rows_px},
                       {"d030_status", r.d030_status},
                       {"dbh_status", r.dbh_status},
                       {"d270_status", r.d270_status},
                       {"dbh_circle_fit_cm", JNum(r.dbh_circle_fit_cm)},
                       {"circle_rms_cm", JNum(r.circle_rms_cm)},
                       {"arc_coverage_deg", JNum(r.arc_coverage_deg)},
                       {"dbh_d_tilde_cm", JNum(r.dbh_d_tilde_cm)},
                       {"dbh_p_tilde_cm", JNum(r.dbh_p_tilde_cm)},
                       {"dbh_width_px", JNum(r.dbh_width_px)},
                       {"distance_m", JNum(r.distance_m)},
                       {"lean_deg", JNum(r.lean_deg)},
                       {"gravity", r.gravity},
                       {"trunk_pixels", r.trunk_pixels},
                       {"ground_pixels", r.ground_pixels},
                       {"trunk_seed_px", {r.trunk_seed_u, r.trunk_seed_v}},
                       {"ground_seed_px", {r.ground_seed_u, r.ground_seed_v}},
                       {"time_ms", r.time_ms}});
  }
  std::ostringstream trees;
  trees << "tree_id,method,n_frames,n_frames_ok,d030_cm,dbh_cm,d270_cm,straightness_2d,"
           "straightness_3d,lean_deg,quality,diameter_rule,straightness_rule,d030_n_used,d030_n_"
           "dropped,dbh_n_used,"
           "dbh_n_dropped,d270_n_used,d270_n_dropped,straightness_n_used,straightness_n_dropped,"
           "dbh_spread_cm,straightness_spread\n";
  json jtrees = json::array();
  for (const TreeRow& t : m.trees) {
    trees << t.tree_id << ',' << t.method << ',' << t.n_frames << ',' << t.n_frames_ok << ','
          << Num(t.d030.value, 2) << ',' << Num(t.dbh.value, 2) << ',' << Num(t.d270.value, 2)
          << ',' << Num(t.method == "2d" ? t.straightness.value : kNan, 4) << ','
          << Num(t.method == "3d" ? t.straightness.value : kNan, 4) << ',' << Num(t.lean.value, 2)
          << ',' << t.quality << ',' << t.diameter_rule << ',' << t.straightness_rule;
    for (const Aggregate* a : {&t.d030, &t.dbh, &t.d270, &t.straightness})
      trees << ',' << a->num_used << ',' << a->num_dropped;
    trees << ',' << Num(t.dbh.num_used > 0 ? t.dbh.spread : kNan, 2) << ','
          << Num(t.straightness.num_used > 0 ? t.straightness.spread : kNan, 4) << '\n';
    auto agg = [](const Aggregate& a) {
      return json{{"value", JNum(a.value)},
                  {"n_used", a.num_used},
                  {"n_dropped", a.num_dropped},
                  {"spread", a.num_used > 0 ? JNum(a.spread) : json(nullptr)},
                  {"q1", a.num_input > 0 ? JNum(a.q1) : json(nullptr)},
                  {"q3", a.num_input > 0 ? JNum(a.q3) : json(nullptr)}};
    };
    jtrees.push_back({{"tree_id", t.tree_id},
                      {"method", t.method},
                      {"n_frames", t.n_frames},
                      {"n_frames_ok", t.n_frames_ok},
                      {"d030_cm", agg(t.d030)},
                      {"dbh_cm", agg(t.dbh)},
                      {"d270_cm", agg(t.d270)},
                      {"straightness", agg(t.straightness)},
                      {"lean_deg", agg(t.lean)},
                      {"diameter_rule", t.diameter_rule},
                      {"straightness_rule", t.straightness_rule},
                      {"quality", t.quality}});
  }
  json results;
  results["capture"] = capture_path;
  results["parameters"] = json::parse(OptionsToJson(options));
  results["frames"] = jframes;
  results["trees"] = jtrees;
  results["num_unreadable_frames"] = m.num_unreadable;
  const std::filesystem::path d(dir);
  WriteFileAtomic((d / "frames.csv").string(), frames.str());
  WriteFileAtomic((d / "trees.csv").string(), trees.str());
  WriteFileAtomic((d / "results.json").string(), results.dump(2) + "\n");
}

}  // namespace forsense3d
