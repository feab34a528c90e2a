#include "forsense3d/synth/noise.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace forsense3d::synth {

NoiseSpec ResolveNoise(const NoiseSpec& spec, const SensorPreset& sensor) {
  NoiseSpec r = spec;
  if (r.model == NoiseSpec::Model::kSensorDefault) r.model = sensor.noise_model;
  if (r.min_range_m <= 0.0) r.min_range_m = sensor.min_range_m;
  if (r.max_range_m <= 0.0) r.max_range_m = sensor.max_range_m;
  return r;
}

double StereoDepthSigma(double z, double f, const NoiseSpec& s) {
  return z * z * s.subpixel_px / (f * s.baseline_m);
}

double TimeOfFlightDepthSigma(double z, const NoiseSpec& s) {
  return s.tof_sigma_m + s.tof_sigma_per_m * z;
}

namespace {

bool IsEdge(float a, float b) {
  return a > 0.0f && b > 0.0f && std::abs(a - b) > 0.05f * std::min(a, b);
}

// Each edge pixel takes, with probability p, a blend of its depth and its deepest-differing
// 4-neighbour's depth (mixed-pixel / flying-pixel effect).
void MixEdges(const DepthImage& src, DepthImage& dst, double p, Random& rng) {
  const int w = src.width_px, h = src.height_px;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const float z = src.at(u, v);
      if (!(z > 0.0f) || !(dst.at(u, v) > 0.0f)) continue;  // no data, or already shadowed
      float other = 0.0f, jump = 0.0f;
      const int du[4] = {1, -1, 0, 0}, dv[4] = {0, 0, 1, -1};
      for (int i = 0; i < 4; ++i) {
        const int uu = u + du[i], vv = v + dv[i];
        if (uu < 0 || uu >= w || vv < 0 || vv >= h) continue;
        const float zn = src.at(uu, vv);
        if (IsEdge(z, zn) && std::abs(zn - z) > jump) {
          other = zn;
          jump = std::abs(zn - z);
        }
      }
      if (other > 0.0f && rng.Bernoulli(p))
        dst.at(u, v) = z + static_cast<float>(rng.Uniform()) * (other - z);
    }
  }
}

void PunchHoles(DepthImage& img, double fraction, Random& rng) {
  if (fraction <= 0.0) return;
  const double mean_area = M_PI * 13.0 / 3.0;  // E[r^2] for r uniform in [1, 3]
  const int n =
      static_cast<int>(std::lround(fraction * static_cast<double>(img.depth_m.size()) / mean_area));
  for (int i = 0; i < n; ++i) {
    const double cu = rng.Uniform(0.0, img.width_px), cv = rng.Uniform(0.0, img.height_px);
    const double r = rng.Uniform(1.0, 3.0);
    for (int v = static_cast<int>(cv - r); v <= static_cast<int>(cv + r); ++v)
      for (int u = static_cast<int>(cu - r); u <= static_cast<int>(cu + r); ++u)
        if (u >= 0 && u < img.width_px && v >= 0 && v < img.height_px &&
            (u - cu) * (u - cu) + (v - cv) * (v - cv) <= r * r)
          img.at(u, v) = 0.0f;
  }
}

void StereoShadow(const DepthImage& exact, DepthImage& dst, double f, double baseline) {
  for (int v = 0; v < exact.height_px; ++v) {
    for (int u = 0; u + 1 < exact.width_px; ++u) {
      const float z_bg = exact.at(u, v), z_fg = exact.at(u + 1, v);
      if (!(z_fg > 0.0f) || !(z_bg > z_fg * 1.03f)) continue;
      const double width = f * baseline * (1.0 / z_fg - 1.0 / z_bg);
      const int n = static_cast<int>(std::ceil(width));
      for (int k = 0; k < n && u - k >= 0; ++k)
        if (exact.at(u - k, v) > z_fg * 1.03f) dst.at(u - k, v) = 0.0f;
    }
  }
}

std::vector<float> GaussianKernel(double sigma) {
  const int r = std::max(1, static_cast<int>(std::ceil(3.0 * sigma)));
  std::vector<float> k(2 * r + 1);
  double sum = 0.0;
  for (int i = -r; i <= r; ++i)
    sum += k[i + r] = static_cast<float>(std::exp(-0.5 * i * i / (sigma * sigma)));
  for (float& x : k) x = static_cast<float>(x / sum);
  return k;
}

// Unit-variance Gaussian noise smoothed by a separable Gaussian and rescaled to unit variance.
std::vector<float> SmoothNoiseField(int w, int h, double sigma_px, Random& rng) {
  std::vector<float> a(static_cast<size_t>(w) * h);
  for (float& x : a) x = static_cast<float>(rng.Normal());
  if (sigma_px <= 0.0) return a;
  const std::vector<float> k = GaussianKernel(sigma_px);
  const int r = static_cast<int>(k.size() / 2);
  double k2 = 0.0;
  for (float x : k) k2 += double(x) * x;
  const float norm = static_cast<float>(1.0 / k2);  // 2D sum of squares is k2 * k2
  std::vector<float> b(a.size());
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      float s = 0.0f;
      for (int i = -r; i <= r; ++i) s += k[i + r] * a[v * w + std::clamp(u + i, 0, w - 1)];
      b[v * w + u] = s;
    }
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      float s = 0.0f;
      for (int i = -r; i <= r; ++i) s += k[i + r] * b[std::clamp(v + i, 0, h - 1) * w + u];
      a[v * w + u] = s * norm;
    }
  return a;
}

}  // namespace

DepthImage ApplySensorNoise(const DepthImage& exact_in,
                            const Intrinsics& k,
                            const NoiseSpec& s,
                            Random& rng) {
  if (s.model == NoiseSpec::Model::kSensorDefault)
    throw std::invalid_argument("ApplySensorNoise: resolve the noise model first");
  // Range limits act on the true surface.
  DepthImage exact = exact_in;
  for (float& z : exact.depth_m)
    if (z > 0.0f &&
        ((s.min_range_m > 0.0 && z < s.min_range_m) || (s.max_range_m > 0.0 && z > s.max_range_m)))
      z = 0.0f;
  if (s.model == NoiseSpec::Model::kNone) return exact;

  DepthImage out = exact;
  if (s.model == NoiseSpec::Model::kStereo) {
    if (s.stereo_shadow) StereoShadow(exact, out, k.fx_px, s.baseline_m);
    MixEdges(exact, out, s.flying_pixel_prob, rng);
    const double fb = k.fx_px * s.baseline_m;
    for (float& z : out.depth_m) {
      if (!(z > 0.0f)) continue;
      const double disparity = fb / z + rng.Normal(0.0, s.subpixel_px);
      z = disparity > 0.0 ? static_cast<float>(fb / disparity) : 0.0f;
    }
    PunchHoles(out, s.hole_fraction, rng);
  } else {  // time of flight
    MixEdges(exact, out, s.tof_edge_blur_prob, rng);
    const std::vector<float> n = SmoothNoiseField(k.width_px, k.height_px, s.tof_smooth_px, rng);
    for (size_t i = 0; i < out.depth_m.size(); ++i) {
      float& z = out.depth_m[i];
      if (z > 0.0f) z = std::max(0.0f, z + static_cast<float>(TimeOfFlightDepthSigma(z, s)) * n[i]);
    }
    PunchHoles(out, 0.25 * s.hole_fraction, rng);
  }
  // Noise must not resurrect pixels outside the range.
  for (float& z : out.depth_m)
    if (s.max_range_m > 0.0 && z > s.max_range_m) z = 0.0f;
  // Scattered samples: each pixel keeps its depth with probability sample_fraction.
  if (s.sample_fraction < 1.0)
    for (float& z : out.depth_m)
      if (rng.Uniform() >= s.sample_fraction) z = 0.0f;
  return out;
}

}  // namespace forsense3d::synth
