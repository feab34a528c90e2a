#include "forsense3d/eval/compare.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "forsense3d/core/enum_names.hpp"
#include "forsense3d/core/robust_stats.hpp"
#include "forsense3d/eval/bins.hpp"
#include "forsense3d/measure/gravity.hpp"

namespace forsense3d {

constexpr EnumName<Level> kLevelNames[] = {{Level::kFrame, "frame"}, {Level::kTree, "tree"}};

const char* ToString(Level level) { return NameOf(kLevelNames, level); }

constexpr EnumName<BinGroup> kBinGroupNames[] = {
    {BinGroup::kAll, "all"},
    {BinGroup::kDistance, "distance"},
    {BinGroup::kTilt, "tilt"},
    {BinGroup::kCamera, "camera"},
    {BinGroup::kSweep, "sweep"},
};

const char* ToString(BinGroup group) { return NameOf(kBinGroupNames, group); }

std::string MatchedValue::Bin(BinGroup group) const {
  switch (group) {
    case BinGroup::kAll:
      return "all";
    case BinGroup::kDistance:
      return DistanceBin(distance_m);
    case BinGroup::kTilt:
      return TiltBin(tilt_deg);
    case BinGroup::kCamera:
      return camera;
    case BinGroup::kSweep:
      return SweepBin(truth_sagitta_cm, sweep_azimuth_deg);
  }
  return "all";
}

const AccuracyRow* Comparison::Find(
    Level level, Method method, Quantity quantity, BinGroup group, const std::string& bin) const {
  for (const AccuracyRow& r : accuracy)
    if (r.level == level && r.method == method && r.quantity == quantity && r.group == group &&
        r.bin == bin)
      return &r;
  return nullptr;
}

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kRepeatabilityIqrK = 1.5;  ///< the IQR rule the tree values use

/// The tape's reading for a diameter quantity; NaN for the others or when not given.
double TapeTruth(const TreeTruth& t, Quantity q) {
  for (size_t k = 0; k < kDiameters.size(); ++k)
    if (kDiameters[k] == q) return t.tape_cm[k];
  return std::numeric_limits<double>::quiet_NaN();
}

double TruthValue(const TreeTruth& t, Quantity q) {
  switch (q) {
    case Quantity::kD030:
      return t.d030_cm;
    case Quantity::kDbh:
      return t.dbh_cm;
    case Quantity::kD270:
      return t.d270_cm;
    case Quantity::kStraightness:
      return t.straightness_3d;
    case Quantity::kSagitta:
      return t.max_sagitta_cm;
    case Quantity::kLean:
      return t.lean_deg;
  }
  return kNan;
}

/// The truth tree of a capture: most stem pixels over its frames, else the first.
const TreeTruth* CaptureTree(const CaptureTruth& truth) {
  std::map<TreeId, long> pixels;
  for (const FrameTruth& f : truth.frames)
    for (size_t i = 0; i < f.tree_ids.size() && i < f.stem_pixels.size(); ++i)
      pixels[f.tree_ids[i]] += f.stem_pixels[i];
  const TreeId* best = nullptr;
  long most = -1;
  for (const auto& [id, n] : pixels)
    if (n > most) most = n, best = &id;
  if (const TreeTruth* t = best ? truth.FindTree(*best) : nullptr) return t;
  return truth.trees.empty() ? nullptr : &truth.trees.front();
}

struct FrameContext {
  const TreeTruth* tree = nullptr;
  double distance_m = kNan, tilt_deg = kNan, camera_height_m = kNan, sweep_azimuth_deg = kNan;
  std::array<double, 2> stem_span_m = {kNan, kNan};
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
          ctx.sweep_azimuth_deg = i < f.sweep_azimuth_deg.size() ? f.sweep_azimuth_deg[i] : kNan;
          ctx.stem_span_m =
              i < f.stem_span_m.size() ? f.stem_span_m[i] : std::array<double, 2>{kNan, kNan};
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

/// Per (method, quantity): each tree's ok per-frame values, for repeatability.
using PerTreeValues = std::map<std::pair<Method, Quantity>, std::vector<std::vector<double>>>;

/// Matches one capture's frame and tree rows to its truth.
void MatchCapture(const CaptureForComparison& c, Comparison* out, PerTreeValues* per_tree) {
  const TreeTruth* main_tree = CaptureTree(c.truth);
  if (!main_tree) return;
  const std::string camera = std::to_string(c.capture.info.depth.width_px) + "x" +
                             std::to_string(c.capture.info.depth.height_px);
  std::map<Method, std::vector<double>> dist, tilt, height, sweep;  // per method, for trees
  std::map<Method, std::map<Quantity, std::vector<double>>> ok_values;
  for (const FrameRow& r : c.measurement.frames) {
    if (r.method == Method::k3d && std::isfinite(r.bucking_value) &&
        std::isfinite(r.fixed_logs_value)) {
      ++out->bucking.frames;
      out->bucking.optimal_value += r.bucking_value;
      out->bucking.fixed_value += r.fixed_logs_value;
      if (r.bucking_value > r.fixed_logs_value + 1e-9) ++out->bucking.frames_gaining;
      if (r.fixed_logs_value > 0.0) {
        ++out->bucking.frames_with_fixed_log;
        out->bucking.optimal_value_there += r.bucking_value;
        out->bucking.fixed_value_there += r.fixed_logs_value;
      }
    }
    const FrameContext ctx = ContextOf(c, r.frame, main_tree);
    if (ctx.tree == main_tree) {  // the tree row's bins come from its own tree's frames
      dist[r.method].push_back(ctx.distance_m);
      tilt[r.method].push_back(ctx.tilt_deg);
      height[r.method].push_back(ctx.camera_height_m);
      sweep[r.method].push_back(ctx.sweep_azimuth_deg);
    }
    for (Quantity q : kComparedQuantities) {
      MatchedValue v;
      v.capture = c.name;
      v.frame = r.frame;
      v.method = r.method;
      v.quantity = q;
      v.tree_id = ctx.tree->tree_id;
      v.truth = TruthValue(*ctx.tree, q);
      if (!std::isfinite(v.truth)) continue;
      v.estimate = r.ok() || (IsDiameter(q) && r.HeightOk(HeightIndex(q))) ? r.Value(q) : kNan;
      v.distance_m = ctx.distance_m;
      v.tilt_deg = ctx.tilt_deg;
      v.camera_height_m = ctx.camera_height_m;
      v.camera = camera;
      v.truth_sagitta_cm = ctx.tree->max_sagitta_cm;
      v.truth_tape_cm = TapeTruth(*ctx.tree, q);
      v.sweep_azimuth_deg = ctx.sweep_azimuth_deg;
      v.stem_span_m = ctx.stem_span_m;
      if (std::isfinite(v.estimate) && ctx.tree == main_tree)
        ok_values[r.method][q].push_back(v.estimate);
      out->frame_values.push_back(v);
    }
  }
  for (const TreeRow& t : c.measurement.trees) {
    for (Quantity q : kComparedQuantities) {
      MatchedValue v;
      v.capture = c.name;
      v.method = t.method;
      v.quantity = q;
      v.tree_id = main_tree->tree_id;
      v.truth = TruthValue(*main_tree, q);
      if (!std::isfinite(v.truth)) continue;
      v.estimate = t.Get(q).value;
      v.distance_m = MedianOfFinite(dist[t.method]);
      v.tilt_deg = MedianOfFinite(tilt[t.method]);
      v.camera_height_m = MedianOfFinite(height[t.method]);
      v.camera = camera;
      v.truth_sagitta_cm = main_tree->max_sagitta_cm;
      v.truth_tape_cm = TapeTruth(*main_tree, q);
      // The first frame's view: a tree's frames see it from nearly one place.
      v.sweep_azimuth_deg = sweep[t.method].empty() ? kNan : sweep[t.method].front();
      v.stem_span_m = {kNan, kNan};
      out->tree_values.push_back(v);
    }
  }
  for (auto& [method, by_q] : ok_values)
    for (auto& [q, values] : by_q) (*per_tree)[{method, q}].push_back(values);
}

/// The accuracy rows of one level: per method and quantity, every bin of every group.
void AccuracyRows(Level level, const std::vector<MatchedValue>& values, Comparison* out) {
  std::set<Method> methods;
  for (const MatchedValue& v : out->frame_values) methods.insert(v.method);
  for (const MatchedValue& v : out->tree_values) methods.insert(v.method);
  for (Method m : methods)
    for (Quantity q : kComparedQuantities) {
      // group -> bin -> (estimates, truths)
      std::map<BinGroup, std::map<std::string, std::pair<std::vector<double>, std::vector<double>>>>
          bins;
      for (const MatchedValue& v : values) {
        if (v.method != m || v.quantity != q) continue;
        for (BinGroup g : kBinGroups) {
          auto& [e, t] = bins[g][v.Bin(g)];
          e.push_back(v.estimate);
          t.push_back(v.truth);
        }
      }
      for (BinGroup g : kBinGroups) {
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
          out->accuracy.push_back(row);
        }
      }
    }
}

/// Repeatability: spread within each tree after the IQR rule; pair differences are averaged
/// within a tree first, so that trees with many frames do not dominate.
void RepeatabilityRows(const PerTreeValues& per_tree, Comparison* out) {
  for (const auto& [key, trees] : per_tree) {
    RepeatabilityRow r;
    r.method = key.first;
    r.quantity = key.second;
    std::vector<double> sds, pair_means;
    for (const std::vector<double>& values : trees) {
      const Aggregate a = AggregateIqr(values, AggregateRule::kMean, kRepeatabilityIqrK);
      if (a.num_used < 2) continue;
      std::vector<double> used;
      for (size_t i = 0; i < values.size(); ++i)
        if (a.kept[i]) used.push_back(values[i]);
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
    r.median_sd = MedianOfFinite(sds);
    r.max_sd = *std::max_element(sds.begin(), sds.end());
    r.mean_pair_difference = sum_pairs / static_cast<double>(pair_means.size());
    out->repeatability.push_back(r);
  }
}

}  // namespace

Comparison CompareWithTruth(const std::vector<CaptureForComparison>& captures) {
  Comparison out;
  PerTreeValues per_tree;
  for (const CaptureForComparison& c : captures) MatchCapture(c, &out, &per_tree);
  AccuracyRows(Level::kFrame, out.frame_values, &out);
  AccuracyRows(Level::kTree, out.tree_values, &out);
  RepeatabilityRows(per_tree, &out);
  return out;
}

}  // namespace forsense3d
