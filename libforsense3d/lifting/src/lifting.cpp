#include "forsense3d/lifting/lifting.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <utility>

#include "forsense3d/core/simd.hpp"

namespace forsense3d {

namespace {

/// One target row of UpsampleDepthBilinear, floats only (the loop vectorises; the pointers do
/// not alias): each pixel's depth, 0 where the weight of its neighbours with depth is below
/// min_weight_f, and the range of their depths. z00..z11: each target column's neighbours in
/// the source rows above and below (0: none), fus its column weights, fv the row's weight.
FORSENSE3D_AVX2_CLONES
void UpsampleRow(const float* __restrict fus,
                 const float* __restrict z00,
                 const float* __restrict z01,
                 const float* __restrict z10,
                 const float* __restrict z11,
                 float fv,
                 float min_weight_f,
                 int width_px,
                 float* __restrict row,
                 float* __restrict range) {
  constexpr float kNoMin = std::numeric_limits<float>::max();
  for (int ut = 0; ut < width_px; ++ut) {
    const float fu = fus[ut];
    // The four neighbours in the same order as always, each with a positive weight and a depth;
    // the others add nothing (0 to the sums, nothing to the depth range).
    float sum = 0.0f, wsum = 0.0f, zmin = kNoMin, zmax = 0.0f;
    const auto tap = [&](float wt, float z) {
      const bool in = (wt > 0.0f) & (z > 0.0f);
      const float zi = ChooseFloat(in, z, 0.0f);
      sum += wt * zi;
      wsum += ChooseFloat(in, wt, 0.0f);
      zmin = std::min(zmin, ChooseFloat(in, z, kNoMin));
      zmax = std::max(zmax, zi);
    };
    tap((1 - fu) * (1 - fv), z00[ut]);
    tap(fu * (1 - fv), z01[ut]);
    tap((1 - fu) * fv, z10[ut]);
    tap(fu * fv, z11[ut]);
    row[ut] = ChooseFloat(!(wsum < min_weight_f), sum / wsum, 0.0f);
    range[ut] = zmax - zmin;
  }
}

/// UpsampleDepthBilinear's depth step test, in double as it always was: a pixel whose
/// neighbours' depth range exceeds max_step times its depth is left empty.
FORSENSE3D_AVX2_CLONES
void ClearSteepPixels(const float* __restrict range,
                      double max_step,
                      int width_px,
                      float* __restrict row) {
  for (int ut = 0; ut < width_px; ++ut) {
    const float z = row[ut];
    row[ut] =
        ChooseFloat(!(static_cast<double>(range[ut]) > max_step * static_cast<double>(z)), z, 0.0f);
  }
}

/// A row of LiftToCloud: the row's depths `zs` as x, y, z floats in a row; returns how many
/// have depth. Where there is no depth, the NaN depth makes x and y NaN too: no branch per
/// pixel, so that the loop vectorises.
FORSENSE3D_AVX2_CLONES
int LiftRow(const float* __restrict zs,
            const double* __restrict x_per_z,
            double y_per_z,
            int width_px,
            float* __restrict row) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  int valid = 0;
  for (int u = 0; u < width_px; ++u) {
    const bool has_depth = zs[u] > 0.0f;
    valid += has_depth;
    const float z = ChooseFloat(has_depth, zs[u], nan);
    float* const point = row + 3 * static_cast<size_t>(u);
    point[0] = static_cast<float>(x_per_z[u] * z);
    point[1] = static_cast<float>(y_per_z * z);
    point[2] = z;
  }
  return valid;
}

/// LiftToCloud, the pixels with depth counted in `num_valid` (DepthImage::NumValid).
OrganisedCloud LiftCounting(const DepthImage& depth, const Intrinsics& k, int* num_valid) {
  if (depth.width_px != k.width_px || depth.height_px != k.height_px)
    throw std::invalid_argument("LiftToCloud: depth image and intrinsics sizes differ");
  OrganisedCloud cloud;
  cloud.width_px = depth.width_px;
  cloud.height_px = depth.height_px;
  cloud.points_in_camera.resize(depth.depth_m.size());  // each point written once below
  const double inv_fx = 1.0 / k.fx_px;
  const double inv_fy = 1.0 / k.fy_px;
  // x / z per column, the same on every row.
  thread_local std::vector<double> x_per_z;
  x_per_z.resize(static_cast<size_t>(depth.width_px));
  for (int u = 0; u < depth.width_px; ++u) x_per_z[u] = (u - k.cx_px) * inv_fx;
  int valid = 0;
  for (int v = 0; v < depth.height_px; ++v) {
    const size_t at = static_cast<size_t>(v) * depth.width_px;
    valid += LiftRow(&depth.depth_m[at],
                     x_per_z.data(),
                     (v - k.cy_px) * inv_fy,
                     depth.width_px,
                     cloud.points_in_camera[at].data());
  }
  *num_valid = valid;
  return cloud;
}

}  // namespace

OrganisedCloud LiftToCloud(const DepthImage& depth, const Intrinsics& k) {
  int num_valid = 0;
  return LiftCounting(depth, k, &num_valid);
}

void UpsampleParams::Check() const {
  if (!(max_relative_step >= 0.0))
    throw std::invalid_argument("UpsampleParams: max_relative_step must be >= 0");
  if (!(min_valid_weight > 0.0 && min_valid_weight <= 1.0))
    throw std::invalid_argument("UpsampleParams: min_valid_weight must be in (0, 1]");
}

DepthImage UpsampleDepthBilinear(const DepthImage& depth,
                                 const Intrinsics& src,
                                 const Intrinsics& dst,
                                 const UpsampleParams& params) {
  params.Check();
  src.Check();
  dst.Check();
  if (depth.width_px != src.width_px || depth.height_px != src.height_px)
    throw std::invalid_argument("UpsampleDepthBilinear: depth image and intrinsics sizes differ");
  DepthImage out(dst.width_px, dst.height_px);
  // Column lookups are the same on every row: precompute them.
  std::vector<int> u0s(dst.width_px);
  std::vector<float> fus(dst.width_px);
  for (int ut = 0; ut < dst.width_px; ++ut) {
    // Target pixels beyond the outermost source pixel centres take the edge values.
    const double u = std::clamp(MapPixel(dst, src, ut, 0.0).x(), 0.0, src.width_px - 1.0);
    const double uf = std::floor(u);
    u0s[ut] = static_cast<int>(uf);
    fus[ut] = static_cast<float>(u - uf);
  }
  const int w = depth.width_px;
  const int h = depth.height_px;
  const int wt_px = dst.width_px;
  // Each target column's four source depths for the source rows v0 and v0 + 1, spread out per
  // target column (once per source row pair: the target rows between two source rows share
  // them), so that the loop per target pixel reads in order and vectorises. A neighbour beyond
  // the last source column or row is 0 (no depth): left out as before.
  thread_local std::vector<float> top_left, top_right, bottom_left, bottom_right;
  for (auto* v : {&top_left, &top_right, &bottom_left, &bottom_right})
    v->resize(static_cast<size_t>(wt_px));
  const auto spread = [&](int v_src, std::vector<float>* left, std::vector<float>* right) {
    const float* const src_row =
        v_src < h ? depth.depth_m.data() + static_cast<size_t>(v_src) * w : nullptr;
    for (int ut = 0; ut < wt_px; ++ut) {
      const int u0 = u0s[ut];
      (*left)[ut] = src_row ? src_row[u0] : 0.0f;
      (*right)[ut] = src_row && u0 + 1 < w ? src_row[u0 + 1] : 0.0f;
    }
  };
  int spread_v0 = -1;
  const double min_weight = params.min_valid_weight, max_step = params.max_relative_step;
  // float w < min_weight (in double) exactly when w < min_weight_f: the least float that is not
  // below min_weight.
  float min_weight_f = static_cast<float>(min_weight);
  if (static_cast<double>(min_weight_f) < min_weight)
    min_weight_f = std::nextafter(min_weight_f, std::numeric_limits<float>::infinity());
  thread_local std::vector<float> depth_range;
  depth_range.resize(static_cast<size_t>(wt_px));
  for (int vt = 0; vt < dst.height_px; ++vt) {
    const double v = std::clamp(MapPixel(dst, src, 0.0, vt).y(), 0.0, src.height_px - 1.0);
    const double vf = std::floor(v);
    const int v0 = static_cast<int>(vf);
    const float fv = static_cast<float>(v - vf);
    if (v0 != spread_v0) {
      spread(v0, &top_left, &top_right);
      spread(v0 + 1, &bottom_left, &bottom_right);
      spread_v0 = v0;
    }
    float* const row = out.depth_m.data() + static_cast<size_t>(vt) * wt_px;
    float* const range = depth_range.data();
    UpsampleRow(fus.data(),
                top_left.data(),
                top_right.data(),
                bottom_left.data(),
                bottom_right.data(),
                fv,
                min_weight_f,
                wt_px,
                row,
                range);
    // The depth step's test, in double as it always was: a range above max_relative_step of
    // the depth leaves the pixel empty (a pixel already empty stays so).
    if (max_step > 0.0) ClearSteepPixels(range, max_step, wt_px, row);
  }
  return out;
}

void DensifyParams::Check() const {
  if (!(max_connected_fraction >= 0.0 && max_connected_fraction <= 1.0))
    throw std::invalid_argument("DensifyParams: max_connected_fraction must be in [0, 1]");
  if (radius_px < 1 || min_samples < 1 || min_surface_samples < 1)
    throw std::invalid_argument(
        "DensifyParams: radius_px, min_samples and min_surface_samples must be >= 1");
  if (!(max_spread_abs_m >= 0.0 && max_spread_rel >= 0.0))
    throw std::invalid_argument("DensifyParams: spreads must be >= 0");
}

namespace {

/// The share of a frame's valid pixels (inside its border) whose four neighbours are valid.
FORSENSE3D_AVX2_CLONES
double ConnectedFraction(const DepthImage& depth) {
  const int w = depth.width_px, h = depth.height_px;
  int valid = 0, connected = 0;
  // Row pointers and no branch per pixel, so that the loop vectorises.
  for (int v = 1; v + 1 < h; ++v) {
    const float* up = &depth.depth_m[static_cast<size_t>(v - 1) * w];
    const float* row = up + w;
    const float* down = row + w;
    for (int u = 1; u + 1 < w; ++u) {
      const int here = row[u] > 0.0f;
      valid += here;
      connected +=
          here & (row[u - 1] > 0.0f) & (row[u + 1] > 0.0f) & (up[u] > 0.0f) & (down[u] > 0.0f);
    }
  }
  return valid > 0 ? static_cast<double>(connected) / valid : 0.0;
}

}  // namespace

DensifyResult DensifySparseDepth(const DepthImage& depth, const DensifyParams& params) {
  params.Check();
  DensifyResult r;
  const int w = depth.width_px, h = depth.height_px;
  if (!params.enabled) return r;
  r.connected_fraction = ConnectedFraction(depth);
  if (r.connected_fraction == 0.0 || r.connected_fraction >= params.max_connected_fraction)
    return r;  // not sparse: nothing to fill, and no copy
  r.depth = depth;
  r.densified = true;
  struct Sample {
    float depth_m;
    int du_px, dv_px;
    int dist2_px() const { return du_px * du_px + dv_px * dv_px; }
  };
  std::vector<Sample> samples;
  std::vector<double> angles;
  const size_t side = 2 * static_cast<size_t>(std::max(params.radius_px, 0)) + 1;
  samples.reserve(side * side);
  // The depth the empty pixel (u, v) takes from the samples within radius k, or 0 for none.
  const auto fill_from = [&](int u, int v, int k) -> float {
    samples.clear();
    for (int dv = -k; dv <= k; ++dv) {
      const int vv = v + dv;
      if (vv < 0 || vv >= h) continue;
      for (int du = -k; du <= k; ++du) {
        const int uu = u + du;
        if (uu >= 0 && uu < w && depth.valid(uu, vv)) samples.push_back({depth.at(uu, vv), du, dv});
      }
    }
    if (static_cast<int>(samples.size()) < params.min_samples) return 0.0f;
    // Inside the sampled region: the samples surround the pixel (it lies in their convex
    // hull, its edges included: no gap of more than 180 degrees between the directions to
    // them). A pixel beyond a surface's last samples, with nothing behind it (the sky beside a
    // stem), is left empty: the surface does not grow into it, whichever way its edge runs.
    angles.clear();
    for (const Sample& q : samples) angles.push_back(std::atan2(q.dv_px, q.du_px));
    std::sort(angles.begin(), angles.end());
    double widest_gap = angles.front() + 2.0 * M_PI - angles.back();
    for (size_t i = 1; i < angles.size(); ++i)
      widest_gap = std::max(widest_gap, angles[i] - angles[i - 1]);
    if (widest_gap > M_PI + 1e-9) return 0.0f;
    // The pixel takes the surface of its nearest sample (ties to the nearer depth): the
    // samples within max(abs, rel x depth) of that sample's depth. An edge between a stem and
    // the background behind it ends half-way between their last samples rather than at the
    // last sample of either.
    const Sample* nearest = &samples.front();
    for (const Sample& q : samples)
      if (q.dist2_px() < nearest->dist2_px() ||
          (q.dist2_px() == nearest->dist2_px() && q.depth_m < nearest->depth_m))
        nearest = &q;
    const double tol_m =
        std::max(params.max_spread_abs_m, params.max_spread_rel * nearest->depth_m);
    // The surface's depth at the pixel: its samples' mean weighted by inverse squared distance.
    double sum_w = 0.0, sum_wz = 0.0;
    int n = 0;
    for (const Sample& q : samples) {
      if (std::abs(q.depth_m - nearest->depth_m) > tol_m) continue;
      const double wq = 1.0 / q.dist2_px();
      sum_w += wq;
      sum_wz += wq * q.depth_m;
      ++n;
    }
    if (n < params.min_surface_samples) return 0.0f;
    return static_cast<float>(sum_wz / sum_w);
  };
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      if (depth.valid(u, v)) continue;
      // The smallest window (radius 1, 2, ... radius_px) that fills it.
      float z = 0.0f;
      for (int k = 1; k <= params.radius_px && z == 0.0f; ++k) z = fill_from(u, v, k);
      // Outside the samples' hull, a pixel beside a sample (4-neighbours) takes the nearest of
      // them in depth. The hull of scattered samples ends short of the surface's true edge (by
      // about 0.7 px at 20% sampling): this puts the edge back out, on average, to within
      // about 0.1 px of it, and grows no surface by more than the one pixel.
      if (z == 0.0f)
        for (const auto& [du, dv] : {std::pair{-1, 0}, {1, 0}, {0, -1}, {0, 1}}) {
          const int uu = u + du, vv = v + dv;
          if (uu < 0 || uu >= w || vv < 0 || vv >= h || !depth.valid(uu, vv)) continue;
          if (z == 0.0f || depth.at(uu, vv) < z) z = depth.at(uu, vv);
        }
      if (z > 0.0f) {
        r.depth.at(u, v) = z;
        ++r.num_filled;
      }
    }
  return r;
}

LiftedFrame LiftFrame(DepthImage depth,
                      const Intrinsics& depth_k,
                      const std::optional<Intrinsics>& upsample_to,
                      const UpsampleParams& upsample) {
  LiftedFrame f;
  if (upsample_to) {
    f.depth = UpsampleDepthBilinear(depth, depth_k, *upsample_to, upsample);
    f.intrinsics = *upsample_to;
  } else {
    f.depth = std::move(depth);
    f.intrinsics = depth_k;
  }
  f.cloud = LiftCounting(f.depth, f.intrinsics, &f.num_valid_px);
  return f;
}

}  // namespace forsense3d
