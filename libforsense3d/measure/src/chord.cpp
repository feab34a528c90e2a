#include "forsense3d/measure/chord.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <mutex>
#include <stdexcept>

#include "forsense3d/core/enum_names.hpp"
#include "forsense3d/io/atomic_write.hpp"

namespace forsense3d {
namespace {

// sqrt(1 + t^2) - 1 without cancellation for small t.
double Sqrt1pSqM1(double t) { return t * t / (std::sqrt(1.0 + t * t) + 1.0); }

// p~ / p as a function of the angular half-width T = tan(beta_h) = l / (2p). The geometry at a
// given T is the same up to scale, so the ratio depends on T alone.
double DepthRatio(double t, ChordModel model) {
  if (model == ChordModel::kPaper) {
    // Eq. (21) with l / d = 1 / sqrt(1 + T^2), sqrt(d^2 - l^2) = 2 p T^2,
    // d^2 / (4 l p) = T (1 + T^2) / 2 and asin(1 / sqrt(1 + T^2)) = pi/2 - atan(T).
    return 1.0 + 0.5 * t * t - 0.5 * t * (1.0 + t * t) * (0.5 * M_PI - std::atan(t));
  }
  // Rays with tangent s uniform in [-T, T] from O to a circle of radius r centred at distance
  // D on the axis hit it at depth z(s) = (D - sqrt(r^2 - (D^2 - r^2) s^2)) / (1 + s^2). The mean
  // over s, with s = T sin(theta), is
  //   p~ = D atan(T) / T - (r / 2) (pi / sqrt(1 + T^2) - (pi / T^2) (1 - 1 / sqrt(1 + T^2))),
  // and with D = p (1 + T^2), r = p T sqrt(1 + T^2):
  //   p~ / p = (1 + T^2) atan(T) / T - pi T / 2 + (pi / (2 T)) (sqrt(1 + T^2) - 1).
  if (t < 1e-6) return 1.0;  // limit T -> 0
  return (1.0 + t * t) * std::atan(t) / t - 0.5 * M_PI * t + 0.5 * M_PI / t * Sqrt1pSqM1(t);
}

// T = l / (2p) of a circle (d, p): l^2 = 2 p (sqrt(p^2 + d^2) - p) (Eq. 19 solved for l).
double HalfWidthTangent(double d, double p) {
  const double l = std::sqrt(2.0 * p * (std::hypot(p, d) - p));
  return l / (2.0 * p);
}

}  // namespace

constexpr EnumName<ChordModel> kChordModelNames[] = {
    {ChordModel::kPaper, "paper"},
    {ChordModel::kRayExact, "ray"},
};

const char* ToString(ChordModel model) { return NameOf(kChordModelNames, model); }

ChordModel ParseChordModel(const std::string& name) {
  if (name == "ray-exact") return ChordModel::kRayExact;  // the model's full name
  return ValueOf(kChordModelNames, name, "chord model");
}

double ChordDiameter(double l, double p) { return l / (2.0 * p) * std::sqrt(l * l + 4.0 * p * p); }

double CentreDistance(double d, double p) { return 0.5 * (p + std::hypot(p, d)); }

double MeanArcDepth(double d, double p, ChordModel model) {
  return p * DepthRatio(HalfWidthTangent(d, p), model);
}

ChordObservation ForwardChord(double d, double p, ChordModel model) {
  const double t = HalfWidthTangent(d, p);
  const double p_tilde = p * DepthRatio(t, model);
  // Eq. (22): l~ = l p~ / p = 2 T p~; Eq. (23): d~ = (l~ / (2 p~)) sqrt(l~^2 + 4 p~^2).
  return {ChordDiameter(2.0 * t * p_tilde, p_tilde), p_tilde};
}

ChordObservation InvertChordExact(double d_tilde, double p_tilde, ChordModel model) {
  const double q = d_tilde / (2.0 * p_tilde);  // = T sqrt(1 + T^2)
  const double t = std::sqrt(0.5 * (std::sqrt(1.0 + 4.0 * q * q) - 1.0));
  const double ratio = DepthRatio(t, model);
  return {d_tilde / ratio, p_tilde / ratio};
}

void ChordLutParams::Check() const {
  if (!(d_min_cm > 0.0 && d_max_cm > d_min_cm))
    throw std::invalid_argument("ChordLutParams: need 0 < d_min_cm < d_max_cm");
  if (!(p_min_cm > 0.0 && p_max_cm > p_min_cm))
    throw std::invalid_argument("ChordLutParams: need 0 < p_min_cm < p_max_cm");
  if (m1 < 2 || n1 < 2) throw std::invalid_argument("ChordLutParams: m1 and n1 must be >= 2");
  if (m2 < 2 || n2 < 2) throw std::invalid_argument("ChordLutParams: m2 and n2 must be >= 2");
}

ChordLut ChordLut::Build(const ChordLutParams& params) {
  params.Check();
  ChordLut lut;
  lut.params_ = params;
  const int m1 = params.m1, n1 = params.n1, m2 = params.m2, n2 = params.n2;
  const double dd = (params.d_max_cm - params.d_min_cm) / (m1 - 1);
  const double dp = (params.p_max_cm - params.p_min_cm) / (n1 - 1);
  auto forward = [&](int i, int j) {
    return ForwardChord(params.d_min_cm + i * dd, params.p_min_cm + j * dp, params.model);
  };
  // Ranges of (d~, p~) over the sampled (d, p): the map is monotone in each argument, so the
  // extremes lie on the grid's edges.
  double dt_min = std::numeric_limits<double>::max(), dt_max = 0.0;
  double pt_min = std::numeric_limits<double>::max(), pt_max = 0.0;
  auto extend = [&](int i, int j) {
    const ChordObservation o = forward(i, j);
    dt_min = std::min(dt_min, o.d_tilde);
    dt_max = std::max(dt_max, o.d_tilde);
    pt_min = std::min(pt_min, o.p_tilde);
    pt_max = std::max(pt_max, o.p_tilde);
  };
  for (int i = 0; i < m1; ++i) {
    extend(i, 0);
    extend(i, n1 - 1);
  }
  for (int j = 0; j < n1; ++j) {
    extend(0, j);
    extend(m1 - 1, j);
  }
  std::vector<ChordObservation> row0(n1), row1(n1);
  for (int j = 0; j < n1; ++j) row0[j] = forward(0, j);
  lut.dt_min_ = dt_min;
  lut.dt_max_ = dt_max;
  lut.pt_min_ = pt_min;
  lut.pt_max_ = pt_max;
  lut.table_.assign(static_cast<size_t>(m2) * n2, std::numeric_limits<float>::quiet_NaN());
  const double sx = (m2 - 1) / (dt_max - dt_min);  // LUT index per cm of d~
  const double sy = (n2 - 1) / (pt_max - pt_min);

  // Barycentric interpolation of d over the two triangles of each (d, p) sample cell, written
  // to the LUT nodes the triangle covers.
  auto raster = [&](const double(&x)[3], const double(&y)[3], const double(&val)[3]) {
    const double x0 = std::min({x[0], x[1], x[2]}), x1 = std::max({x[0], x[1], x[2]});
    const double y0 = std::min({y[0], y[1], y[2]}), y1 = std::max({y[0], y[1], y[2]});
    const int i0 = std::max(0, static_cast<int>(std::ceil(x0 - 1e-9)));
    const int i1 = std::min(m2 - 1, static_cast<int>(std::floor(x1 + 1e-9)));
    const int j0 = std::max(0, static_cast<int>(std::ceil(y0 - 1e-9)));
    const int j1 = std::min(n2 - 1, static_cast<int>(std::floor(y1 + 1e-9)));
    if (i0 > i1 || j0 > j1) return;
    const double det = (y[1] - y[2]) * (x[0] - x[2]) + (x[2] - x[1]) * (y[0] - y[2]);
    if (std::abs(det) < 1e-300) return;
    for (int i = i0; i <= i1; ++i)
      for (int j = j0; j <= j1; ++j) {
        const double a = ((y[1] - y[2]) * (i - x[2]) + (x[2] - x[1]) * (j - y[2])) / det;
        const double b = ((y[2] - y[0]) * (i - x[2]) + (x[0] - x[2]) * (j - y[2])) / det;
        const double c = 1.0 - a - b;
        if (a < -1e-9 || b < -1e-9 || c < -1e-9) continue;
        lut.table_[static_cast<size_t>(i) * n2 + j] =
            static_cast<float>(a * val[0] + b * val[1] + c * val[2]);
      }
  };
  for (int i = 0; i + 1 < m1; ++i) {
    for (int j = 0; j < n1; ++j) row1[j] = forward(i + 1, j);
    const double d0 = params.d_min_cm + i * dd, d1 = d0 + dd;
    for (int j = 0; j + 1 < n1; ++j) {
      const ChordObservation &a = row0[j], &b = row0[j + 1], &c = row1[j], &e = row1[j + 1];
      const double ax = (a.d_tilde - dt_min) * sx, ay = (a.p_tilde - pt_min) * sy;
      const double bx = (b.d_tilde - dt_min) * sx, by = (b.p_tilde - pt_min) * sy;
      const double cx = (c.d_tilde - dt_min) * sx, cy = (c.p_tilde - pt_min) * sy;
      const double ex = (e.d_tilde - dt_min) * sx, ey = (e.p_tilde - pt_min) * sy;
      raster({ax, bx, ex}, {ay, by, ey}, {d0, d0, d1});
      raster({ax, ex, cx}, {ay, ey, cy}, {d0, d1, d1});
    }
    std::swap(row0, row1);
  }
  return lut;
}

namespace {

// Bump the last two characters whenever a forward model (DepthRatio) changes, so that tables
// cached by an older build are rebuilt.
constexpr char kMagic[8] = {'F', '3', 'D', 'L', 'U', 'T', '0', '1'};

}  // namespace

void ChordLut::Save(const std::string& path) const {
  std::string bytes(kMagic, sizeof(kMagic));
  auto put = [&](const void* p, size_t n) { bytes.append(static_cast<const char*>(p), n); };
  const int32_t model = static_cast<int32_t>(params_.model);
  const int32_t ints[4] = {params_.m1, params_.n1, params_.m2, params_.n2};
  const double ranges[8] = {params_.d_min_cm,
                            params_.d_max_cm,
                            params_.p_min_cm,
                            params_.p_max_cm,
                            dt_min_,
                            dt_max_,
                            pt_min_,
                            pt_max_};
  put(&model, sizeof(model));
  put(ints, sizeof(ints));
  put(ranges, sizeof(ranges));
  put(table_.data(), table_.size() * sizeof(float));
  WriteFileAtomic(path, bytes);
}

bool ChordLut::Load(const std::string& path, const ChordLutParams& params, ChordLut* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  char magic[8];
  int32_t model = 0, ints[4] = {0, 0, 0, 0};
  double ranges[8];
  in.read(magic, sizeof(magic));
  in.read(reinterpret_cast<char*>(&model), sizeof(model));
  in.read(reinterpret_cast<char*>(ints), sizeof(ints));
  in.read(reinterpret_cast<char*>(ranges), sizeof(ranges));
  if (!in || std::memcmp(magic, kMagic, sizeof(kMagic)) != 0) return false;
  if (model != static_cast<int32_t>(params.model) || ints[0] != params.m1 || ints[1] != params.n1 ||
      ints[2] != params.m2 || ints[3] != params.n2 || ranges[0] != params.d_min_cm ||
      ranges[1] != params.d_max_cm || ranges[2] != params.p_min_cm || ranges[3] != params.p_max_cm)
    return false;
  for (int i = 4; i < 8; i += 2)
    if (!std::isfinite(ranges[i]) || !std::isfinite(ranges[i + 1]) ||
        !(ranges[i + 1] > ranges[i]) || !std::isfinite(ranges[i + 1] - ranges[i]))
      return false;  // a width that overflows would make every query's index NaN
  ChordLut lut;
  lut.params_ = params;
  lut.dt_min_ = ranges[4];
  lut.dt_max_ = ranges[5];
  lut.pt_min_ = ranges[6];
  lut.pt_max_ = ranges[7];
  lut.table_.resize(static_cast<size_t>(params.m2) * params.n2);
  in.read(reinterpret_cast<char*>(lut.table_.data()),
          static_cast<std::streamsize>(lut.table_.size() * sizeof(float)));
  if (in.gcount() != static_cast<std::streamsize>(lut.table_.size() * sizeof(float))) return false;
  *out = std::move(lut);
  return true;
}

const ChordLut& ChordLut::Default(ChordModel model, const std::string& cache_dir) {
  static std::once_flag once[2];
  static ChordLut luts[2];
  const int k = model == ChordModel::kPaper ? 0 : 1;
  std::call_once(once[k], [&] {
    ChordLutParams p;
    p.model = model;
    const std::string path =
        cache_dir.empty() ? "" : cache_dir + "/chord-lut-" + ToString(model) + "-v1.bin";
    if (!path.empty() && Load(path, p, &luts[k])) return;
    luts[k] = Build(p);
    if (!path.empty()) {
      try {
        luts[k].Save(path);
      } catch (const std::exception&) {
        // A cache that cannot be written only costs the next run a rebuild.
      }
    }
  });
  return luts[k];
}

std::string ChordLut::DefaultCacheDir() {
  if (const char* dir = std::getenv("FORSENSE3D_CACHE_DIR")) return dir;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME")) return std::string(xdg) + "/forsense3d";
  if (const char* home = std::getenv("HOME")) return std::string(home) + "/.cache/forsense3d";
  return "";
}

ChordLutQuery ChordLut::Query(double d_tilde, double p_tilde) const {
  ChordLutQuery q;
  if (!std::isfinite(d_tilde) || !std::isfinite(p_tilde)) return q;
  const double x = (d_tilde - dt_min_) * (params_.m2 - 1) / (dt_max_ - dt_min_);
  const double y = (p_tilde - pt_min_) * (params_.n2 - 1) / (pt_max_ - pt_min_);
  if (!(x >= 0.0 && y >= 0.0 && x <= params_.m2 - 1 && y <= params_.n2 - 1)) return q;  // NaN too
  const int i = std::min(static_cast<int>(x), params_.m2 - 2);
  const int j = std::min(static_cast<int>(y), params_.n2 - 2);
  const double fx = x - i, fy = y - j;
  const double v00 = Node(i, j), v01 = Node(i, j + 1), v10 = Node(i + 1, j),
               v11 = Node(i + 1, j + 1);
  if (std::isnan(v00) || std::isnan(v01) || std::isnan(v10) || std::isnan(v11)) return q;
  q.in_range = true;
  q.d_cm = (1 - fx) * (1 - fy) * v00 + (1 - fx) * fy * v01 + fx * (1 - fy) * v10 + fx * fy * v11;
  return q;
}

ChordSolution SolveChord(const std::vector<Eigen::Vector2d>& pts,
                         const std::vector<uint8_t>* keep,
                         double width_tan,
                         const ChordLut& lut) {
  double sum = 0.0;
  int n = 0;
  for (size_t i = 0; i < pts.size(); ++i)
    if (!keep || (*keep)[i]) {
      sum += pts[i].y();
      ++n;
    }
  // The LUT is tabulated in centimetres.
  const double p_tilde_cm = 100.0 * sum / std::max(n, 1);           // Eq. (20)
  const double l_tilde_cm = p_tilde_cm * width_tan;                 // Eq. (22)
  const double d_tilde_cm = ChordDiameter(l_tilde_cm, p_tilde_cm);  // Eq. (23)
  const ChordLutQuery q = lut.Query(d_tilde_cm, p_tilde_cm);
  ChordSolution s;
  s.in_range = q.in_range;
  s.mean_chord_depth_m = p_tilde_cm / 100.0;
  s.initial_diameter_m = d_tilde_cm / 100.0;
  s.chord_depth_m = p_tilde_cm / 100.0 * (q.in_range ? q.d_cm / d_tilde_cm : 1.0);
  if (q.in_range) {
    s.diameter_m = q.d_cm / 100.0;
    const double p_cm = p_tilde_cm * q.d_cm / d_tilde_cm;
    s.centre_distance_m = CentreDistance(q.d_cm, p_cm) / 100.0;
  }
  return s;
}

}  // namespace forsense3d
