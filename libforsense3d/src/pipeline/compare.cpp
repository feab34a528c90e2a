#include "forsense3d/pipeline/compare.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "io/csv.hpp"
#include "io/json_file.hpp"

using nlohmann::json;

namespace forsense3d {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kRepeatabilityIqrK = 1.5;  ///< the IQR rule the tree values use

double Median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return kNan;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double Value(const FrameRow& r, const std::string& q) {
  if (q == "d030_cm") return r.d030_cm;
  if (q == "dbh_cm") return r.dbh_cm;
  if (q == "d270_cm") return r.d270_cm;
  return r.straightness;
}
double Value(const TreeRow& t, const std::string& q) {
  if (q == "d030_cm") return t.d030.value;
  if (q == "dbh_cm") return t.dbh.value;
  if (q == "d270_cm") return t.d270.value;
  return t.straightness.value;
}
double Value(const TreeTruth& t, const std::string& q) {
  if (q == "d030_cm") return t.d030_cm;
  if (q == "dbh_cm") return t.dbh_cm;
  if (q == "d270_cm") return t.d270_cm;
  return t.straightness_3d;
}

/// The truth tree of a capture: most stem pixels over its frames, else the first.
const TreeTruth* CaptureTree(const CaptureTruth& truth) {
  std::map<int, long> pixels;
  for (const FrameTruth& f : truth.frames)
    for (size_t i = 0; i < f.tree_ids.size() && i < f.stem_pixels.size(); ++i)
      pixels[f.tree_ids[i]] += f.stem_pixels[i];
  int best = -1;
  long most = -1;
  for (const auto& [id, n] : pixels)
    if (n > most) most = n, best = id;
  if (const TreeTruth* t = best >= 0 ? truth.FindTree(best) : nullptr) return t;
  return truth.trees.empty() ? nullptr : &truth.trees.front();
}

struct FrameContext {
  const TreeTruth* tree = nullptr;
  double distance_m = kNan, tilt_deg = kNan, camera_height_m = kNan;
};

FrameContext ContextOf(const CaptureForComparison& c,
                       const std::string& frame,
                       const TreeTruth* fallback) {
  FrameContext ctx;
  ctx.tree = fallback;
  for (const FrameTruth& f : c.truth.frames) {
    if (f.frame != frame) continue;
    int most = -1;
    for (size_t i = 0; i < f.tree_ids.size() && i < f.stem_pixels.size(); ++i)
      if (f.stem_pixels[i] > most) {
        if (const TreeTruth* t = c.truth.FindTree(f.tree_ids[i])) {
          most = f.stem_pixels[i];
          ctx.tree = t;
          ctx.distance_m = i < f.distances_m.size() ? f.distances_m[i] : kNan;
        }
      }
    ctx.camera_height_m = f.camera_height_m;
    break;
  }
  for (size_t i = 0; i < c.capture.frames.size(); ++i)
    if (c.capture.frames[i].name == frame) {
      if (const auto g = c.capture.Gravity(i)) ctx.tilt_deg = CameraTiltDeg(*g);
      break;
    }
  return ctx;
}

std::string Fmt(double v, int digits) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}
std::string Dash(double v, int digits, bool sign = false) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof(buf), sign ? "%+.*f" : "%.*f", digits, v);
  return buf;
}

}  // namespace

std::string DistanceBin(double d) {
  if (!std::isfinite(d)) return "unknown";
  if (d < 1.0) return "<1 m";
  if (d >= 5.0) return ">=5 m";
  const int lo = static_cast<int>(std::floor(d));
  return std::to_string(lo) + "-" + std::to_string(lo + 1) + " m";
}

std::string TiltBin(double t) {
  if (!std::isfinite(t)) return "unknown";
  if (t >= 25.0) return ">=25 deg";
  const int lo = 5 * static_cast<int>(std::floor(t / 5.0));
  return std::to_string(lo) + "-" + std::to_string(lo + 5) + " deg";
}

bool BinLess(const std::string& a, const std::string& b) {
  auto key = [](const std::string& s) {
    if (s == "all") return -2.0;
    if (s == "unknown") return 1e9;
    if (s.rfind("<", 0) == 0) return -1.0;
    if (s.rfind(">=", 0) == 0) return 1e8;
    return std::atof(s.c_str());
  };
  const double ka = key(a), kb = key(b);
  return ka != kb ? ka < kb : a < b;
}

std::string QuantityLabel(const std::string& q) {
  if (q == "d030_cm") return "D0.3";
  if (q == "dbh_cm") return "DBH";
  if (q == "d270_cm") return "D2.7";
  return "straightness";
}

double CameraTiltDeg(const Eigen::Vector3d& g) {
  const double n = g.norm();
  if (!(n > 0.0)) return kNan;
  const double c = std::min(1.0, std::max(std::abs(g.x()), std::abs(g.y())) / n);
  return std::acos(c) * 180.0 / M_PI;
}

ErrorStats ComputeErrorStats(const std::vector<double>& est, const std::vector<double>& truth) {
  ErrorStats s;
  std::vector<double> x, y;
  for (size_t i = 0; i < est.size() && i < truth.size(); ++i)
    if (std::isfinite(est[i]) && std::isfinite(truth[i])) {
      x.push_back(truth[i]);
      y.push_back(est[i]);
    }
  s.n = static_cast<int>(x.size());
  s.slope = s.intercept = s.correlation = s.r2 = kNan;
  if (s.n == 0) {
    s.mae = s.rmse = s.bias = kNan;
    return s;
  }
  double mx = 0, my = 0;
  for (int i = 0; i < s.n; ++i) {
    const double e = y[i] - x[i];
    s.mae += std::abs(e);
    s.rmse += e * e;
    s.bias += e;
    mx += x[i];
    my += y[i];
  }
  s.mae /= s.n;
  s.rmse = std::sqrt(s.rmse / s.n);
  s.bias /= s.n;
  mx /= s.n;
  my /= s.n;
  double sxx = 0, syy = 0, sxy = 0;
  for (int i = 0; i < s.n; ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  if (s.n >= 2 && sxx > 1e-12) {
    s.slope = sxy / sxx;
    s.intercept = my - s.slope * mx;
    if (syy > 1e-12) {
      s.correlation = sxy / std::sqrt(sxx * syy);
      s.r2 = s.correlation * s.correlation;  // of the least-squares line
    } else {
      s.r2 = 0.0;  // constant estimates: the line explains nothing
    }
  }
  return s;
}

Comparison CompareWithTruth(const std::vector<CaptureForComparison>& captures) {
  Comparison out;
  // Per (capture, method, quantity): the ok per-frame values, for repeatability.
  std::map<std::pair<std::string, std::string>, std::vector<std::vector<double>>> per_tree;
  for (const CaptureForComparison& c : captures) {
    const TreeTruth* main_tree = CaptureTree(c.truth);
    if (!main_tree) continue;
    const std::string camera = std::to_string(c.capture.info.depth.width_px) + "x" +
                               std::to_string(c.capture.info.depth.height_px);
    std::map<std::string, std::vector<double>> dist, tilt, height;  // per method, for trees
    std::map<std::string, std::map<std::string, std::vector<double>>> ok_values;
    for (const FrameRow& r : c.measurement.frames) {
      const FrameContext ctx = ContextOf(c, r.frame, main_tree);
      if (ctx.tree == main_tree) {  // the tree row's bins come from its own tree's frames
        dist[r.method].push_back(ctx.distance_m);
        tilt[r.method].push_back(ctx.tilt_deg);
        height[r.method].push_back(ctx.camera_height_m);
      }
      for (const char* q : kComparedQuantities) {
        MatchedValue v;
        v.capture = c.name;
        v.frame = r.frame;
        v.method = r.method;
        v.quantity = q;
        v.tree_id = ctx.tree->tree_id;
        v.truth = Value(*ctx.tree, q);
        if (!std::isfinite(v.truth)) continue;
        v.estimate = r.status == "ok" ? Value(r, q) : kNan;
        v.distance_m = ctx.distance_m;
        v.tilt_deg = ctx.tilt_deg;
        v.camera_height_m = ctx.camera_height_m;
        v.camera = camera;
        if (std::isfinite(v.estimate) && ctx.tree == main_tree)
          ok_values[r.method][q].push_back(v.estimate);
        out.frame_values.push_back(v);
      }
    }
    for (const TreeRow& t : c.measurement.trees) {
      for (const char* q : kComparedQuantities) {
        MatchedValue v;
        v.capture = c.name;
        v.method = t.method;
        v.quantity = q;
        v.tree_id = main_tree->tree_id;
        v.truth = Value(*main_tree, q);
        if (!std::isfinite(v.truth)) continue;
        v.estimate = Value(t, q);
        v.distance_m = Median(dist[t.method]);
        v.tilt_deg = Median(tilt[t.method]);
        v.camera_height_m = Median(height[t.method]);
        v.camera = camera;
        out.tree_values.push_back(v);
      }
    }
    for (auto& [method, by_q] : ok_values)
      for (auto& [q, values] : by_q) per_tree[{method, q}].push_back(values);
  }

  // Accuracy tables.
  std::set<std::string> methods;
  for (const MatchedValue& v : out.frame_values) methods.insert(v.method);
  for (const MatchedValue& v : out.tree_values) methods.insert(v.method);
  for (const char* level : {"frame", "tree"}) {
    const std::vector<MatchedValue>& values =
        std::string(level) == "frame" ? out.frame_values : out.tree_values;
    for (const std::string& m : methods)
      for (const char* q : kComparedQuantities) {
        // group -> bin -> (estimates, truths, expected)
        std::map<std::string,
                 std::map<std::string, std::pair<std::vector<double>, std::vector<double>>>>
            bins;
        for (const MatchedValue& v : values) {
          if (v.method != m || v.quantity != q) continue;
          const std::pair<std::string, std::string> keys[4] = {
              {"all", "all"},
              {"distance", DistanceBin(v.distance_m)},
              {"tilt", TiltBin(v.tilt_deg)},
              {"camera", v.camera}};
          for (const auto& [g, b] : keys) {
            bins[g][b].first.push_back(v.estimate);
            bins[g][b].second.push_back(v.truth);
          }
        }
        for (const char* g : {"all", "distance", "tilt", "camera"}) {
          std::vector<std::string> names;
          for (const auto& [b, _] : bins[g]) names.push_back(b);
          std::sort(names.begin(), names.end(), BinLess);
          for (const std::string& b : names) {
            const auto& [e, t] = bins[g][b];
            AccuracyRow row;
            row.level = level;
            row.method = m;
            row.quantity = q;
            row.group = g;
            row.bin = b;
            row.n_expected = static_cast<int>(t.size());
            row.stats = ComputeErrorStats(e, t);
            out.accuracy.push_back(row);
          }
        }
      }
  }

  // Repeatability: spread within each tree after the IQR rule; pair differences are averaged
  // within a tree first, so that trees with many frames do not dominate.
  for (const auto& [key, trees] : per_tree) {
    RepeatabilityRow r;
    r.method = key.first;
    r.quantity = key.second;
    std::vector<double> sds, pair_means;
    for (const std::vector<double>& values : trees) {
      const Aggregate a = AggregateIqr(values, AggregateRule::kMean, kRepeatabilityIqrK);
      if (a.num_used < 2) continue;
      const double iqr = a.q3 - a.q1;
      std::vector<double> used;
      for (double x : values)
        if (a.num_dropped == 0 ||
            (x >= a.q1 - kRepeatabilityIqrK * iqr && x <= a.q3 + kRepeatabilityIqrK * iqr))
          used.push_back(x);
      sds.push_back(a.spread);
      double sum = 0.0;
      long pairs = 0;
      for (size_t i = 0; i < used.size(); ++i)
        for (size_t j = i + 1; j < used.size(); ++j) {
          sum += std::abs(used[i] - used[j]);
          ++pairs;
        }
      pair_means.push_back(sum / static_cast<double>(pairs));
    }
    r.n_trees = static_cast<int>(sds.size());
    if (sds.empty()) continue;
    double sum_sd = 0.0, sum_pairs = 0.0;
    for (size_t i = 0; i < sds.size(); ++i) sum_sd += sds[i], sum_pairs += pair_means[i];
    r.mean_sd = sum_sd / static_cast<double>(sds.size());
    r.median_sd = Median(sds);
    r.max_sd = *std::max_element(sds.begin(), sds.end());
    r.mean_pair_difference = sum_pairs / static_cast<double>(pair_means.size());
    out.repeatability.push_back(r);
  }
  return out;
}

std::string AccuracyCsv(const Comparison& c) {
  std::ostringstream s;
  s << "level,method,quantity,group,bin,n_expected,n,mae,rmse,bias,r2,slope,intercept,"
       "correlation\n";
  for (const AccuracyRow& r : c.accuracy) {
    const ErrorStats& e = r.stats;
    s << r.level << ',' << r.method << ',' << r.quantity << ',' << r.group << ',' << r.bin << ','
      << r.n_expected << ',' << e.n << ',' << Fmt(e.mae, 4) << ',' << Fmt(e.rmse, 4) << ','
      << Fmt(e.bias, 4) << ',' << Fmt(e.r2, 4) << ',' << Fmt(e.slope, 4) << ','
      << Fmt(e.intercept, 4) << ',' << Fmt(e.correlation, 4) << '\n';
  }
  return s.str();
}

std::string MatchedCsv(const Comparison& c) {
  std::ostringstream s;
  s << "level,capture,frame,method,quantity,tree_id,estimate,truth,error,distance_m,tilt_deg,"
       "camera_height_m,camera\n";
  auto put = [&](const char* level, const MatchedValue& v) {
    s << level << ',' << detail::CsvField(v.capture) << ',' << detail::CsvField(v.frame) << ','
      << v.method << ',' << v.quantity << ',' << v.tree_id << ',' << Fmt(v.estimate, 4) << ','
      << Fmt(v.truth, 4) << ',' << Fmt(v.estimate - v.truth, 4) << ',' << Fmt(v.distance_m, 3)
      << ',' << Fmt(v.tilt_deg, 2) << ',' << Fmt(v.camera_height_m, 3) << ',' << v.camera << '\n';
  };
  for (const MatchedValue& v : c.frame_values) put("frame", v);
  for (const MatchedValue& v : c.tree_values) put("tree", v);
  return s.str();
}

std::string FormatComparisonTables(const Comparison& c) {
  std::ostringstream s;
  std::set<std::string> method_set;
  for (const AccuracyRow& r : c.accuracy) method_set.insert(r.method);
  // The baseline first: 2d, then 3d, then anything else.
  std::vector<std::string> methods(method_set.begin(), method_set.end());
  auto find = [&](const std::string& level,
                  const std::string& m,
                  const std::string& q,
                  const std::string& g,
                  const std::string& b) -> const AccuracyRow* {
    for (const AccuracyRow& r : c.accuracy)
      if (r.level == level && r.method == m && r.quantity == q && r.group == g && r.bin == b)
        return &r;
    return nullptr;
  };
  for (const char* level : {"frame", "tree"}) {
    s << "\nDiameters, " << level << " level (cm; error = estimate - truth; R^2 and line of the "
      << "estimate on the truth)\n\n";
    s << "| method | height | n / with truth | MAE | RMSE | bias | R^2 | line |\n";
    s << "|---|---|---|---|---|---|---|---|\n";
    for (const std::string& m : methods)
      for (int q = 0; q < 3; ++q) {
        const AccuracyRow* r = find(level, m, kComparedQuantities[q], "all", "all");
        if (!r) continue;
        const ErrorStats& e = r->stats;
        s << "| " << m << " | " << QuantityLabel(kComparedQuantities[q]) << " | " << e.n << " / "
          << r->n_expected << " | " << Dash(e.mae, 2) << " | " << Dash(e.rmse, 2) << " | "
          << Dash(e.bias, 2, true) << " | " << Dash(e.r2, 3) << " | "
          << (std::isfinite(e.slope) ? Dash(e.slope, 3) + " x " + Dash(e.intercept, 2, true)
                                     : std::string("-"))
          << " |\n";
      }
  }
  for (const char* group : {"tilt", "distance", "camera"}) {
    std::set<std::string> bin_set;
    for (const AccuracyRow& r : c.accuracy)
      if (r.level == std::string("frame") && r.group == group) bin_set.insert(r.bin);
    std::vector<std::string> bins(bin_set.begin(), bin_set.end());
    std::sort(bins.begin(), bins.end(), BinLess);
    s << "\nDiameter MAE in cm (frames measured / frames) per " << group
      << " bin, frame level\n\n| " << group << " |";
    for (int q = 0; q < 3; ++q)
      for (const std::string& m : methods)
        s << ' ' << m << ' ' << QuantityLabel(kComparedQuantities[q]) << " |";
    s << "\n|---|";
    for (int q = 0; q < 3; ++q)
      for (size_t i = 0; i < methods.size(); ++i) s << "---|";
    s << '\n';
    for (const std::string& b : bins) {
      s << "| " << b << " |";
      for (int q = 0; q < 3; ++q)
        for (const std::string& m : methods) {
          const AccuracyRow* r = find("frame", m, kComparedQuantities[q], group, b);
          if (!r) {
            s << " - |";
            continue;
          }
          s << ' ' << Dash(r->stats.mae, 2) << " (" << r->stats.n << "/" << r->n_expected << ") |";
        }
      s << '\n';
    }
  }
  s << "\nStraightness (1 - MD/DMD over 0.3-2.7 m) against the 3D truth\n\n"
    << "| level | method | n / with truth | mean abs difference | bias | correlation r |\n"
    << "|---|---|---|---|---|---|\n";
  for (const char* level : {"frame", "tree"})
    for (const std::string& m : methods) {
      const AccuracyRow* r = find(level, m, "straightness", "all", "all");
      if (!r) continue;
      s << "| " << level << " | " << m << " | " << r->stats.n << " / " << r->n_expected << " | "
        << Dash(r->stats.mae, 3) << " | " << Dash(r->stats.bias, 3, true) << " | "
        << Dash(r->stats.correlation, 3) << " |\n";
    }
  s << "\nRepeatability: spread of the per-frame values within each tree (after the 1.5 IQR "
       "rule)\n\n| method | quantity | trees | mean SD | median SD | max SD | mean pair "
       "difference |\n|---|---|---|---|---|---|---|\n";
  for (const std::string& m : methods)
    for (const char* q : kComparedQuantities)
      for (const RepeatabilityRow& r : c.repeatability) {
        if (r.method != m || r.quantity != q) continue;
        const int d = r.quantity == "straightness" ? 3 : 2;
        s << "| " << m << " | " << QuantityLabel(q) << " | " << r.n_trees << " | "
          << Dash(r.mean_sd, d) << " | " << Dash(r.median_sd, d) << " | " << Dash(r.max_sd, d)
          << " | " << Dash(r.mean_pair_difference, d) << " |\n";
      }
  return s.str();
}

CaptureMeasurement ReadMeasurementResults(const std::string& path, std::string* capture_path) {
  const json j = detail::ReadJsonFile(path);
  if (!j.is_object() || !j.contains("frames") || !j["frames"].is_array() || !j.contains("trees") ||
      !j["trees"].is_array())
    throw CaptureError(path, "is not a forsense3d measure results.json (no frames/trees)");
  auto num = [](const json& o, const char* key) {
    return o.contains(key) && o[key].is_number() ? o[key].get<double>() : kNan;
  };
  auto str = [](const json& o, const char* key) {
    return o.contains(key) && o[key].is_string() ? o[key].get<std::string>() : std::string();
  };
  auto integer = [](const json& o, const char* key, int fallback) {
    return o.contains(key) && o[key].is_number_integer() ? o[key].get<int>() : fallback;
  };
  auto pair = [&](const json& o, const char* key, int* a, int* b) {
    if (o.contains(key) && o[key].is_array() && o[key].size() == 2 &&
        o[key][0].is_number_integer() && o[key][1].is_number_integer()) {
      *a = o[key][0].get<int>();
      *b = o[key][1].get<int>();
    }
  };
  CaptureMeasurement m;
  if (capture_path) *capture_path = str(j, "capture");
  for (const json& f : j["frames"]) {
    if (!f.is_object()) throw CaptureError(path, "a frame entry is not an object");
    FrameRow r;
    r.frame = str(f, "frame");
    r.tree_id = integer(f, "tree_id", 1);
    r.method = str(f, "method");
    r.status = str(f, "status");
    r.detail = str(f, "detail");
    r.d030_cm = num(f, "d030_cm");
    r.dbh_cm = num(f, "dbh_cm");
    r.d270_cm = num(f, "d270_cm");
    r.d030_status = str(f, "d030_status");
    r.dbh_status = str(f, "dbh_status");
    r.d270_status = str(f, "d270_status");
    r.straightness = num(f, "straightness");
    r.straightness_status = str(f, "straightness_status");
    r.dbh_circle_fit_cm = num(f, "dbh_circle_fit_cm");
    r.circle_rms_cm = num(f, "circle_rms_cm");
    r.arc_coverage_deg = num(f, "arc_coverage_deg");
    r.dbh_d_tilde_cm = num(f, "dbh_d_tilde_cm");
    r.dbh_p_tilde_cm = num(f, "dbh_p_tilde_cm");
    r.dbh_width_px = num(f, "dbh_width_px");
    r.distance_m = num(f, "distance_m");
    r.lean_deg = num(f, "lean_deg");
    r.gravity = str(f, "gravity");
    if (f.contains("section_rows_px") && f["section_rows_px"].is_array())
      for (size_t i = 0; i < 3 && i < f["section_rows_px"].size(); ++i)
        if (f["section_rows_px"][i].is_number_integer())
          r.section_rows_px[i] = f["section_rows_px"][i].get<int>();
    r.trunk_pixels = integer(f, "trunk_pixels", 0);
    r.ground_pixels = integer(f, "ground_pixels", 0);
    pair(f, "trunk_seed_px", &r.trunk_seed_u, &r.trunk_seed_v);
    pair(f, "ground_seed_px", &r.ground_seed_u, &r.ground_seed_v);
    r.time_ms = num(f, "time_ms");
    m.frames.push_back(r);
  }
  for (const json& t : j["trees"]) {
    if (!t.is_object()) throw CaptureError(path, "a tree entry is not an object");
    TreeRow r;
    r.tree_id = integer(t, "tree_id", 1);
    r.method = str(t, "method");
    r.n_frames = integer(t, "n_frames", 0);
    r.n_frames_ok = integer(t, "n_frames_ok", 0);
    auto agg = [&](const char* key) {
      Aggregate a;
      a.value = a.spread = a.q1 = a.q3 = kNan;
      if (t.contains(key) && t[key].is_object()) {
        const json& o = t[key];
        a.value = num(o, "value");
        a.num_used = integer(o, "n_used", 0);
        a.num_dropped = integer(o, "n_dropped", 0);
        a.num_input = a.num_used + a.num_dropped;
        a.spread = num(o, "spread");
        a.q1 = num(o, "q1");
        a.q3 = num(o, "q3");
      }
      return a;
    };
    r.d030 = agg("d030_cm");
    r.dbh = agg("dbh_cm");
    r.d270 = agg("d270_cm");
    r.straightness = agg("straightness");
    r.lean = agg("lean_deg");
    r.diameter_rule = str(t, "diameter_rule");
    r.straightness_rule = str(t, "straightness_rule");
    r.quality = str(t, "quality");
    m.trees.push_back(r);
  }
  m.num_unreadable = integer(j, "num_unreadable_frames", 0);
  return m;
}

}  // namespace forsense3d
