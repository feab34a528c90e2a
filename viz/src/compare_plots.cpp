#include "forsense3d/viz/compare_plots.hpp"

#include <vtkAxis.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkDoubleArray.h>
#include <vtkFloatArray.h>
#include <vtkPen.h>
#include <vtkPlot.h>
#include <vtkPlotPoints.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkStringArray.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>

#include "forsense3d/core/robust_stats.hpp"
#include "forsense3d/eval/bins.hpp"
#include "vtk_util.hpp"

namespace forsense3d::viz {
namespace {

using Points = std::vector<Eigen::Vector2d>;

const unsigned char kMethodColour[2][3] = {{230, 120, 20}, {30, 90, 200}};  // 2d, 3d
const unsigned char kGrey[3] = {90, 90, 90};
const unsigned char kLight[3] = {170, 170, 170};

const unsigned char* MethodColour(Method method) {
  return method == Method::k2d ? kMethodColour[0] : kMethodColour[1];
}

/// A line through `xy` in `rgb` (detail::AddSeries).
void Line(vtkChartXY* chart,
          const Points& xy,
          const std::string& label,
          const unsigned char rgb[3],
          float width,
          bool in_legend = true) {
  detail::AddSeries(chart, vtkChart::LINE, xy, label, rgb, width, 0.0f, in_legend);
}

/// Circles of 6 px at `xy` in `rgb`.
void Dots(vtkChartXY* chart,
          const Points& xy,
          const std::string& label,
          const unsigned char rgb[3],
          float width,
          bool in_legend = true) {
  detail::AddSeries(chart, vtkChart::POINTS, xy, label, rgb, width, 6.0f, in_legend);
}

struct Chart {
  vtkNew<vtkContextView> view;
  vtkNew<vtkChartXY> chart;
  Chart(const ComparePlotsParams& p,
        const std::string& title,
        const std::string& x,
        const std::string& y) {
    view->GetRenderer()->SetBackground(1.0, 1.0, 1.0);
    view->GetRenderWindow()->SetOffScreenRendering(1);
    // No interactor: offscreen there is nothing to interact with, and its X initialisation
    // races with other windows' connections (a crash seen under parallel runs).
    view->GetRenderWindow()->SetInteractor(nullptr);
    view->GetRenderWindow()->SetSize(p.width_px, p.height_px);
    view->GetScene()->AddItem(chart);
    chart->SetTitle(title);
    chart->GetTitleProperties()->SetFontSize(18);
    chart->GetAxis(vtkAxis::BOTTOM)->SetTitle(x);
    chart->GetAxis(vtkAxis::LEFT)->SetTitle(y);
    chart->SetShowLegend(true);
  }
  void Range(double x0, double x1, double y0, double y1) {
    chart->GetAxis(vtkAxis::BOTTOM)->SetBehavior(vtkAxis::FIXED);
    chart->GetAxis(vtkAxis::LEFT)->SetBehavior(vtkAxis::FIXED);
    chart->GetAxis(vtkAxis::BOTTOM)->SetRange(x0, x1);
    chart->GetAxis(vtkAxis::LEFT)->SetRange(y0, y1);
  }
  void Write(const std::string& path) {
    view->GetRenderWindow()->Render();
    detail::WriteWindowPng(view->GetRenderWindow(), path);
  }
};

std::string FileTag(Quantity q) {
  return q == Quantity::kD030   ? "d030"
         : q == Quantity::kDbh  ? "dbh"
         : q == Quantity::kD270 ? "d270"
                                : "straightness";
}

}  // namespace

void ComparePlotsParams::Check() const {
  if (width_px < 200 || height_px < 150)
    throw std::invalid_argument("ComparePlotsParams: plots must be at least 200 x 150 px");
}

namespace {

/// Each method's (truth, estimate) pairs of quantity `q` at frame level, and the truth's range.
struct QuantityPairs {
  std::map<Method, Points> pairs;
  double lo = 1e9, hi = -1e9;
  int n = 0;
};

QuantityPairs PairsOf(const Comparison& c, Quantity q) {
  QuantityPairs out;
  for (const MatchedValue& v : c.frame_values)
    if (v.quantity == q && std::isfinite(v.estimate) && std::isfinite(v.truth)) {
      out.pairs[v.method].emplace_back(v.truth, v.estimate);
      out.lo = std::min({out.lo, v.truth}), out.hi = std::max({out.hi, v.truth});
    }
  for (const auto& [m, p] : out.pairs) out.n += static_cast<int>(p.size());
  return out;
}

std::string CountedLabel(Method m, const Points& p) {
  return ToString(m) + (" (" + std::to_string(p.size()) + ")");
}

/// Estimate against truth, with 1:1 and +/-5% (Xiang et al. 2025, Fig. 8b).
PlotInfo WriteScatter(const QuantityPairs& qp,
                      Quantity q,
                      const std::string& path,
                      const ComparePlotsParams& params) {
  const bool diameter = IsDiameter(q);
  const std::string label = Label(q), unit = diameter ? " (cm)" : "";
  const std::string title = label + ": estimate against truth, frame level";
  Chart ch(params, title, "true " + label + unit, "estimated " + label + unit);
  const double pad = 0.08 * std::max(qp.hi - qp.lo, diameter ? 5.0 : 0.1);
  const double a = qp.lo - pad, b = qp.hi + pad;
  Line(ch.chart, {{a, a}, {b, b}}, "1:1", kGrey, 2.0f);
  if (diameter) {
    Line(ch.chart, {{a, 1.05 * a}, {b, 1.05 * b}}, "+/-5%", kLight, 1.5f);
    Line(ch.chart, {{a, 0.95 * a}, {b, 0.95 * b}}, "-5%", kLight, 1.5f, false);
  }
  for (const auto& [m, p] : qp.pairs) Dots(ch.chart, p, CountedLabel(m, p), MethodColour(m), 1.0f);
  // The estimates may run far off; keep the truth range readable, clip the rest.
  ch.Range(a, b, a - (b - a) * 0.25, b + (b - a) * 0.25);
  ch.Write(path);
  return {path, title, qp.n};
}

/// Bland-Altman: difference against mean, with each method's bias and 1.96 SD limits.
PlotInfo WriteBlandAltman(const QuantityPairs& qp,
                          Quantity q,
                          const std::string& path,
                          const ComparePlotsParams& params) {
  const std::string label = Label(q), unit = IsDiameter(q) ? " (cm)" : "";
  const std::string title = label + ": Bland-Altman, frame level";
  Chart ch(params, title, "mean of estimate and truth" + unit, "estimate - truth" + unit);
  double x0 = 1e9, x1 = -1e9;
  std::map<Method, Points> ba;
  for (const auto& [m, p] : qp.pairs)
    for (const Eigen::Vector2d& te : p) {
      const double t = te.x(), e = te.y();
      ba[m].emplace_back(0.5 * (t + e), e - t);
      x0 = std::min(x0, 0.5 * (t + e)), x1 = std::max(x1, 0.5 * (t + e));
    }
  for (const auto& [m, p] : ba) {
    double mean = 0.0, ss = 0.0;
    for (const Eigen::Vector2d& d : p) mean += d.y();
    mean /= static_cast<double>(p.size());
    for (const Eigen::Vector2d& d : p) ss += (d.y() - mean) * (d.y() - mean);
    const double sd = p.size() > 1 ? std::sqrt(ss / static_cast<double>(p.size() - 1)) : 0.0;
    char text[96];
    std::snprintf(
        text, sizeof(text), "%s bias %+.2f, limits +/-%.2f", ToString(m), mean, 1.96 * sd);
    const unsigned char* col = MethodColour(m);
    Dots(ch.chart, p, CountedLabel(m, p), col, 1.0f);
    Line(ch.chart, {{x0, mean}, {x1, mean}}, text, col, 2.0f);
    Line(ch.chart, {{x0, mean + 1.96 * sd}, {x1, mean + 1.96 * sd}}, "", col, 1.0f, false);
    Line(ch.chart, {{x0, mean - 1.96 * sd}, {x1, mean - 1.96 * sd}}, "", col, 1.0f, false);
  }
  ch.Write(path);
  return {path, title, qp.n};
}

/// A box of `e` at x (half width `width`): the quartiles, the median, whiskers to the last
/// value within 1.5 IQR and the values beyond as points. The whiskers' range widens [y0, y1].
void DrawBox(Chart& ch,
             const std::vector<double>& e,
             double x,
             double width,
             const unsigned char* col,
             const std::string& label,
             double* y0,
             double* y1) {
  const Quartiles box = QuartilesOfFinite(e);
  const double q1 = box.q1, q2 = box.median, q3 = box.q3;
  const double iqr = q3 - q1;
  double w_lo = q1, w_hi = q3;
  Points outliers;
  for (double v : e) {
    if (v >= q1 - 1.5 * iqr) w_lo = std::min(w_lo, v);
    if (v <= q3 + 1.5 * iqr) w_hi = std::max(w_hi, v);
    if (v < q1 - 1.5 * iqr || v > q3 + 1.5 * iqr) outliers.emplace_back(x, v);
  }
  *y0 = std::min(*y0, w_lo), *y1 = std::max(*y1, w_hi);
  Line(ch.chart,
       {{x - width, q1}, {x + width, q1}, {x + width, q3}, {x - width, q3}, {x - width, q1}},
       label,
       col,
       2.0f,
       !label.empty());
  Line(ch.chart, {{x - width, q2}, {x + width, q2}}, "", col, 3.0f, false);
  Line(ch.chart, {{x, q3}, {x, w_hi}}, "", col, 1.5f, false);
  Line(ch.chart, {{x, q1}, {x, w_lo}}, "", col, 1.5f, false);
  if (!outliers.empty()) Dots(ch.chart, outliers, "", col, 1.0f, false);
}

/// Error boxes of a diameter per distance or per tilt bin, each method side by side (Xiang et
/// al. 2025, Fig. 10); none when no bin has a value.
std::optional<PlotInfo> WriteErrorBoxes(const Comparison& c,
                                        Quantity q,
                                        BinGroup group,
                                        const std::set<Method>& methods,
                                        const std::string& path,
                                        const ComparePlotsParams& params) {
  const bool by_distance = group == BinGroup::kDistance;
  std::map<std::string, std::map<Method, std::vector<double>>> errors;  // bin, method
  for (const MatchedValue& v : c.frame_values)
    if (v.quantity == q && std::isfinite(v.estimate) && std::isfinite(v.truth))
      errors[by_distance ? DistanceBin(v.distance_m) : TiltBin(v.tilt_deg)][v.method].push_back(
          v.estimate - v.truth);
  std::vector<std::string> bins;
  for (const auto& [b, _] : errors) bins.push_back(b);
  std::sort(bins.begin(), bins.end(), BinLess);
  const std::string title =
      std::string(Label(q)) + ": error per " + ToString(group) + " bin, frame level";
  Chart ch(params,
           title,
           by_distance ? "distance from the stem axis (m)" : "camera tilt from level (deg)",
           "estimate - truth (cm)");
  int drawn = 0;
  double y0 = 0.0, y1 = 0.0;
  std::set<Method> in_legend;
  const double width = 0.32 / static_cast<double>(std::max<size_t>(1, methods.size()));
  for (size_t i = 0; i < bins.size(); ++i) {
    size_t j = 0;
    for (Method m : methods) {
      const auto it = errors[bins[i]].find(m);
      const double x =
          static_cast<double>(i) +
          (static_cast<double>(j) - 0.5 * static_cast<double>(methods.size() - 1)) * 2.2 * width;
      ++j;
      if (it == errors[bins[i]].end() || it->second.empty()) continue;
      drawn += static_cast<int>(it->second.size());
      const bool first = in_legend.insert(m).second;
      DrawBox(ch, it->second, x, width, MethodColour(m), first ? ToString(m) : "", &y0, &y1);
    }
  }
  if (drawn == 0) return std::nullopt;
  Line(ch.chart,
       {{-0.6, 0.0}, {static_cast<double>(bins.size()) - 0.4, 0.0}},
       "",
       kGrey,
       1.0f,
       false);
  vtkNew<vtkDoubleArray> ticks;
  vtkNew<vtkStringArray> labels;
  for (size_t i = 0; i < bins.size(); ++i) {
    ticks->InsertNextValue(static_cast<double>(i));
    labels->InsertNextValue(bins[i]);
  }
  ch.chart->GetAxis(vtkAxis::BOTTOM)->SetCustomTickPositions(ticks, labels);
  // Whiskers set the range; far outliers are clipped (they are in matched.csv).
  const double pad = 0.1 * std::max(y1 - y0, 1.0);
  ch.Range(-0.6, static_cast<double>(bins.size()) - 0.4, y0 - pad, y1 + pad);
  ch.Write(path);
  return PlotInfo{path, title, drawn};
}

}  // namespace

ComparePlotsResult WriteComparePlots(const Comparison& c,
                                     const std::string& dir,
                                     const ComparePlotsParams& params) {
  params.Check();
  const auto start = std::chrono::steady_clock::now();
  ComparePlotsResult out;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot be created: " + ec.message());
  auto file = [&](const std::string& name) { return (std::filesystem::path(dir) / name).string(); };
  std::set<Method> methods;
  for (const MatchedValue& v : c.frame_values) methods.insert(v.method);
  for (Quantity q : kQuantities) {
    const QuantityPairs qp = PairsOf(c, q);
    if (qp.n == 0) continue;
    const bool diameter = IsDiameter(q);
    out.plots.push_back(WriteScatter(
        qp, q, file(diameter ? "scatter_" + FileTag(q) + ".png" : "straightness.png"), params));
    out.plots.push_back(
        WriteBlandAltman(qp, q, file("bland_altman_" + FileTag(q) + ".png"), params));
    if (!diameter) continue;
    for (const BinGroup group : {BinGroup::kDistance, BinGroup::kTilt})
      if (const std::optional<PlotInfo> box =
              WriteErrorBoxes(c,
                              q,
                              group,
                              methods,
                              file("box_" + FileTag(q) + "_" + ToString(group) + ".png"),
                              params))
        out.plots.push_back(*box);
  }
  out.time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace forsense3d::viz
