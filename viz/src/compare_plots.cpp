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
#include <set>
#include <stdexcept>

#include "forsense3d/core/robust_stats.hpp"
#include "forsense3d/pipeline/bins.hpp"
#include "vtk_util.hpp"

namespace forsense3d::viz {
namespace {

using Points = std::vector<std::pair<double, double>>;

const unsigned char kMethodColour[2][3] = {{230, 120, 20}, {30, 90, 200}};  // 2d, 3d
const unsigned char kGrey[3] = {90, 90, 90};
const unsigned char kLight[3] = {170, 170, 170};

const unsigned char* MethodColour(Method method) {
  return method == Method::k2d ? kMethodColour[0] : kMethodColour[1];
}

vtkPlot* AddSeries(vtkChartXY* chart,
                   bool points,
                   const Points& xy,
                   const std::string& label,
                   const unsigned char rgb[3],
                   float width,
                   bool in_legend = true) {
  auto t = vtkSmartPointer<vtkTable>::New();
  vtkNew<vtkDoubleArray> x, y;
  x->SetName("x");
  y->SetName(label.c_str());
  t->AddColumn(x);
  t->AddColumn(y);
  t->SetNumberOfRows(static_cast<vtkIdType>(xy.size()));
  for (size_t i = 0; i < xy.size(); ++i) {
    t->SetValue(static_cast<vtkIdType>(i), 0, xy[i].first);
    t->SetValue(static_cast<vtkIdType>(i), 1, xy[i].second);
  }
  vtkPlot* p = chart->AddPlot(points ? vtkChart::POINTS : vtkChart::LINE);
  p->SetInputData(t, 0, 1);
  p->SetColor(rgb[0], rgb[1], rgb[2], 255);
  p->SetWidth(width);
  p->SetLabel(label);
  p->SetLegendVisibility(in_legend);
  if (auto* pts = vtkPlotPoints::SafeDownCast(p)) {
    pts->SetMarkerStyle(points ? vtkPlotPoints::CIRCLE : vtkPlotPoints::NONE);
    pts->SetMarkerSize(points ? 6.0f : 0.0f);
  }
  return p;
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
    const bool diameter = IsDiameter(q);
    const std::string label = Label(q);
    const std::string unit = diameter ? " (cm)" : "";
    // Pairs per method.
    std::map<Method, Points> pairs;
    double lo = 1e9, hi = -1e9;
    for (const MatchedValue& v : c.frame_values)
      if (v.quantity == q && std::isfinite(v.estimate) && std::isfinite(v.truth)) {
        pairs[v.method].emplace_back(v.truth, v.estimate);
        lo = std::min({lo, v.truth}), hi = std::max({hi, v.truth});
      }
    int n = 0;
    for (const auto& [m, p] : pairs) n += static_cast<int>(p.size());
    if (n == 0) continue;

    // Estimate against truth, with 1:1 and +/-5% (Xiang et al. 2025, Fig. 8b).
    {
      const std::string title = label + ": estimate against truth, frame level";
      Chart ch(params, title, "true " + label + unit, "estimated " + label + unit);
      const double pad = 0.08 * std::max(hi - lo, diameter ? 5.0 : 0.1);
      const double a = lo - pad, b = hi + pad;
      AddSeries(ch.chart, false, {{a, a}, {b, b}}, "1:1", kGrey, 2.0f);
      if (diameter) {
        AddSeries(ch.chart, false, {{a, 1.05 * a}, {b, 1.05 * b}}, "+/-5%", kLight, 1.5f);
        AddSeries(ch.chart, false, {{a, 0.95 * a}, {b, 0.95 * b}}, "-5%", kLight, 1.5f, false);
      }
      for (const auto& [m, p] : pairs)
        AddSeries(ch.chart,
                  true,
                  p,
                  ToString(m) + (" (" + std::to_string(p.size()) + ")"),
                  MethodColour(m),
                  1.0f);
      // The estimates may run far off; keep the truth range readable, clip the rest.
      ch.Range(a, b, a - (b - a) * 0.25, b + (b - a) * 0.25);
      const std::string name = diameter ? "scatter_" + FileTag(q) + ".png" : "straightness.png";
      ch.Write(file(name));
      out.plots.push_back({file(name), title, n});
    }
    // Bland-Altman: difference against mean, with each method's bias and 1.96 SD limits.
    {
      const std::string title = label + ": Bland-Altman, frame level";
      Chart ch(params, title, "mean of estimate and truth" + unit, "estimate - truth" + unit);
      double x0 = 1e9, x1 = -1e9;
      std::map<Method, Points> ba;
      for (const auto& [m, p] : pairs)
        for (const auto& [t, e] : p) {
          ba[m].emplace_back(0.5 * (t + e), e - t);
          x0 = std::min(x0, 0.5 * (t + e)), x1 = std::max(x1, 0.5 * (t + e));
        }
      for (const auto& [m, p] : ba) {
        double mean = 0.0, ss = 0.0;
        for (const auto& [_, d] : p) mean += d;
        mean /= static_cast<double>(p.size());
        for (const auto& [_, d] : p) ss += (d - mean) * (d - mean);
        const double sd = p.size() > 1 ? std::sqrt(ss / static_cast<double>(p.size() - 1)) : 0.0;
        char text[96];
        std::snprintf(
            text, sizeof(text), "%s bias %+.2f, limits +/-%.2f", ToString(m), mean, 1.96 * sd);
        AddSeries(ch.chart,
                  true,
                  p,
                  ToString(m) + (" (" + std::to_string(p.size()) + ")"),
                  MethodColour(m),
                  1.0f);
        AddSeries(ch.chart, false, {{x0, mean}, {x1, mean}}, text, MethodColour(m), 2.0f);
        AddSeries(ch.chart,
                  false,
                  {{x0, mean + 1.96 * sd}, {x1, mean + 1.96 * sd}},
                  "",
                  MethodColour(m),
                  1.0f,
                  false);
        AddSeries(ch.chart,
                  false,
                  {{x0, mean - 1.96 * sd}, {x1, mean - 1.96 * sd}},
                  "",
                  MethodColour(m),
                  1.0f,
                  false);
      }
      ch.Write(file("bland_altman_" + FileTag(q) + ".png"));
      out.plots.push_back({file("bland_altman_" + FileTag(q) + ".png"), title, n});
    }
    if (!diameter) continue;
    // Error boxes per distance and per tilt bin, each method side by side (Xiang et al. 2025, Fig.
    // 10).
    for (const char* group : {"distance", "tilt"}) {
      std::map<std::string, std::map<Method, std::vector<double>>> errors;  // bin, method
      for (const MatchedValue& v : c.frame_values)
        if (v.quantity == q && std::isfinite(v.estimate) && std::isfinite(v.truth))
          errors[std::string(group) == "distance" ? DistanceBin(v.distance_m) : TiltBin(v.tilt_deg)]
                [v.method]
                    .push_back(v.estimate - v.truth);
      std::vector<std::string> bins;
      for (const auto& [b, _] : errors) bins.push_back(b);
      std::sort(bins.begin(), bins.end(), BinLess);
      const std::string title = label + ": error per " + group + " bin, frame level";
      Chart ch(params,
               title,
               std::string(group) == "distance" ? "distance from the stem axis (m)"
                                                : "camera tilt from level (deg)",
               "estimate - truth (cm)");
      int drawn = 0;
      double y0 = 0.0, y1 = 0.0;
      std::set<Method> in_legend;
      const double width = 0.32 / std::max<size_t>(1, methods.size());
      for (size_t i = 0; i < bins.size(); ++i) {
        size_t j = 0;
        for (Method m : methods) {
          const auto it = errors[bins[i]].find(m);
          const double x =
              static_cast<double>(i) +
              (static_cast<double>(j) - 0.5 * static_cast<double>(methods.size() - 1)) * 2.2 *
                  width;
          ++j;
          if (it == errors[bins[i]].end() || it->second.empty()) continue;
          const std::vector<double>& e = it->second;
          drawn += static_cast<int>(e.size());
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
          y0 = std::min(y0, w_lo), y1 = std::max(y1, w_hi);
          const unsigned char* col = MethodColour(m);
          const bool first = in_legend.insert(m).second;
          AddSeries(
              ch.chart,
              false,
              {{x - width, q1}, {x + width, q1}, {x + width, q3}, {x - width, q3}, {x - width, q1}},
              ToString(m),
              col,
              2.0f,
              first);
          AddSeries(ch.chart, false, {{x - width, q2}, {x + width, q2}}, "", col, 3.0f, false);
          AddSeries(ch.chart, false, {{x, q3}, {x, w_hi}}, "", col, 1.5f, false);
          AddSeries(ch.chart, false, {{x, q1}, {x, w_lo}}, "", col, 1.5f, false);
          if (!outliers.empty()) AddSeries(ch.chart, true, outliers, "", col, 1.0f, false);
        }
      }
      if (drawn == 0) continue;
      AddSeries(ch.chart, false, {{-0.6, 0.0}, {bins.size() - 0.4, 0.0}}, "", kGrey, 1.0f, false);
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
      const std::string name = "box_" + FileTag(q) + "_" + group + ".png";
      ch.Write(file(name));
      out.plots.push_back({file(name), title, drawn});
    }
  }
  out.time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace forsense3d::viz
