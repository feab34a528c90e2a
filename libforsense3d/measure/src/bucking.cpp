#include "forsense3d/measure/bucking.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

namespace forsense3d {

void LogProduct::Check() const {
  const std::string who = "LogProduct \"" + name + "\": ";
  if (name.empty()) throw std::invalid_argument("LogProduct: name must not be empty");
  // Logs are at most 100 m (no stem is taller) in at most 10,000 lengths.
  if (!(min_length_m > 0.0 && max_length_m >= min_length_m && max_length_m <= 100.0))
    throw std::invalid_argument(who + "need 0 < min_length_m <= max_length_m <= 100");
  if (max_length_m > min_length_m &&
      !(length_step_m > 0.0 && (max_length_m - min_length_m) / length_step_m <= 10000.0))
    throw std::invalid_argument(
        who + "length_step_m must be > 0 and give at most 10000 lengths when lengths vary");
  if (!(min_small_end_diameter_cm >= 0.0))
    throw std::invalid_argument(who + "min_small_end_diameter_cm must be >= 0");
  if (!(max_sweep_cm_per_m >= 0.0))
    throw std::invalid_argument(who + "max_sweep_cm_per_m must be >= 0");
  if (!(value_per_m3 >= 0.0)) throw std::invalid_argument(who + "value_per_m3 must be >= 0");
  if (!(bark_deduction_cm >= 0.0))
    throw std::invalid_argument(who + "bark_deduction_cm must be >= 0");
}

std::vector<LogProduct> BuckingParams::DefaultProducts() {
  LogProduct saw;  // the member defaults: a 2.4 m sawlog
  LogProduct short_saw{"short sawlog", 1.2, 2.1, 0.3, 12.0, 1.5, 60.0, 1.0, false};
  LogProduct pulp{"pulpwood", 1.2, 3.6, 0.6, 5.0, 5.0, 25.0, 0.5, false};
  return {saw, short_saw, pulp};
}

void BuckingParams::Check() const {
  if (products.empty()) throw std::invalid_argument("BuckingParams: no log products");
  for (const LogProduct& p : products) p.Check();
  if (!(kerf_m >= 0.0 && kerf_m <= 1.0))
    throw std::invalid_argument("BuckingParams: kerf_m must be in [0, 1]");
  if (!(trim_m >= 0.0 && trim_m <= 10.0))
    throw std::invalid_argument("BuckingParams: trim_m must be in [0, 10]");
  if (!(grid_m >= 0.005 && grid_m <= 10.0))
    throw std::invalid_argument("BuckingParams: grid_m must be in [0.005, 10]");
  volume.Check();
}

namespace {

std::vector<double> Lengths(const LogProduct& p) {
  std::vector<double> out;
  if (p.max_length_m <= p.min_length_m) return {p.min_length_m};
  const int n =
      static_cast<int>(std::floor((p.max_length_m - p.min_length_m) / p.length_step_m + 1e-9)) + 1;
  out.reserve(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) out.push_back(p.min_length_m + i * p.length_step_m);
  return out;
}

/// Grid steps a log of nominal length `length_m` takes with its trim and the kerf above it.
int Cells(double length_m, const BuckingParams& p) {
  return std::max(1,
                  static_cast<int>(std::ceil((length_m + p.trim_m + p.kerf_m) / p.grid_m - 1e-9)));
}

/// A log's figures that do not depend on its product: where it lies on the taper, its small
/// end's diameter over bark and its sagitta. `fits`: the log and its trim lie on the taper.
struct LogShape {
  double from_m = 0.0, length_m = 0.0, to_m = 0.0, cut_m = 0.0;
  bool fits = false;
  double small_end_m = 0.0, sweep_cm_per_m = 0.0, straightness = 0.0;
};

/// The taper at a log's butt, shared by the logs of every length cut there.
struct LogButt {
  double from_m = 0.0;
  Eigen::Vector3d centre;
  double diameter_m = 0.0;
  int hint = 0;  ///< the taper's sample pair there (StemTaper::DiameterAt)
};

LogButt ButtAt(const StemTaper& t, double from_m) {
  LogButt b;
  b.from_m = from_m;
  b.centre = t.CentreAt(from_m, &b.hint);
  b.diameter_m = t.DiameterAt(from_m, &b.hint);
  return b;
}

LogShape ShapeOf(const StemTaper& t,
                 const BuckingParams& params,
                 const LogButt& butt,
                 double length_m) {
  LogShape s;
  s.from_m = butt.from_m;
  s.length_m = length_m;
  s.to_m = s.from_m + length_m;
  s.cut_m = s.to_m + params.trim_m;
  s.fits = t.status == MeasureStatus::kOk && !(s.from_m < t.from_m() - 1e-9) &&
           !(s.cut_m > t.to_m() + 1e-9);
  if (!s.fits) return s;
  int hint = butt.hint;
  s.small_end_m = t.DiameterAt(s.to_m, &hint);
  // The log's own sagitta: the largest distance of the centre line from its chord.
  const Eigen::Vector3d a = butt.centre, b = t.CentreAt(s.to_m, &hint);
  const Eigen::Vector3d dir = (b - a).normalized();
  double md = 0.0, dmd = butt.diameter_m;
  // The samples strictly between the ends (the heights ascend, as DiameterAt reads them).
  const auto first = std::upper_bound(t.heights_m.begin(), t.heights_m.end(), s.from_m);
  for (size_t i = static_cast<size_t>(first - t.heights_m.begin());
       i < t.heights_m.size() && t.heights_m[i] < s.to_m;
       ++i) {
    const Eigen::Vector3d v = t.centres_in_stem[i] - a;
    const double dist = (v - v.dot(dir) * dir).norm();
    if (dist > md) {
      md = dist;
      dmd = t.diameters_m[i];
    }
  }
  s.sweep_cm_per_m = 100.0 * md / length_m;
  s.straightness = 1.0 - md / dmd;
  return s;
}

/// Whether a log of this shape meets the product's small end and sweep.
bool Meets(const LogShape& s, const LogProduct& prod) {
  return 100.0 * s.small_end_m - prod.bark_deduction_cm >= prod.min_small_end_diameter_cm - 1e-9 &&
         s.sweep_cm_per_m <= prod.max_sweep_cm_per_m + 1e-9;
}

/// A log's price as the product, where it meets it: its gross volume priced, weighted by its
/// straightness where the product says so.
double PriceOf(const LogShape& s, const LogProduct& prod, double volume_m3) {
  return prod.value_per_m3 * volume_m3 *
         (prod.straightness_weighted ? std::max(0.0, s.straightness) : 1.0);
}

}  // namespace

BuckedLog MeasureLog(
    const StemTaper& t, const BuckingParams& params, int product, double from_m, double length_m) {
  const LogProduct& prod = params.products.at(static_cast<size_t>(product));
  BuckedLog log;
  log.product = product;
  log.product_name = prod.name;
  const LogShape s = ShapeOf(t, params, ButtAt(t, from_m), length_m);
  log.from_m = s.from_m;
  log.length_m = s.length_m;
  log.to_m = s.to_m;
  log.cut_m = s.cut_m;
  if (!s.fits) {
    log.volume_m3 = log.sweep_cm_per_m = log.small_end_diameter_cm = log.straightness =
        std::numeric_limits<double>::quiet_NaN();
    log.value = 0.0;
    return log;
  }
  log.volume_m3 = VolumeBetweenM3(t, log.from_m, log.to_m, params.volume);
  log.small_end_diameter_cm = 100.0 * s.small_end_m - prod.bark_deduction_cm;
  log.sweep_cm_per_m = s.sweep_cm_per_m;
  log.straightness = s.straightness;
  log.value = Meets(s, prod) ? PriceOf(s, prod, log.volume_m3) : 0.0;
  return log;
}

namespace {

BuckingPlan EmptyPlan(const StemTaper& t) {
  BuckingPlan plan;
  plan.status = t.status == MeasureStatus::kOk ? MeasureStatus::kOk : t.status;
  plan.from_m = t.from_m();
  plan.to_m = t.to_m();
  return plan;
}

void AddLog(BuckingPlan& plan, const BuckedLog& log) {
  plan.logs.push_back(log);
  plan.total_value += log.value;
  plan.total_volume_m3 += log.volume_m3;
}

}  // namespace

BuckingPlan OptimiseBucking(const StemTaper& t, const BuckingParams& p) {
  p.Check();
  BuckingPlan plan = EmptyPlan(t);
  if (plan.status != MeasureStatus::kOk) return plan;
  const double base = t.from_m();
  const int k_max = static_cast<int>(std::floor((t.to_m() - base) / p.grid_m + 1e-9));
  // best[k]: the greatest value of the stem above cut k; choice[k]: the log that starts
  // there in that plan (product < 0: waste one step).
  struct Choice {
    int product = -1;
    double length_m = 0.0;
    int cells = 1;
  };
  std::vector<double> best(static_cast<size_t>(k_max) + 2, 0.0);
  std::vector<Choice> choice(static_cast<size_t>(k_max) + 1);
  std::vector<std::vector<double>> lengths;  // per product, made once
  for (const LogProduct& prod : p.products) lengths.push_back(Lengths(prod));
  // Each log tried: its value only (MeasureLog for those kept). Products that share a length
  // share its shape and volume at each cut, and the volume is found only for a log that meets
  // a product's small end and sweep: the same values as MeasureLog's.
  struct Tried {
    LogShape shape;
    std::optional<double> volume_m3;  ///< once a product it meets asks for it
  };
  std::vector<Tried> tried;
  for (int k = k_max - 1; k >= 0; --k) {
    best[k] = best[k + 1];  // waste one grid step
    choice[k] = Choice{};
    tried.clear();
    const LogButt butt = ButtAt(t, base + k * p.grid_m);
    for (int pi = 0; pi < static_cast<int>(p.products.size()); ++pi)
      for (double len : lengths[static_cast<size_t>(pi)]) {
        const LogProduct& prod = p.products[static_cast<size_t>(pi)];
        auto it = std::find_if(
            tried.begin(), tried.end(), [&](const Tried& x) { return x.shape.length_m == len; });
        if (it == tried.end()) {
          tried.push_back({ShapeOf(t, p, butt, len), std::nullopt});
          it = tried.end() - 1;
        }
        if (!it->shape.fits || !Meets(it->shape, prod)) continue;
        if (!it->volume_m3)
          it->volume_m3 = VolumeBetweenM3(t, it->shape.from_m, it->shape.to_m, p.volume);
        const double value = PriceOf(it->shape, prod, *it->volume_m3);
        if (!(value > 0.0)) continue;
        const int c = Cells(len, p);
        const double v = value + (k + c <= k_max ? best[k + c] : 0.0);
        if (v > best[k] + 1e-12) {
          best[k] = v;
          choice[k] = Choice{pi, len, c};
        }
      }
  }
  for (int k = 0; k < k_max;) {
    const Choice& c = choice[k];
    if (c.product < 0) {
      ++k;
      continue;
    }
    AddLog(plan, MeasureLog(t, p, c.product, base + k * p.grid_m, c.length_m));
    k += c.cells;
  }
  return plan;
}

BuckingPlan BuckFixedLengths(const StemTaper& t, double length_m, const BuckingParams& p) {
  p.Check();
  if (!(length_m > 0.0)) throw std::invalid_argument("BuckFixedLengths: length_m must be > 0");
  BuckingPlan plan = EmptyPlan(t);
  if (plan.status != MeasureStatus::kOk) return plan;
  const int cells = Cells(length_m, p);
  for (double from = t.from_m(); from + length_m + p.trim_m <= t.to_m() + 1e-9;
       from += cells * p.grid_m) {
    BuckedLog best;
    for (int pi = 0; pi < static_cast<int>(p.products.size()); ++pi) {
      const std::vector<double> lengths = Lengths(p.products[static_cast<size_t>(pi)]);
      if (std::none_of(lengths.begin(), lengths.end(), [&](double l) {
            return std::abs(l - length_m) < 1e-6;
          }))
        continue;  // the product has no log of this length
      const BuckedLog log = MeasureLog(t, p, pi, from, length_m);
      if (log.value > best.value) best = log;
    }
    if (best.value > 0.0) AddLog(plan, best);
  }
  return plan;
}

}  // namespace forsense3d
