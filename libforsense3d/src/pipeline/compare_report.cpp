#include "forsense3d/pipeline/compare_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

#include "forsense3d/pipeline/bins.hpp"
#include "io/csv.hpp"

namespace forsense3d {
namespace {

std::string Fmt(double v, int digits) { return detail::CsvNumber(v, digits); }
std::string Dash(double v, int digits, bool sign = false) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof(buf), sign ? "%+.*f" : "%.*f", digits, v);
  return buf;
}

/// The methods that have accuracy rows, baseline first.
std::vector<Method> MethodsOf(const Comparison& c) {
  std::set<Method> methods;
  for (const AccuracyRow& r : c.accuracy) methods.insert(r.method);
  return {methods.begin(), methods.end()};
}

/// Diameters per method and height, overall, at one level.
void DiameterTable(const Comparison& c, Level level, std::ostringstream& s) {
  s << "\nDiameters, " << ToString(level) << " level (cm; error = estimate - truth; R^2 and "
    << "line of the estimate on the truth)\n\n";
  s << "| method | height | n / with truth | MAE | RMSE | bias | R^2 | line |\n";
  s << "|---|---|---|---|---|---|---|---|\n";
  for (Method m : MethodsOf(c))
    for (Quantity q : kDiameters) {
      const AccuracyRow* r = c.Find(level, m, q, BinGroup::kAll, "all");
      if (!r) continue;
      const ErrorStats& e = r->stats;
      s << "| " << ToString(m) << " | " << Label(q) << " | " << e.n << " / " << r->n_expected
        << " | " << Dash(e.mae, 2) << " | " << Dash(e.rmse, 2) << " | " << Dash(e.bias, 2, true)
        << " | " << Dash(e.r2, 3) << " | "
        << (std::isfinite(e.slope) ? Dash(e.slope, 3) + " x " + Dash(e.intercept, 2, true)
                                   : std::string("-"))
        << " |\n";
    }
}

/// Diameter MAE per bin of `group`, the methods side by side, frame level.
void BinTable(const Comparison& c, BinGroup group, std::ostringstream& s) {
  const std::vector<Method> methods = MethodsOf(c);
  std::set<std::string> bin_set;
  for (const AccuracyRow& r : c.accuracy)
    if (r.level == Level::kFrame && r.group == group) bin_set.insert(r.bin);
  std::vector<std::string> bins(bin_set.begin(), bin_set.end());
  std::sort(bins.begin(), bins.end(), BinLess);
  s << "\nDiameter MAE in cm (frames measured / frames) per " << ToString(group)
    << " bin, frame level\n\n| " << ToString(group) << " |";
  for (Quantity q : kDiameters)
    for (Method m : methods) s << ' ' << ToString(m) << ' ' << Label(q) << " |";
  s << "\n|---|";
  for (size_t q = 0; q < kDiameters.size(); ++q)
    for (size_t i = 0; i < methods.size(); ++i) s << "---|";
  s << '\n';
  for (const std::string& b : bins) {
    s << "| " << b << " |";
    for (Quantity q : kDiameters)
      for (Method m : methods) {
        const AccuracyRow* r = c.Find(Level::kFrame, m, q, group, b);
        if (!r) {
          s << " - |";
          continue;
        }
        s << ' ' << Dash(r->stats.mae, 2) << " (" << r->stats.n << "/" << r->n_expected << ") |";
      }
    s << '\n';
  }
}

void StraightnessAndRepeatability(const Comparison& c, std::ostringstream& s) {
  const std::vector<Method> methods = MethodsOf(c);
  s << "\nStraightness (1 - MD/DMD over 0.3-2.7 m) against the 3D truth\n\n"
    << "| level | method | n / with truth | mean abs difference | bias | correlation r |\n"
    << "|---|---|---|---|---|---|\n";
  for (Level level : {Level::kFrame, Level::kTree})
    for (Method m : methods) {
      const AccuracyRow* r = c.Find(level, m, Quantity::kStraightness, BinGroup::kAll, "all");
      if (!r) continue;
      s << "| " << ToString(level) << " | " << ToString(m) << " | " << r->stats.n << " / "
        << r->n_expected << " | " << Dash(r->stats.mae, 3) << " | " << Dash(r->stats.bias, 3, true)
        << " | " << Dash(r->stats.correlation, 3) << " |\n";
    }
  s << "\nRepeatability: spread of the per-frame values within each tree (after the 1.5 IQR "
       "rule)\n\n| method | quantity | trees | mean SD | median SD | max SD | mean pair "
       "difference |\n|---|---|---|---|---|---|---|\n";
  for (Method m : methods)
    for (Quantity q : kQuantities)
      for (const RepeatabilityRow& r : c.repeatability) {
        if (r.method != m || r.quantity != q) continue;
        const int d = q == Quantity::kStraightness ? 3 : 2;
        s << "| " << ToString(m) << " | " << Label(q) << " | " << r.n_trees << " | "
          << Dash(r.mean_sd, d) << " | " << Dash(r.median_sd, d) << " | " << Dash(r.max_sd, d)
          << " | " << Dash(r.mean_pair_difference, d) << " |\n";
      }
}

}  // namespace

std::string AccuracyCsv(const Comparison& c) {
  std::ostringstream s;
  s << "level,method,quantity,group,bin,n_expected,n,mae,rmse,bias,r2,slope,intercept,"
       "correlation\n";
  for (const AccuracyRow& r : c.accuracy) {
    const ErrorStats& e = r.stats;
    s << ToString(r.level) << ',' << ToString(r.method) << ',' << Key(r.quantity) << ','
      << ToString(r.group) << ',' << r.bin << ',' << r.n_expected << ',' << e.n << ','
      << Fmt(e.mae, 4) << ',' << Fmt(e.rmse, 4) << ',' << Fmt(e.bias, 4) << ',' << Fmt(e.r2, 4)
      << ',' << Fmt(e.slope, 4) << ',' << Fmt(e.intercept, 4) << ',' << Fmt(e.correlation, 4)
      << '\n';
  }
  return s.str();
}

std::string MatchedCsv(const Comparison& c) {
  std::ostringstream s;
  s << "level,capture,frame,method,quantity,tree_id,estimate,truth,error,distance_m,tilt_deg,"
       "camera_height_m,camera\n";
  auto put = [&](Level level, const MatchedValue& v) {
    s << ToString(level) << ',' << detail::CsvField(v.capture) << ',' << detail::CsvField(v.frame)
      << ',' << ToString(v.method) << ',' << Key(v.quantity) << ',' << detail::CsvField(v.tree_id)
      << ',' << Fmt(v.estimate, 4) << ',' << Fmt(v.truth, 4) << ',' << Fmt(v.estimate - v.truth, 4)
      << ',' << Fmt(v.distance_m, 3) << ',' << Fmt(v.tilt_deg, 2) << ','
      << Fmt(v.camera_height_m, 3) << ',' << v.camera << '\n';
  };
  for (const MatchedValue& v : c.frame_values) put(Level::kFrame, v);
  for (const MatchedValue& v : c.tree_values) put(Level::kTree, v);
  return s.str();
}

std::string FormatComparisonTables(const Comparison& c) {
  std::ostringstream s;
  DiameterTable(c, Level::kFrame, s);
  DiameterTable(c, Level::kTree, s);
  for (BinGroup group : {BinGroup::kTilt, BinGroup::kDistance, BinGroup::kCamera})
    BinTable(c, group, s);
  StraightnessAndRepeatability(c, s);
  return s.str();
}

}  // namespace forsense3d
