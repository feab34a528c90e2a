#include "forsense3d/measure/normals.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "forsense3d/core/simd.hpp"
#include "node_normals.hpp"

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

// Box sums of x, y, z, z^2 and the valid count over the (2r+1)^2 nodes of a lattice of
// spacing `stride` pixels (the pixels whose column and row are multiples of it) around each of
// its nodes, by two separable running-sum passes over the lattice: a box mean sampled at every
// stride-th pixel, a stride^2-th of the pixels read. The horizontal pass fills a ring of the
// 2r + 2 lattice rows the vertical pass is reading, so that its sums stay in the cache.
// Buffers are reused between calls on the same thread: fresh multi-megabyte allocations per
// frame cost more in page faults than the arithmetic.
struct GridBoxSums {
  int gw = 0, gh = 0;
  std::vector<float> x, y, z, zz, n;  // gh x gw

  void Compute(const OrganisedCloud& c, int r, int stride) {
    const int w = c.width_px, h = c.height_px;
    gw = (w + stride - 1) / stride;
    gh = (h + stride - 1) / stride;
    // The rows in the window (2r + 1), the one leaving it and the next pair's second.
    const int ring = 2 * r + 3;
    for (auto* v : {&tx, &ty, &tz, &tzz, &tn}) v->resize(static_cast<size_t>(ring) * gw);
    const size_t size = static_cast<size_t>(gh) * gw;
    for (auto* v : {&x, &y, &z, &zz, &n}) v->resize(size);
    for (auto* a : {&ax, &ay, &az, &azz, &an}) a->assign(static_cast<size_t>(gw), 0.0);
    for (auto* p : {&row_points_a, &row_points_b}) p->resize(static_cast<size_t>(gw));
    // The vertical pass down the lattice columns: all columns' running sums move a lattice row
    // at a time, adding row gv + r and taking out row gv - r - 1, each the horizontal sums of
    // that lattice row (computed as the row enters the window, two rows at a time: their
    // running sums are independent, and the processor adds both at once).
    int summed = 0;  // the lattice rows whose horizontal sums are in the ring
    auto enter = [&](int gv) {
      const size_t at = static_cast<size_t>(gv % ring) * gw;
      if (gv >= summed) {
        const int second = gv + 1 < gh ? gv + 1 : -1;
        HorizontalSums(c,
                       gv * stride,
                       second * stride,
                       r,
                       stride,
                       at,
                       second >= 0 ? static_cast<size_t>(second % ring) * gw : 0);
        summed = second >= 0 ? gv + 2 : gv + 1;
      }
      for (size_t gu = 0; gu < static_cast<size_t>(gw); ++gu) {
        ax[gu] += tx[at + gu];
        ay[gu] += ty[at + gu];
        az[gu] += tz[at + gu];
        azz[gu] += tzz[at + gu];
        an[gu] += tn[at + gu];
      }
    };
    auto leave = [&](int gv) {
      const size_t at = static_cast<size_t>(gv % ring) * gw;
      for (size_t gu = 0; gu < static_cast<size_t>(gw); ++gu) {
        ax[gu] -= tx[at + gu];
        ay[gu] -= ty[at + gu];
        az[gu] -= tz[at + gu];
        azz[gu] -= tzz[at + gu];
        an[gu] -= tn[at + gu];
      }
    };
    for (int gv = 0; gv < std::min(r, gh); ++gv) enter(gv);
    for (int gv = 0; gv < gh; ++gv) {
      if (gv + r < gh) enter(gv + r);
      if (gv - r - 1 >= 0) leave(gv - r - 1);
      const size_t row = static_cast<size_t>(gv) * gw;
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
  /// A row's running sums over the lattice columns gu - r..gu + r, each kept in a double.
  struct RunningSums {
    double sx = 0, sy = 0, sz = 0, szz = 0, sn = 0;
    /// Adds `sign` times the point, where it has a depth.
    void Add(const Eigen::Vector3f& q, double sign) {
      if (!(q.z() == q.z())) return;
      sx += sign * q.x();
      sy += sign * q.y();
      sz += sign * q.z();
      szz += sign * double(q.z()) * q.z();
      sn += sign;
    }
  };

  /// Image rows v_a's and (where v_b >= 0) v_b's running sums over lattice columns
  /// gu - r..gu + r, into the ring at `at_a` and `at_b`.
  void HorizontalSums(
      const OrganisedCloud& c, int v_a, int v_b, int r, int stride, size_t at_a, size_t at_b) {
    const bool two = v_b >= 0;
    auto gather = [&](int v, std::vector<Eigen::Vector3f>& out) {
      const Eigen::Vector3f* row = &c.points_in_camera[static_cast<size_t>(v) * c.width_px];
      Eigen::Vector3f* const p = out.data();
      for (int gu = 0; gu < gw; ++gu) p[gu] = row[static_cast<size_t>(gu) * stride];
    };
    gather(v_a, row_points_a);
    if (two) gather(v_b, row_points_b);
    const Eigen::Vector3f* const pa = row_points_a.data();
    const Eigen::Vector3f* const pb = row_points_b.data();
    RunningSums a, b;
    auto store = [&](const RunningSums& s, size_t at) {
      tx[at] = static_cast<float>(s.sx);
      ty[at] = static_cast<float>(s.sy);
      tz[at] = static_cast<float>(s.sz);
      tzz[at] = static_cast<float>(s.szz);
      tn[at] = static_cast<float>(s.sn);
    };
    for (int gu = 0; gu < std::min(r, gw); ++gu) {
      a.Add(pa[gu], 1.0);
      if (two) b.Add(pb[gu], 1.0);
    }
    for (int gu = 0; gu < gw; ++gu) {
      if (gu + r < gw) {
        a.Add(pa[gu + r], 1.0);
        if (two) b.Add(pb[gu + r], 1.0);
      }
      if (gu - r - 1 >= 0) {
        a.Add(pa[gu - r - 1], -1.0);
        if (two) b.Add(pb[gu - r - 1], -1.0);
      }
      store(a, at_a + gu);
      if (two) store(b, at_b + gu);
    }
  }

  std::vector<Eigen::Vector3f> row_points_a, row_points_b;  // two lattice rows' points
  std::vector<float> tx, ty, tz, tzz, tn;                   // the ring of rows' horizontal sums
  std::vector<double> ax, ay, az, azz, an;  // the vertical pass's running sums, per column
};

}  // namespace

int NormalGridStride(int step_px) { return std::max(1, step_px); }

namespace {

/// A row of the pixels' normal indices: each pixel's node (`node_of[u]`) where its depth agrees
/// with the node's (`node_z[u]`, NaN for a node without a normal), else `none`. The nodes'
/// indices and depths spread out per pixel (once per row of nodes): the loop reads in order.
FORSENSE3D_AVX2_CLONES
void AgreeingNodesRow(const float* __restrict depths,
                      const float* __restrict node_z,
                      const int32_t* __restrict node_of,
                      float spread,
                      int32_t none,
                      int width_px,
                      int32_t* __restrict row) {
  for (int u = 0; u < width_px; ++u) {
    const float z = depths[u];
    row[u] = std::abs(z - node_z[u]) <= spread * z ? node_of[u] : none;
  }
}

/// The box means at the nodes (their x, y and z in three arrays); NaN where the window holds
/// fewer than min_count points or its depths spread by more than `spread` of their mean (it
/// straddles a depth edge). Branch-free (each quotient computed, then chosen): the loop
/// vectorises.
FORSENSE3D_AVX2_CLONES
void BoxMeans(const GridBoxSums& box,
              float min_count,
              float spread,
              float* __restrict mx,
              float* __restrict my,
              float* __restrict mz) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const size_t size = box.n.size();
  const float *const xs = box.x.data(), *const ys = box.y.data(), *const zs = box.z.data(),
                     *const zzs = box.zz.data(), *const ns = box.n.data();
  for (size_t i = 0; i < size; ++i) {
    const float cnt = ns[i];
    const bool enough = cnt >= min_count;
    const float z = ChooseFloat(enough, zs[i] / cnt, 0.0f);
    const float var = ChooseFloat(enough, zzs[i] / cnt - z * z, 1e30f);
    const bool flat = var <= spread * spread * z * z;
    mx[i] = ChooseFloat(flat, xs[i] / cnt, nan);
    my[i] = ChooseFloat(flat, ys[i] / cnt, nan);
    mz[i] = ChooseFloat(flat, z, nan);
  }
}

}  // namespace

namespace detail {

// Eigen's operations in Eigen's order (its cross product's, its dot product's x + (y + z), a
// quotient per coordinate), each chosen rather than branched on: the loop vectorises.
FORSENSE3D_AVX2_CLONES
void NodeNormalsRow(const float* __restrict mx,
                    const float* __restrict my,
                    const float* __restrict mz,
                    int gw,
                    int gv,
                    int kn,
                    float* __restrict out) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const size_t row = static_cast<size_t>(gv) * gw, up = row - static_cast<size_t>(kn) * gw,
               down = row + static_cast<size_t>(kn) * gw;
  for (int gu = kn; gu < gw - kn; ++gu) {
    const size_t c = row + gu, l = c - kn, r = c + kn, u = up + gu, d = down + gu;
    const bool valid = (mz[l] == mz[l]) & (mz[r] == mz[r]) & (mz[u] == mz[u]) & (mz[d] == mz[d]) &
                       (mz[c] == mz[c]);
    // Eq. (2): T_u = P(u + k) - P(u - k), T_v = P(v + k) - P(v - k).
    const float tux = mx[r] - mx[l], tuy = my[r] - my[l], tuz = mz[r] - mz[l];
    const float tvx = mx[d] - mx[u], tvy = my[d] - my[u], tvz = mz[d] - mz[u];
    // Eq. (3): their cross product, normalised.
    float nx = tuy * tvz - tuz * tvy, ny = tuz * tvx - tux * tvz, nz = tux * tvy - tuy * tvx;
    const float len = std::sqrt(nx * nx + (ny * ny + nz * nz));
    const bool ok = valid & (len > 0.0f);
    nx = nx / len, ny = ny / len, nz = nz / len;
    // Facing the camera.
    const bool away = nx * mx[c] + (ny * my[c] + nz * mz[c]) > 0.0f;
    nx = ChooseFloat(away, -nx, nx), ny = ChooseFloat(away, -ny, ny),
    nz = ChooseFloat(away, -nz, nz);
    float* const o = out + 3 * static_cast<size_t>(gu);
    o[0] = ChooseFloat(ok, nx, nan);
    o[1] = ChooseFloat(ok, ny, nan);
    o[2] = ChooseFloat(ok, nz, nan);
  }
}

}  // namespace detail

namespace {

/// ComputeNormals, each pixel's depth for the agreement from `depth_at(v)`, the row's depths.
template <typename RowDepths>
NormalImage NormalsWithDepths(const OrganisedCloud& cloud,
                              const NormalParams& params,
                              RowDepths&& depth_at) {
  params.Check();
  const int w = cloud.width_px, h = cloud.height_px;
  const int k = params.step_px > 0 ? params.step_px : AutoNormalStep(w, h);
  const int r = params.smooth_radius_px > 0 ? params.smooth_radius_px : k;
  // Normals vary over the smoothing window, not from pixel to pixel: compute them on a grid of
  // the tangent step (the tangents reach one node each way) and give every pixel its nearest
  // node's normal, where the pixel's depth agrees with the node's (so no normal crosses a
  // depth edge).
  const int stride = NormalGridStride(k);
  const int kn = std::max(1, static_cast<int>(std::lround(static_cast<double>(k) / stride)));
  // The box of radius r pixels, sampled on the grid: the nodes within r pixels, rounded up.
  const int rn = (r + stride - 1) / stride;
  thread_local GridBoxSums box;
  box.Compute(cloud, rn, stride);
  const int gw = box.gw, gh = box.gh;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float min_count = static_cast<float>(std::max(3, (2 * rn + 1) * (2 * rn + 1) / 2));
  const float spread = static_cast<float>(params.max_relative_spread);
  // Box means at the nodes; NaN where the window is too empty or straddles a depth edge.
  thread_local std::vector<float> mean_x, mean_y, mean_z;
  const size_t nodes = static_cast<size_t>(gw) * gh;
  for (auto* m : {&mean_x, &mean_y, &mean_z}) m->resize(nodes);
  BoxMeans(box, min_count, spread, mean_x.data(), mean_y.data(), mean_z.data());
  // The nodes' normals are the image's shared normals, written there once: NaN where a node
  // has none (the border nodes too), then the NaN normal every pixel without one points to.
  NormalImage out;
  out.width_px = w;
  out.height_px = h;
  std::vector<Eigen::Vector3f>& grid_normal = out.shared_normals_in_camera;
  grid_normal.reserve(nodes + 1);
  grid_normal.resize(nodes);
  const Eigen::Vector3f no_normal(nan, nan, nan);
  for (int gv = 0; gv < gh; ++gv) {
    Eigen::Vector3f* const out_row = &grid_normal[static_cast<size_t>(gv) * gw];
    if (gv < kn || gv >= gh - kn || gw <= 2 * kn) {
      std::fill(out_row, out_row + gw, no_normal);
      continue;
    }
    std::fill(out_row, out_row + kn, no_normal);
    std::fill(out_row + (gw - kn), out_row + gw, no_normal);
    static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "normals are 3 floats in a row");
    detail::NodeNormalsRow(
        mean_x.data(), mean_y.data(), mean_z.data(), gw, gv, kn, out_row->data());
  }
  const int32_t none = static_cast<int32_t>(nodes);
  // Built a row at a time (no pixel written twice): each row made in a buffer, then appended.
  out.normal_of_pixel.reserve(static_cast<size_t>(w) * h);
  thread_local std::vector<int32_t> row_of;
  row_of.resize(static_cast<size_t>(w));
  const int half = stride / 2;
  // Each pixel's nearest node column, once for all rows (no division per pixel).
  thread_local std::vector<int> node_column;
  node_column.resize(static_cast<size_t>(w));
  for (int u = 0; u < w; ++u) node_column[u] = std::min(gw - 1, (u + half) / stride);
  // The depth a pixel must agree with to take its node's normal: the node's mean, NaN where the
  // node has no normal (a NaN fails the test, as a pixel without depth does).
  thread_local std::vector<float> agree_z;
  agree_z.resize(nodes);
  for (size_t i = 0; i < nodes; ++i)
    agree_z[i] = grid_normal[i].x() == grid_normal[i].x() ? mean_z[i] : nan;
  grid_normal.emplace_back(nan, nan, nan);  // the NaN normal, index `none`
  // Per pixel of a row, its node's index and agreement depth: the same for the rows that share
  // a row of nodes, spread out once for them.
  thread_local std::vector<float> pixel_node_z;
  thread_local std::vector<int32_t> pixel_node;
  pixel_node_z.resize(static_cast<size_t>(w));
  pixel_node.resize(static_cast<size_t>(w));
  int spread_gv = -1;
  for (int v = 0; v < h; ++v) {
    const int gv = std::min(gh - 1, (v + half) / stride);
    if (gv != spread_gv) {
      const size_t row_start = static_cast<size_t>(gv) * gw;
      for (int u = 0; u < w; ++u) {
        const size_t node = row_start + static_cast<size_t>(node_column[u]);
        pixel_node_z[u] = agree_z[node];
        pixel_node[u] = static_cast<int32_t>(node);
      }
      spread_gv = gv;
    }
    int32_t* const row = row_of.data();
    AgreeingNodesRow(depth_at(v), pixel_node_z.data(), pixel_node.data(), spread, none, w, row);
    out.normal_of_pixel.insert(out.normal_of_pixel.end(), row, row + w);
  }
  return out;
}

}  // namespace

NormalImage ComputeNormals(const OrganisedCloud& cloud, const NormalParams& params) {
  // A row of the cloud's points read as their depths (z), gathered into a row of floats.
  thread_local std::vector<float> row_z;
  row_z.resize(static_cast<size_t>(cloud.width_px));
  return NormalsWithDepths(cloud, params, [&](int v) -> const float* {
    const Eigen::Vector3f* const points =
        &cloud.points_in_camera[static_cast<size_t>(v) * cloud.width_px];
    for (int u = 0; u < cloud.width_px; ++u) row_z[u] = points[u].z();
    return row_z.data();
  });
}

NormalImage ComputeNormals(const OrganisedCloud& cloud,
                           const DepthImage& depth,
                           const NormalParams& params) {
  if (depth.width_px != cloud.width_px || depth.height_px != cloud.height_px)
    throw std::invalid_argument("ComputeNormals: the depth image and the cloud differ in size");
  return NormalsWithDepths(cloud, params, [&](int v) {
    return &depth.depth_m[static_cast<size_t>(v) * depth.width_px];
  });
}

}  // namespace forsense3d
