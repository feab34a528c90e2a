#include "forsense3d/eval/compare_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

#include "forsense3d/eval/bins.hpp"
#include "forsense3d/io/text.hpp"

namespace forsense3d {
namespace {

std::string Fmt(double v, int digits) { return CsvNumber(v, digits); }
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
    for (Quantity q : kComparedQuantities)
      for (const RepeatabilityRow& r : c.repeatability) {
        if (r.method != m || r.quantity != q) continue;
        const int d = q == Quantity::kStraightness ? 3 : 2;
        s << "| " << ToString(m) << " | " << Label(q) << " | " << r.n_trees << " | "
          << Dash(r.mean_sd, d) << " | " << Dash(r.median_sd, d) << " | " << Dash(r.max_sd, d)
          << " | " << Dash(r.mean_pair_difference, d) << " |\n";
      }
}

/// Errors of one method's `q` over the frame values that pass `keep` (n = with an estimate,
/// expected = all kept).
struct Scored {
  int expected = 0;
  ErrorStats stats;
};
template <typename Keep>
Scored Score(const Comparison& c, Method m, Quantity q, Keep keep) {
  std::vector<double> e, t;
  for (const MatchedValue& v : c.frame_values)
    if (v.method == m && v.quantity == q && keep(v)) {
      e.push_back(v.estimate);
      t.push_back(v.truth);
    }
  return Scored{static_cast<int>(t.size()), ComputeErrorStats(e, t)};
}

std::string Share(const Scored& r) {
  if (r.expected == 0) return "-";
  char buf[64];
  std::snprintf(
      buf, sizeof(buf), "%d / %d (%.0f%%)", r.stats.n, r.expected, 100.0 * r.stats.n / r.expected);
  return buf;
}

/// Stem form per bow direction over the frames that see 0.3-2.7 m, D0.3 against DBH over
/// those that see 0.3 m, and lean.
void FormTables(const Comparison& c, std::ostringstream& s) {
  const std::vector<Method> methods = MethodsOf(c);
  bool spans = false;
  for (const MatchedValue& v : c.frame_values) spans |= std::isfinite(v.stem_span_m[1]);
  if (!spans) return;  // a truth without the frames' stem spans
  std::set<std::string> bin_set = {"all"};
  for (const MatchedValue& v : c.frame_values) bin_set.insert(v.Bin(BinGroup::kSweep));
  std::vector<std::string> bins(bin_set.begin(), bin_set.end());
  std::sort(bins.begin(), bins.end(), BinLess);
  s << "\nStem form per bow direction seen from the camera, over the frames whose truth shows "
       "the stem from 0.3 to 2.7 m (straightness 1 - MD/DMD; sagitta MD in cm)\n\n"
    << "| bow | method | measured | straightness MAE | bias | sagitta MAE | bias |\n"
    << "|---|---|---|---|---|---|---|\n";
  for (const std::string& b : bins)
    for (Method m : methods) {
      auto keep = [&](const MatchedValue& v) {
        return v.SeesSpan(0.3, 2.7) && (b == "all" || v.Bin(BinGroup::kSweep) == b);
      };
      const Scored st = Score(c, m, Quantity::kStraightness, keep);
      const Scored sa = Score(c, m, Quantity::kSagitta, keep);
      if (st.expected == 0) continue;
      s << "| " << b << " | " << ToString(m) << " | " << Share(st) << " | " << Dash(st.stats.mae, 3)
        << " | " << Dash(st.stats.bias, 3, true) << " | " << Dash(sa.stats.mae, 2) << " | "
        << Dash(sa.stats.bias, 2, true) << " |\n";
    }
  std::set<std::string> cams = {"all"};
  for (const MatchedValue& v : c.frame_values) cams.insert(v.camera);
  s << "\nD0.3 against DBH over the frames whose truth shows the stem at 0.3 m (cm)\n\n"
    << "| camera | method | D0.3 measured | D0.3 MAE | D0.3 bias | DBH MAE | D0.3 - DBH MAE |\n"
    << "|---|---|---|---|---|---|---|\n";
  for (const std::string& cam : cams)
    for (Method m : methods) {
      auto keep = [&](const MatchedValue& v) {
        return v.stem_span_m[0] <= 0.3 && v.stem_span_m[1] >= 1.4 &&
               (cam == "all" || v.camera == cam);
      };
      const Scored d = Score(c, m, Quantity::kD030, keep);
      const Scored b = Score(c, m, Quantity::kDbh, keep);
      if (d.expected == 0) continue;
      s << "| " << cam << " | " << ToString(m) << " | " << Share(d) << " | " << Dash(d.stats.mae, 2)
        << " | " << Dash(d.stats.bias, 2, true) << " | " << Dash(b.stats.mae, 2) << " | "
        << Dash(d.stats.mae - b.stats.mae, 2, true) << " |\n";
    }
  s << "\nLean from the vertical (degrees), frame level\n\n| method | measured | MAE | bias |\n"
    << "|---|---|---|---|\n";
  for (Method m : methods) {
    const Scored l = Score(c, m, Quantity::kLean, [](const MatchedValue&) { return true; });
    if (l.stats.n == 0) continue;
    s << "| " << ToString(m) << " | " << Share(l) << " | " << Dash(l.stats.mae, 2) << " | "
      << Dash(l.stats.bias, 2, true) << " |\n";
  }
}

/// Diameters against a girth tape (truth.json's tape_*), beside the caliper truth, on the
/// values that have both.
void TapeTable(const Comparison& c, std::ostringstream& s) {
  bool any = false;
  for (const MatchedValue& v : c.frame_values) any |= std::isfinite(v.truth_tape_cm);
  if (!any) return;
  s << "\nDiameters against a girth tape (girth / pi), beside the caliper truth (cm)\n\n"
    << "| level | method | height | n | MAE (calipers) | MAE (tape) | bias (tape) |\n"
    << "|---|---|---|---|---|---|---|\n";
  for (Level level : {Level::kFrame, Level::kTree})
    for (Method m : MethodsOf(c))
      for (Quantity q : kDiameters) {
        const std::vector<MatchedValue>& values =
            level == Level::kFrame ? c.frame_values : c.tree_values;
        std::vector<double> est, cal, tape;
        for (const MatchedValue& v : values)
          if (v.method == m && v.quantity == q && std::isfinite(v.estimate) &&
              std::isfinite(v.truth_tape_cm)) {
            est.push_back(v.estimate);
            cal.push_back(v.truth);
            tape.push_back(v.truth_tape_cm);
          }
        if (est.empty()) continue;
        const ErrorStats ec = ComputeErrorStats(est, cal), et = ComputeErrorStats(est, tape);
        s << "| " << ToString(level) << " | " << ToString(m) << " | " << Key(q) << " | " << et.n
          << " | " << Dash(ec.mae, 2) << " | " << Dash(et.mae, 2) << " | " << Dash(et.bias, 2, true)
          << " |\n";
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
    s << ToString(level) << ',' << CsvField(v.capture) << ',' << CsvField(v.frame) << ','
      << ToString(v.method) << ',' << Key(v.quantity) << ',' << CsvField(v.tree_id) << ','
      << Fmt(v.estimate, 4) << ',' << Fmt(v.truth, 4) << ',' << Fmt(v.estimate - v.truth, 4) << ','
      << Fmt(v.distance_m, 3) << ',' << Fmt(v.tilt_deg, 2) << ',' << Fmt(v.camera_height_m, 3)
      << ',' << v.camera << '\n';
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
  FormTables(c, s);
  TapeTable(c, s);
  if (c.bucking.frames > 0) {
    const BuckingSummary& b = c.bucking;
    auto gain = [](double optimal, double fixed) {
      return fixed > 0.0 ? Dash(100.0 * (optimal / fixed - 1.0), 1, true) + "%" : std::string("-");
    };
    s << "\nBucking the measured profiles (point-cloud frames with a taper): the optimal plans "
         "against fixed-length logs cut from the base\n\n| frames | optimal value | fixed-length "
         "value | gain |\n|---|---|---|---|\n| all "
      << b.frames << " (" << b.frames_gaining << " gaining) | " << Dash(b.optimal_value, 1) << " | "
      << Dash(b.fixed_value, 1) << " | " << gain(b.optimal_value, b.fixed_value) << " |\n| "
      << b.frames_with_fixed_log << " that hold one fixed log or more | "
      << Dash(b.optimal_value_there, 1) << " | " << Dash(b.fixed_value_there, 1) << " | "
      << gain(b.optimal_value_there, b.fixed_value_there) << " |\n";
  }
  return s.str();
}

}  // namespace forsense3d
