#include "forsense3d/pipeline/measure_capture.hpp"

#include <cmath>
#include <stdexcept>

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
  if (m.orientation.status == MeasureStatus::kOk) r.lean_deg = m.lean_deg;
  if (m.form.status != MeasureStatus::kNotRun) r.straightness_status = m.form.status;
  if (m.form.status == MeasureStatus::kOk) {
    r.straightness = m.form.straightness;
    r.max_sagitta_cm = 100.0 * m.form.max_sagitta_m;
    r.sweep_cm_per_m = m.form.sweep_cm_per_m;
    r.sweep_direction = m.form.sweep_direction;
  }
  r.gravity = m.gravity.origin;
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
  if (m.straightness_status == MeasureStatus::kOk) r.straightness = m.straightness;
  const Row2d& b = m.sections[kBreastHeightSection].row;
  if (b.first_col >= 0) r.dbh_width_px = b.last_col - b.first_col + 1;
  if (m.stem_distance_m > 0.0) r.distance_m = m.stem_distance_m;
  r.gravity = gravity_given ? GravityOrigin::kGiven : GravityOrigin::kNone;
  r.time_ms = m.time_ms;
  return r;
}

/// Per-frame values of one method, gathered for its tree row.
struct MethodValues {
  Method method = Method::k3d;
  int frames = 0, ok = 0;
  std::array<std::vector<double>, kNumHeights> diameters;
  std::vector<double> lean, straightness;

  void Add(const FrameRow& r) {
    ++frames;
    if (!r.ok()) return;  // a frame that is not ok never enters a tree's value
    ++ok;
    for (size_t h = 0; h < kNumHeights; ++h) diameters[h].push_back(r.diameter_cm[h]);
    lean.push_back(r.lean_deg);
    straightness.push_back(r.straightness);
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
    t.diameter_rule = diameter_rule;
    t.straightness_rule = straightness_rule;
    t.quality = QualityOf(ok);
    return t;
  }
};

/// The row of a frame that could not be read.
FrameRow UnreadableRow(const std::string& name, Method method, const std::string& why) {
  FrameRow r;
  r.frame = name;
  r.method = method;
  r.status = MeasureStatus::kUnreadableFrame;
  r.detail = why;
  return r;
}

/// The point-cloud row of frame `i`, with its colour image for GrabCut when asked for.
FrameRow Measure3d(const Capture& capture,
                   size_t i,
                   const DepthImage& depth,
                   const MeasureOptions& options) {
  const FrameInfo& f = capture.frames[i];
  RgbImage colour;
  std::string colour_problem;
  if (options.frame.grabcut && !f.rgb_path.empty()) {
    try {
      colour = ReadRgbFrame(capture, i);
    } catch (const CaptureError& e) {
      colour_problem = std::string(e.what()) + "; measured without GrabCut";
    }
  }
  const FrameMeasurement m = MeasureFrame(depth,
                                          capture.info.depth,
                                          capture.Gravity(i),
                                          options.frame,
                                          capture.info.rgb,
                                          colour.empty() ? nullptr : &colour);
  FrameRow row = RowOf3d(f.name, m);
  if (!colour_problem.empty())
    row.detail = row.detail.empty() ? colour_problem : row.detail + "; " + colour_problem;
  return row;
}

}  // namespace

CaptureMeasurement MeasureCapture(const Capture& capture,
                                  const MeasureOptions& options,
                                  const std::function<void(int, int)>& progress) {
  CaptureMeasurement out;
  const bool run_3d = options.methods != MethodSelection::k2d;
  const bool run_2d = options.methods != MethodSelection::k3d;
  MethodValues values_3d{Method::k3d}, values_2d{Method::k2d};
  const int n = static_cast<int>(capture.frames.size());
  for (int i = 0; i < n; ++i) {
    const size_t index = static_cast<size_t>(i);
    const FrameInfo& f = capture.frames[index];
    try {
      const DepthImage depth = ReadDepthFrame(capture, index);
      if (run_3d) {
        FrameRow row = Measure3d(capture, index, depth, options);
        values_3d.Add(row);
        out.frames.push_back(std::move(row));
      }
      if (run_2d) {
        const std::optional<Eigen::Vector3d> gravity = capture.Gravity(index);
        const Method2dResult m =
            MeasureFrame2d(depth, capture.info.depth, gravity, options.method_2d);
        FrameRow row = RowOf2d(f.name, m, gravity.has_value());
        values_2d.Add(row);
        out.frames.push_back(std::move(row));
      }
    } catch (const CaptureError& e) {
      if (run_3d) out.frames.push_back(UnreadableRow(f.name, Method::k3d, e.what()));
      if (run_2d) out.frames.push_back(UnreadableRow(f.name, Method::k2d, e.what()));
      ++out.num_unreadable;
    }
    if (progress) progress(i + 1, n);
  }
  if (run_3d) out.trees.push_back(values_3d.Tree(options.rule, options.rule, options.iqr_k));
  if (run_2d)
    out.trees.push_back(
        values_2d.Tree(options.rule_2d, options.rule_2d_straightness, options.iqr_k));
  return out;
}

}  // namespace forsense3d
