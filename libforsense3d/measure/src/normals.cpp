#include "forsense3d/measure/normals.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace forsense3d {

void NormalParams::Check() const {
  if (step_px < 0) throw std::invalid_argument("NormalParams: step_px must be >= 0");
  if (smooth_radius_px < 0)
    throw std::invalid_argument("NormalParams: smooth_radius_px must be >= 0");
  if (!(max_relative_spread > 0.0))
    throw std::invalid_argument("NormalParams: max_relative_spread must be > 0");
}

int AutoNormalStep(int width_px, int height_px) {
  return std::max(1, static_cast<int>(std::lround(std::min(width_px, height_px) / 160.0)));
}

namespace {

// Box sums of x, y, z, z^2 and the valid count over (2r+1)^2 windows centred on the nodes of a
// grid of spacing `stride`, by two separable running-sum passes. The horizontal pass fills a
// ring of the 2r + 2 rows the vertical pass is reading, so that its sums stay in the cache
// instead of making a round trip through memory. Buffers are reused between calls on the same
// thread: fresh multi-megabyte allocations per frame cost more in page faults than the
// arithmetic.
struct GridBoxSums {
  int gw = 0, gh = 0;
  std::vector<float> x, y, z, zz, n;  // gh x gw

  void Compute(const OrganisedCloud& c, int r, int stride) {
    const int w = c.width_px, h = c.height_px;
    gw = (w + stride - 1) / stride;
    gh = (h + stride - 1) / stride;
    const int ring = 2 * r + 2;
    for (auto* v : {&tx, &ty, &tz, &tzz, &tn}) v->resize(static_cast<size_t>(ring) * gw);
    const size_t size = static_cast<size_t>(gh) * gw;
    for (auto* v : {&x, &y, &z, &zz, &n}) v->resize(size);
    for (auto* a : {&ax, &ay, &az, &azz, &an}) a->assign(static_cast<size_t>(gw), 0.0);
    // The vertical pass down the grid columns, kept at the grid rows: all columns' running
    // sums move a row at a time, adding row v + r and taking out row v - r - 1, each the
    // horizontal sums of that image row (computed as the row enters the window).
    auto enter = [&](int v) {
      const size_t at = static_cast<size_t>(v % ring) * gw;
      HorizontalSums(c, v, r, stride, at);
      for (size_t gu = 0; gu < static_cast<size_t>(gw); ++gu) {
        ax[gu] += tx[at + gu];
        ay[gu] += ty[at + gu];
        az[gu] += tz[at + gu];
        azz[gu] += tzz[at + gu];
        an[gu] += tn[at + gu];
      }
    };
    auto leave = [&](int v) {
      const size_t at = static_cast<size_t>(v % ring) * gw;
      for (size_t gu = 0; gu < static_cast<size_t>(gw); ++gu) {
        ax[gu] -= tx[at + gu];
        ay[gu] -= ty[at + gu];
        az[gu] -= tz[at + gu];
        azz[gu] -= tzz[at + gu];
        an[gu] -= tn[at + gu];
      }
    };
    for (int v = 0; v < std::min(r, h); ++v) enter(v);
    for (int v = 0, gv = 0; v < h; ++v) {
      if (v + r < h) enter(v + r);
      if (v - r - 1 >= 0) leave(v - r - 1);
      if (v % stride) continue;
      const size_t row = static_cast<size_t>(gv++) * gw;
      for (size_t gu = 0; gu < static_cast<size_t>(gw); ++gu) {
        x[row + gu] = static_cast<float>(ax[gu]);
        y[row + gu] = static_cast<float>(ay[gu]);
        z[row + gu] = static_cast<float>(az[gu]);
        zz[row + gu] = static_cast<float>(azz[gu]);
        n[row + gu] = static_cast<float>(an[gu]);
      }
    }
  }

 private:
  /// Row v's running sums over u - r..u + r, kept at the grid columns, into the ring at `at`.
  void HorizontalSums(const OrganisedCloud& c, int v, int r, int stride, size_t at) {
    const int w = c.width_px;
    double sx = 0, sy = 0, sz = 0, szz = 0, sn = 0;
    const Eigen::Vector3f* row = &c.points_in_camera[static_cast<size_t>(v) * w];
    auto add = [&](int u, double sign) {
      const Eigen::Vector3f& p = row[u];
      if (!(p.z() == p.z())) return;
      sx += sign * p.x();
      sy += sign * p.y();
      sz += sign * p.z();
      szz += sign * double(p.z()) * p.z();
      sn += sign;
    };
    for (int u = 0; u < std::min(r, w); ++u) add(u, 1.0);
    int phase = 0;  // u % stride
    size_t i = at;  // the ring's column u / stride where phase is 0
    for (int u = 0; u < w; ++u) {
      if (u + r < w) add(u + r, 1.0);
      if (u - r - 1 >= 0) add(u - r - 1, -1.0);
      if (phase == 0) {
        tx[i] = static_cast<float>(sx);
        ty[i] = static_cast<float>(sy);
        tz[i] = static_cast<float>(sz);
        tzz[i] = static_cast<float>(szz);
        tn[i] = static_cast<float>(sn);
        ++i;
      }
      if (++phase == stride) phase = 0;
    }
  }

  std::vector<float> tx, ty, tz, tzz, tn;   // the ring of rows' horizontal sums
  std::vector<double> ax, ay, az, azz, an;  // the vertical pass's running sums, per column
};

}  // namespace

int NormalGridStride(int step_px) { return std::max(1, (step_px + 1) / 2); }

NormalImage ComputeNormals(const OrganisedCloud& cloud, const NormalParams& params) {
  params.Check();
  const int w = cloud.width_px, h = cloud.height_px;
  const int k = params.step_px > 0 ? params.step_px : AutoNormalStep(w, h);
  const int r = params.smooth_radius_px > 0 ? params.smooth_radius_px : k;
  // Normals vary over the smoothing window, not from pixel to pixel: compute them on a grid of
  // about half the tangent step and give every pixel its nearest node's normal, where the
  // pixel's depth agrees with the node's (so no normal crosses a depth edge).
  const int stride = NormalGridStride(k);
  const int kn = std::max(1, static_cast<int>(std::lround(static_cast<double>(k) / stride)));
  thread_local GridBoxSums box;
  box.Compute(cloud, r, stride);
  const int gw = box.gw, gh = box.gh;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float min_count = static_cast<float>(std::max(3, (2 * r + 1) * (2 * r + 1) / 2));
  const float spread = static_cast<float>(params.max_relative_spread);
  // Box means at the nodes; NaN where the window is too empty or straddles a depth edge.
  thread_local std::vector<Eigen::Vector3f> mean, grid_normal;
  mean.resize(static_cast<size_t>(gw) * gh);
  grid_normal.assign(mean.size(), Eigen::Vector3f(nan, nan, nan));
  for (size_t i = 0; i < mean.size(); ++i) {
    const float cnt = box.n[i];
    const float z = cnt >= min_count ? box.z[i] / cnt : 0.0f;
    const float var = cnt >= min_count ? box.zz[i] / cnt - z * z : 1e30f;
    mean[i] = var <= spread * spread * z * z ? Eigen::Vector3f(box.x[i] / cnt, box.y[i] / cnt, z)
                                             : Eigen::Vector3f(nan, nan, nan);
  }
  auto at = [&](int gu, int gv) -> const Eigen::Vector3f& {
    return mean[static_cast<size_t>(gv) * gw + gu];
  };
  for (int gv = kn; gv < gh - kn; ++gv) {
    for (int gu = kn; gu < gw - kn; ++gu) {
      const Eigen::Vector3f &pl = at(gu - kn, gv), &pr = at(gu + kn, gv), &pu = at(gu, gv - kn),
                            &pd = at(gu, gv + kn), &pc = at(gu, gv);
      if (!(pl.z() == pl.z() && pr.z() == pr.z() && pu.z() == pu.z() && pd.z() == pd.z() &&
            pc.z() == pc.z()))
        continue;
      const Eigen::Vector3f tu = pr - pl, tv = pd - pu;  // Eq. (2)
      Eigen::Vector3f n = tu.cross(tv);                  // Eq. (3)
      const float len = n.norm();
      if (!(len > 0.0f)) continue;
      n /= len;
      if (n.dot(pc) > 0.0f) n = -n;  // face the camera
      grid_normal[static_cast<size_t>(gv) * gw + gu] = n;
    }
  }
  // Every pixel points to its node's normal, or to the NaN normal appended after the nodes'.
  NormalImage out;
  out.width_px = w;
  out.height_px = h;
  out.shared_normals_in_camera.reserve(grid_normal.size() + 1);
  out.shared_normals_in_camera.assign(grid_normal.begin(), grid_normal.end());
  out.shared_normals_in_camera.emplace_back(nan, nan, nan);
  const int32_t none = static_cast<int32_t>(grid_normal.size());
  out.normal_of_pixel.resize(static_cast<size_t>(w) * h);  // each pixel written once below
  const int half = stride / 2;
  // Each pixel's nearest node column, once for all rows (no division per pixel).
  thread_local std::vector<int> node_column;
  node_column.resize(static_cast<size_t>(w));
  for (int u = 0; u < w; ++u) node_column[u] = std::min(gw - 1, (u + half) / stride);
  for (int v = 0; v < h; ++v) {
    const int gv = std::min(gh - 1, (v + half) / stride);
    const size_t row_start = static_cast<size_t>(gv) * gw;
    const Eigen::Vector3f* normal_row = &grid_normal[row_start];
    const Eigen::Vector3f* mean_row = &mean[row_start];
    const Eigen::Vector3f* points = &cloud.points_in_camera[static_cast<size_t>(v) * w];
    int32_t* row = &out.normal_of_pixel[static_cast<size_t>(v) * w];
    for (int u = 0; u < w; ++u) {
      const float z = points[u].z();
      const int g = node_column[u];
      const Eigen::Vector3f& n = normal_row[g];
      // NaN depth or no normal at the node fail the test too.
      const bool keep = std::abs(z - mean_row[g].z()) <= spread * z && n.x() == n.x();
      row[u] = keep ? static_cast<int32_t>(row_start + g) : none;
    }
  }
  return out;
}

}  // namespace forsense3d
