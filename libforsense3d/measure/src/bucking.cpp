#include "forsense3d/measure/bucking.hpp"

#include <algorithm>
#include <cmath>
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
  for (int i = 0; i < n; ++i) out.push_back(p.min_length_m + i * p.length_step_m);
  return out;
}

/// Grid steps a log of nominal length `length_m` takes with its trim and the kerf above it.
int Cells(double length_m, const BuckingParams& p) {
  return std::max(1,
                  static_cast<int>(std::ceil((length_m + p.trim_m + p.kerf_m) / p.grid_m - 1e-9)));
}

/// MeasureLog's figures without the product's name (the optimiser tries many logs and keeps
/// few): `log` keeps its product and name.
void MeasureLogFigures(const StemTaper& t,
                       const BuckingParams& params,
                       const LogProduct& prod,
                       double from_m,
                       double length_m,
                       BuckedLog& log) {
  log.from_m = from_m;
  log.length_m = length_m;
  log.to_m = from_m + length_m;
  log.cut_m = log.to_m + params.trim_m;
  if (t.status != MeasureStatus::kOk || from_m < t.from_m() - 1e-9 || log.cut_m > t.to_m() + 1e-9) {
    log.volume_m3 = log.sweep_cm_per_m = log.small_end_diameter_cm = log.straightness =
        std::numeric_limits<double>::quiet_NaN();
    log.value = 0.0;
    return;
  }
  log.volume_m3 = VolumeBetweenM3(t, log.from_m, log.to_m, params.volume);
  log.small_end_diameter_cm = 100.0 * t.DiameterAt(log.to_m) - prod.bark_deduction_cm;
  // The log's own sagitta: the largest distance of the centre line from its chord.
  const Eigen::Vector3d a = t.CentreAt(log.from_m), b = t.CentreAt(log.to_m);
  const Eigen::Vector3d dir = (b - a).normalized();
  double md = 0.0, dmd = t.DiameterAt(log.from_m);
  for (size_t i = 0; i < t.heights_m.size(); ++i) {
    if (t.heights_m[i] <= log.from_m || t.heights_m[i] >= log.to_m) continue;
    const Eigen::Vector3d v = t.centres_in_stem[i] - a;
    const double dist = (v - v.dot(dir) * dir).norm();
    if (dist > md) {
      md = dist;
      dmd = t.diameters_m[i];
    }
  }
  log.sweep_cm_per_m = 100.0 * md / length_m;
  log.straightness = 1.0 - md / dmd;
  const bool meets = log.small_end_diameter_cm >= prod.min_small_end_diameter_cm - 1e-9 &&
                     log.sweep_cm_per_m <= prod.max_sweep_cm_per_m + 1e-9;
  log.value = meets ? prod.value_per_m3 * log.volume_m3 *
                          (prod.straightness_weighted ? std::max(0.0, log.straightness) : 1.0)
                    : 0.0;
}

}  // namespace

BuckedLog MeasureLog(
    const StemTaper& t, const BuckingParams& params, int product, double from_m, double length_m) {
  const LogProduct& prod = params.products.at(static_cast<size_t>(product));
  BuckedLog log;
  log.product = product;
  log.product_name = prod.name;
  MeasureLogFigures(t, params, prod, from_m, length_m, log);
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
  BuckedLog log;  // each log tried, its figures only (MeasureLog for those kept)
  for (int k = k_max - 1; k >= 0; --k) {
    best[k] = best[k + 1];  // waste one grid step
    choice[k] = Choice{};
    for (int pi = 0; pi < static_cast<int>(p.products.size()); ++pi)
      for (double len : lengths[static_cast<size_t>(pi)]) {
        MeasureLogFigures(t, p, p.products[static_cast<size_t>(pi)], base + k * p.grid_m, len, log);
        if (!(log.value > 0.0)) continue;
        const int c = Cells(len, p);
        const double v = log.value + (k + c <= k_max ? best[k + c] : 0.0);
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
