// profile.png: one frame's stem profile against height (VTK charts, offscreen). Left, the
// diameter of every section (chord + LUT) and the taper bucking and volume use; middle and
// right, the section centres' offsets from the straight line of the straightness measure
// (ForSense paper, Eq. 2, in 3D), across the view and towards the camera, with the smoothed
// centre line and the MD point; the bucking plan's cuts as horizontal lines in all three.
#include <vtkAxis.h>
#include <vtkChartLegend.h>
#include <vtkChartMatrix.h>
#include <vtkChartXY.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkFloatArray.h>
#include <vtkPlot.h>
#include <vtkPlotPoints.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>
#include <vtkVector.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "forsense3d/viz/frame_pictures.hpp"
#include "vtk_util.hpp"

namespace forsense3d::viz {
namespace {

constexpr unsigned char kSection[3] = {176, 112, 48};   // ok sections
constexpr unsigned char kBridged[3] = {150, 150, 160};  // the taper, gaps bridged
constexpr unsigned char kAcross[3] = {0, 130, 200};
constexpr unsigned char kTowards[3] = {200, 90, 0};
constexpr unsigned char kSmooth[3] = {20, 20, 20};
constexpr unsigned char kLine[3] = {255, 0, 255};  // the straight line (offset 0)
constexpr unsigned char kMd[3] = {255, 40, 40};
constexpr unsigned char kCut[3] = {60, 160, 60};
constexpr unsigned char kFailed[3] = {200, 200, 200};

/// Series of (x, height) points: the chart's x is the value, y the height.
void AddSeries(vtkChartXY* chart,
               int type,
               const std::vector<Eigen::Vector2d>& xy,
               const std::string& label,
               const unsigned char rgb[3],
               float width,
               bool in_legend = true) {
  detail::AddSeries(chart, type, xy, label, rgb, width, 6.0f, in_legend);
}

void Titles(vtkChartXY* c, const std::string& title, const std::string& x) {
  c->SetTitle(title);
  c->GetTitleProperties()->SetFontSize(15);
  c->GetAxis(vtkAxis::BOTTOM)->SetTitle(x);
  c->GetAxis(vtkAxis::LEFT)->SetTitle("height along the stem (m)");
  c->SetShowLegend(true);
}

void FixRange(vtkChartXY* c, int axis, double lo, double hi) {
  c->GetAxis(axis)->SetBehavior(vtkAxis::FIXED);
  c->GetAxis(axis)->SetRange(lo, hi);
}

}  // namespace

ProfileReference StraightReference(const StemProfile& profile, const StemForm& form) {
  ProfileReference ref;
  if (form.status == MeasureStatus::kOk && form.centre_line_in_stem.size() >= 2) {
    ref.point_in_stem = form.centre_line_in_stem.front();
    ref.direction_in_stem =
        (form.centre_line_in_stem.back() - form.centre_line_in_stem.front()).normalized();
    ref.is_form_line = true;
    ref.ok = true;
    return ref;
  }
  // Without a form: the least-squares line of the ok centres against height.
  double n = 0, sh = 0, shh = 0;
  Eigen::Vector3d sc = Eigen::Vector3d::Zero(), shc = Eigen::Vector3d::Zero();
  for (const ProfileSection& s : profile.sections) {
    if (s.status != MeasureStatus::kOk) continue;
    n += 1, sh += s.height_m, shh += s.height_m * s.height_m;
    sc += s.centre_in_stem, shc += s.height_m * s.centre_in_stem;
  }
  const double det = n * shh - sh * sh;
  if (n < 2 || !(det > 1e-12)) return ref;
  const Eigen::Vector3d slope = (n * shc - sh * sc) / det;  // d centre / d height
  const Eigen::Vector3d at0 = (sc - slope * sh) / n;
  ref.point_in_stem = at0;
  ref.direction_in_stem = slope.normalized();
  ref.ok = slope.norm() > 0.0;
  return ref;
}

Eigen::Vector3d OffsetFromReference(const ProfileReference& ref, const Eigen::Vector3d& c) {
  const Eigen::Vector3d d = c - ref.point_in_stem;
  return d - d.dot(ref.direction_in_stem) * ref.direction_in_stem;
}

namespace {

/// The three charts side by side: the diameters, the offsets across and towards.
struct ProfileCharts {
  vtkChartXY* dia = nullptr;
  vtkChartXY* across = nullptr;
  vtkChartXY* towards = nullptr;
};

/// The ranges drawn: diameters (cm) and heights (m).
struct ProfileRanges {
  double d_lo = HUGE_VAL, d_hi = -HUGE_VAL, d_pad = 1.0, h_lo = HUGE_VAL, h_hi = -HUGE_VAL;
};

/// Diameters, and the failed sections' heights at the left edge; the taper the bucking uses.
ProfileRanges DrawDiameters(vtkChartXY* dia, const FrameMeasurement& m) {
  ProfileRanges r;
  std::vector<Eigen::Vector2d> d_ok, failed, taper;
  for (const ProfileSection& s : m.profile.sections) {
    r.h_lo = std::min(r.h_lo, s.height_m), r.h_hi = std::max(r.h_hi, s.height_m);
    if (s.status != MeasureStatus::kOk) continue;
    d_ok.emplace_back(100.0 * s.diameter_m, s.height_m);
    r.d_lo = std::min(r.d_lo, 100.0 * s.diameter_m),
    r.d_hi = std::max(r.d_hi, 100.0 * s.diameter_m);
  }
  r.d_pad = std::max(1.0, 0.15 * (r.d_hi - r.d_lo));
  r.d_lo -= r.d_pad, r.d_hi += r.d_pad;
  for (const ProfileSection& s : m.profile.sections)
    if (s.status != MeasureStatus::kOk) failed.emplace_back(r.d_lo + 0.05 * r.d_pad, s.height_m);
  for (size_t k = 0; k < m.taper.heights_m.size(); ++k)
    if (m.taper.diameters_m[k] > 0.0)
      taper.emplace_back(100.0 * m.taper.diameters_m[k], m.taper.heights_m[k]);
  AddSeries(dia, vtkChart::LINE, taper, "taper (gaps bridged)", kBridged, 2.0f);
  AddSeries(dia, vtkChart::POINTS, d_ok, "section, chord + LUT", kSection, 2.0f);
  AddSeries(dia, vtkChart::POINTS, failed, "section not measured", kFailed, 2.0f);
  return r;
}

/// Centre offsets from the straight line, in cm: across (stem x, right positive) and towards
/// the camera (-stem z), the smoothed centre line and the MD point; the offsets' half range.
double DrawOffsets(const ProfileCharts& c,
                   const FrameMeasurement& m,
                   const ProfileReference& ref,
                   const ProfileRanges& r) {
  const StemForm& form = m.form;
  std::vector<Eigen::Vector2d> ax, tz, ax_s, tz_s;
  double o_lim = 0.5;
  for (const ProfileSection& s : m.profile.sections) {
    if (s.status != MeasureStatus::kOk || !ref.ok) continue;
    const Eigen::Vector3d o = 100.0 * OffsetFromReference(ref, s.centre_in_stem);
    ax.emplace_back(o.x(), s.height_m);
    tz.emplace_back(-o.z(), s.height_m);
    o_lim = std::max({o_lim, std::abs(o.x()), std::abs(o.z())});
  }
  for (size_t k = 0; k < form.centre_line_in_stem.size() && ref.ok; ++k) {
    const Eigen::Vector3d o = 100.0 * OffsetFromReference(ref, form.centre_line_in_stem[k]);
    ax_s.emplace_back(o.x(), form.heights_m[k]);
    tz_s.emplace_back(-o.z(), form.heights_m[k]);
  }
  const char* ref_name = ref.is_form_line ? "straight line 0.3-2.7 m" : "least-squares line";
  for (auto* chart : {c.across, c.towards})
    AddSeries(chart, vtkChart::LINE, {{0.0, r.h_lo}, {0.0, r.h_hi}}, ref_name, kLine, 2.0f);
  AddSeries(c.across, vtkChart::POINTS, ax, "section centre", kAcross, 2.0f);
  AddSeries(c.towards, vtkChart::POINTS, tz, "section centre", kTowards, 2.0f);
  AddSeries(c.across, vtkChart::LINE, ax_s, "smoothed centre line", kSmooth, 2.5f);
  AddSeries(c.towards, vtkChart::LINE, tz_s, "smoothed centre line", kSmooth, 2.5f);
  if (form.status == MeasureStatus::kOk && form.md_index >= 0 &&
      form.md_index < static_cast<int>(ax_s.size())) {
    char label[96];
    std::snprintf(
        label, sizeof(label), "MD %.2f cm at %.2f m", 100.0 * form.max_sagitta_m, form.md_height_m);
    const size_t k = static_cast<size_t>(form.md_index);
    AddSeries(c.across, vtkChart::POINTS, {ax_s[k]}, label, kMd, 4.0f);
    AddSeries(c.towards, vtkChart::POINTS, {tz_s[k]}, label, kMd, 4.0f);
  }
  return 1.25 * o_lim;
}

/// The plan's cuts: a line at each log's butt and cut height, across every chart; the top
/// height widened to the last cut.
void DrawCuts(const ProfileCharts& c, const BuckingPlan& plan, double o_lim, ProfileRanges* r) {
  for (const BuckedLog& l : plan.logs) {
    char label[96];
    std::snprintf(label, sizeof(label), "%s %.2f-%.2f m", l.product_name.c_str(), l.from_m, l.to_m);
    bool first = true;
    for (const double h : {l.from_m, l.cut_m}) {
      AddSeries(c.dia, vtkChart::LINE, {{r->d_lo, h}, {r->d_hi, h}}, label, kCut, 1.5f, first);
      AddSeries(c.across, vtkChart::LINE, {{-o_lim, h}, {o_lim, h}}, label, kCut, 1.5f, false);
      AddSeries(c.towards, vtkChart::LINE, {{-o_lim, h}, {o_lim, h}}, label, kCut, 1.5f, false);
      first = false;
    }
    r->h_hi = std::max(r->h_hi, l.cut_m);
  }
}

/// The three charts' titles: the sections, the straightness, the bucking plan.
void TitleCharts(const ProfileCharts& c,
                 const FrameMeasurement& m,
                 const BuckingPlan* plan,
                 const std::string& title) {
  const StemForm& form = m.form;
  char line[160];
  std::snprintf(line,
                sizeof(line),
                "%s: %d of %zu sections ok, top %.2f m",
                title.c_str(),
                m.profile.num_ok,
                m.profile.sections.size(),
                m.profile.top_height_m);
  Titles(c.dia, line, "diameter (cm)");
  if (form.status == MeasureStatus::kOk)
    std::snprintf(line,
                  sizeof(line),
                  "straightness %.3f, sweep %.2f cm/m (%s)",
                  form.straightness,
                  form.sweep_cm_per_m,
                  ToString(form.sweep_direction));
  else
    std::snprintf(line, sizeof(line), "straightness: %s", ToString(form.status));
  Titles(c.across, line, "centre offset across the view, + right (cm)");
  if (plan && plan->status == MeasureStatus::kOk)
    std::snprintf(line,
                  sizeof(line),
                  "bucking: %zu log%s, value %.2f",
                  plan->logs.size(),
                  plan->logs.size() == 1 ? "" : "s",
                  plan->total_value);
  else
    std::snprintf(line, sizeof(line), "no bucking plan");
  Titles(c.towards, line, "centre offset towards the camera (cm)");
}

}  // namespace

bool WriteProfilePng(const FrameMeasurement& m,
                     const BuckingPlan* plan,
                     const std::string& title,
                     const std::string& path,
                     const FramePicturesParams& params) {
  if (m.profile.num_ok == 0) return false;
  const ProfileReference ref = StraightReference(m.profile, m.form);
  vtkNew<vtkContextView> view;
  view->GetRenderer()->SetBackground(1.0, 1.0, 1.0);
  view->GetRenderWindow()->SetOffScreenRendering(1);
  view->GetRenderWindow()->SetInteractor(nullptr);  // as in arcs.cpp: none offscreen
  view->GetRenderWindow()->SetSize(params.profile_width_px, params.profile_height_px);
  vtkNew<vtkChartMatrix> matrix;
  matrix->SetSize(vtkVector2i(3, 1));
  matrix->SetGutter(vtkVector2f(70.0f, 60.0f));
  view->GetScene()->AddItem(matrix);
  ProfileCharts c;
  c.dia = vtkChartXY::SafeDownCast(matrix->GetChart(vtkVector2i(0, 0)));
  c.across = vtkChartXY::SafeDownCast(matrix->GetChart(vtkVector2i(1, 0)));
  c.towards = vtkChartXY::SafeDownCast(matrix->GetChart(vtkVector2i(2, 0)));
  ProfileRanges r = DrawDiameters(c.dia, m);
  const double o_lim = DrawOffsets(c, m, ref, r);
  if (plan && plan->status == MeasureStatus::kOk) DrawCuts(c, *plan, o_lim, &r);
  const double h_pad = 0.05 * std::max(0.5, r.h_hi - r.h_lo);
  for (auto* chart : {c.dia, c.across, c.towards})
    FixRange(chart, vtkAxis::LEFT, r.h_lo - h_pad, r.h_hi + h_pad);
  FixRange(c.dia, vtkAxis::BOTTOM, r.d_lo, r.d_hi);
  FixRange(c.across, vtkAxis::BOTTOM, -o_lim, o_lim);
  FixRange(c.towards, vtkAxis::BOTTOM, -o_lim, o_lim);
  TitleCharts(c, m, plan, title);
  view->GetRenderWindow()->Render();
  detail::WriteWindowPng(view->GetRenderWindow(), path);
  return true;
}

}  // namespace forsense3d::viz
