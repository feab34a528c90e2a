#include "forsense3d/measure/segmentation.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

#include "forsense3d/core/simd.hpp"

namespace forsense3d {

void SegmentationParams::Check() const {
  if (!(eps_trunk > 0.0 && eps_trunk < 1.0))
    throw std::invalid_argument("SegmentationParams: eps_trunk must be in (0, 1)");
  if (!(eps_ground > 0.0 && eps_ground < 1.0))
    throw std::invalid_argument("SegmentationParams: eps_ground must be in (0, 1)");
  if (!(ground_grow_eps >= eps_ground && ground_grow_eps < 1.0))
    throw std::invalid_argument("SegmentationParams: ground_grow_eps must be in [eps_ground, 1)");
  if (!(seed_window_fraction > 0.0 && seed_window_fraction <= 1.0))
    throw std::invalid_argument("SegmentationParams: seed_window_fraction must be in (0, 1]");
  if (!(depth_step_abs_m > 0.0) || !(depth_step_rel >= 0.0))
    throw std::invalid_argument("SegmentationParams: depth steps must be positive");
  if (max_seed_attempts < 1 || min_region_pixels < 1)
    throw std::invalid_argument("SegmentationParams: attempts and pixel counts must be >= 1");
  if (!(fork_slab_m > 0.0) || !(fork_min_gap_m > 0.0) || !(fork_min_run_m >= fork_slab_m) ||
      !(fork_max_split_height_m >= 0.0))
    throw std::invalid_argument(
        "SegmentationParams: fork slab, gap and run must be positive (run >= slab), the split "
        "height >= 0");
}

namespace {

// Growth over the 4-neighbours `stride` pixels away (the lattice of the seed's row and column
// at that pitch) that pass `accept` and are depth-continuous (a neighbour's depth within the
// step of the pixel it is reached from; the allowed step grows with the stride), skipping and
// marking the pixels of `mask`: the grown pixels' indices, the seed first, the rest in the
// order grown. The region is every pixel reachable from the seed over these tests, whatever the
// order they are reached in; it is grown a row's span at a time (extended along its row, then
// the rows `stride` above and below read beside it, run by run), each row read in order rather
// than pixel by pixel across the whole region.
template <typename Accept>
std::vector<int> GrowInto(PixelMask& mask,
                          const OrganisedCloud& cloud,
                          int su,
                          int sv,
                          const SegmentationParams& p,
                          Accept&& accept,
                          int stride = 1) {
  const int w = cloud.width_px, h = cloud.height_px, s = stride;
  std::vector<int> region;
  region.reserve(4096);
  // Runs of a row already in the region whose ends and rows beside are still to be looked at:
  // (row start, first, last) pixel indices.
  struct Span {
    int row_start, first, last;
  };
  thread_local std::vector<Span> spans;
  spans.clear();
  // Plain pointers: a byte store into the mask may alias anything.
  uint8_t* const marked = mask.data.data();
  const Eigen::Vector3f* const points = cloud.points_in_camera.data();
  const double step_abs_m = p.depth_step_abs_m, step_rel = p.depth_step_rel;
  // Whether pixel j (in the image, not yet in the region) joins from pixel i.
  const auto joins = [&](int i, int j, int uj, int vj) {
    const float z = points[i].z();
    const float step = static_cast<float>(s * std::max(step_abs_m, step_rel * z));
    const float zj = points[j].z();
    if (!(zj == zj) || std::abs(zj - z) > step) return false;
    return static_cast<bool>(accept(uj, vj, j));
  };
  const int seed = sv * w + su;
  marked[seed] = 1;
  region.push_back(seed);
  spans.push_back({sv * w, seed, seed});
  while (!spans.empty()) {
    const Span span = spans.back();
    spans.pop_back();
    const int row = span.row_start, v = row / w;
    // The span's ends grown along the row.
    int first = span.first, last = span.last;
    while (first - s >= row && !marked[first - s] && joins(first, first - s, first - s - row, v)) {
      first -= s;
      marked[first] = 1;
      region.push_back(first);
    }
    while (last + s < row + w && !marked[last + s] && joins(last, last + s, last + s - row, v)) {
      last += s;
      marked[last] = 1;
      region.push_back(last);
    }
    // Each pixel's neighbours above and below; those that join, run by run, are new spans.
    for (const int dv : {-s, s}) {
      const int vv = v + dv;
      if (vv < 0 || vv >= h) continue;
      const int offset = dv * w;
      int run = -1;  // the first pixel of the run being joined in row vv, -1 for none
      for (int x = first; x <= last; x += s) {
        const int j = x + offset;
        const bool in = !marked[j] && joins(x, j, x - row, vv);
        if (in) {
          marked[j] = 1;
          region.push_back(j);
          if (run < 0) run = j;
        } else if (run >= 0) {
          spans.push_back({row + offset, run, j - s});
          run = -1;
        }
      }
      if (run >= 0) spans.push_back({row + offset, run, last + offset});
    }
  }
  return region;
}

template <typename Accept>
PixelMask Grow(const OrganisedCloud& cloud,
               int su,
               int sv,
               const SegmentationParams& p,
               Accept&& accept,
               int stride = 1) {
  PixelMask mask(cloud.width_px, cloud.height_px);
  GrowInto(mask, cloud, su, sv, p, std::forward<Accept>(accept), stride);
  return mask;
}

/// Whether at least `min_pixels` pixels are ground-like, the mean depth of those on the
/// lattice of `stride` pixels (columns and rows that are multiples of it) and the lattice pixel
/// whose depth is nearest it (the first of equals). `ground_like`: per shared normal.
struct GroundSeed {
  bool enough = false;
  size_t lattice_count = 0;  ///< the ground-like pixels on the lattice
  double mean_m = 0.0;
  size_t best = 0;
};

GroundSeed GroundSeedOf(const OrganisedCloud& cloud,
                        const NormalImage& normals,
                        const uint8_t* ground_like,
                        int stride,
                        int min_pixels) {
  GroundSeed s;
  const int w = cloud.width_px, h = cloud.height_px;
  const int32_t* const of = normals.normal_of_pixel.data();
  const Eigen::Vector3f* p = cloud.points_in_camera.data();
  // The lattice's ground-like pixels' depths gathered once, then summed and searched.
  thread_local std::vector<float> zs;
  thread_local std::vector<size_t> at;
  // Written into room for the whole lattice, then cut to what was found.
  const size_t lattice =
      static_cast<size_t>((w + stride - 1) / stride) * ((h + stride - 1) / stride);
  zs.resize(lattice);
  at.resize(lattice);
  // Each lattice row's flags read first (the reads independent of each other), then its
  // ground-like pixels kept.
  thread_local std::vector<uint8_t> flags;
  flags.resize(static_cast<size_t>((w + stride - 1) / stride));
  uint8_t* const flag = flags.data();
  size_t found = 0;
  for (int v = 0; v < h; v += stride) {
    const size_t row = static_cast<size_t>(v) * w;
    for (int u = 0, k = 0; u < w; u += stride, ++k) flag[k] = ground_like[of[row + u]];
    for (int u = 0, k = 0; u < w; u += stride, ++k) {
      const size_t i = row + u;
      zs[found] = p[i].z();
      at[found] = i;
      found += flag[k];
    }
  }
  zs.resize(found);
  at.resize(found);
  s.lattice_count = zs.size();
  // The lattice's pixels are among the image's: the image's are counted only where the
  // lattice's are too few.
  s.enough = zs.size() >= static_cast<size_t>(min_pixels);
  const size_t size = normals.size();
  if (!s.enough) {
    int n = 0;
    for (size_t i = 0; i < size && n < min_pixels; ++i) n += ground_like[of[i]];
    s.enough = n >= min_pixels;
  }
  if (!s.enough) return s;
  if (zs.empty()) {  // ground-like pixels between the lattice's only
    for (size_t i = 0; i < size; ++i)
      if (ground_like[of[i]]) {
        zs.push_back(p[i].z());
        at.push_back(i);
      }
  }
  const size_t m = zs.size();
  const float* const z = zs.data();
  double sum = 0.0;
  for (size_t k = 0; k < m; ++k) sum += z[k];
  s.mean_m = sum / static_cast<double>(m);
  double best_diff = 1e30;
  for (size_t k = 0; k < m; ++k) {
    const double diff = std::abs(z[k] - s.mean_m);
    if (diff < best_diff) {
      best_diff = diff;
      s.best = at[k];
    }
  }
  return s;
}

/// |n . g| of `count` normals (x, y, z floats in a row) and whether each is a normal (not NaN):
/// n . g as Eigen's dot takes it, x gx + (y gy + z gz) (its unrolled sum splits the three
/// terms into the first and the other two), each product and sum rounded.
FORSENSE3D_AVX2_CLONES
void AbsCosines(const float* __restrict xyz,
                size_t count,
                float gx,
                float gy,
                float gz,
                float* __restrict abs_cos,
                uint8_t* __restrict has_normal) {
  for (size_t k = 0; k < count; ++k) {
    const float x = xyz[3 * k], y = xyz[3 * k + 1], z = xyz[3 * k + 2];
    has_normal[k] = x == x;
    abs_cos[k] = std::abs(x * gx + (y * gy + z * gz));
  }
}

/// Per shared normal (NormalImage::shared_normals_in_camera): |n . g|, and whether it is a
/// normal (not NaN).
void CosinesToGravity(const NormalImage& normals,
                      const Eigen::Vector3f& g,
                      std::vector<float>* abs_cos,
                      std::vector<uint8_t>* has_normal) {
  const size_t shared = normals.shared_normals_in_camera.size();
  abs_cos->resize(shared);
  has_normal->resize(shared);
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "normals are 3 floats in a row");
  // The normals' floats from the array's start (no normal dereferenced: there may be none).
  AbsCosines(reinterpret_cast<const float*>(normals.shared_normals_in_camera.data()),
             shared,
             g.x(),
             g.y(),
             g.z(),
             abs_cos->data(),
             has_normal->data());
}

/// The shared normals' |n . g| and has-a-normal flags: the classes' own where they were
/// classified against g (the same unit vector, to the bit), else computed here. Moved, not
/// copied: a moved vector keeps its buffer, which the pointers may point into.
struct Cosines {
  Cosines() = default;
  Cosines(const Cosines&) = delete;
  Cosines& operator=(const Cosines&) = delete;
  Cosines(Cosines&&) = default;
  Cosines& operator=(Cosines&&) = default;
  std::vector<float> own_cos;
  std::vector<uint8_t> own_has;
  const float* abs_cos = nullptr;
  const uint8_t* has_normal = nullptr;
};

Cosines CosinesFor(const NormalImage& normals,
                   const NormalClasses& classes,
                   const Eigen::Vector3f& g) {
  Cosines c;
  const size_t shared = normals.shared_normals_in_camera.size();
  if (classes.gravity_down_in_camera == g && classes.abs_cos_to_gravity.size() == shared &&
      classes.has_normal.size() == shared) {
    c.abs_cos = classes.abs_cos_to_gravity.data();
    c.has_normal = classes.has_normal.data();
  } else {
    CosinesToGravity(normals, g, &c.own_cos, &c.own_has);
    c.abs_cos = c.own_cos.data();
    c.has_normal = c.own_has.data();
  }
  return c;
}

/// For each shared normal, whether it is a normal and `holds(|n . g|)`. Made once per normal,
/// a pixel reads its normal's answer.
template <typename Holds>
void FlagCosines(const float* abs_cos,
                 const uint8_t* has_normal,
                 size_t shared,
                 Holds&& holds,
                 std::vector<uint8_t>* flags) {
  flags->resize(shared);
  uint8_t* const out = flags->data();
  for (size_t k = 0; k < shared; ++k)
    out[k] = static_cast<uint8_t>(has_normal[k] & static_cast<uint8_t>(holds(abs_cos[k])));
}

// Flood fill of the pixels without depth that touch the window [u0, u1] x [v0, v1]; true when
// it reaches the image border that gravity points to.
bool EmptyRegionReachesGroundSide(
    const OrganisedCloud& cloud, const Eigen::Vector3d& g, int u0, int v0, int u1, int v1) {
  const int w = cloud.width_px, h = cloud.height_px;
  const bool rows = std::abs(g.y()) >= std::abs(g.x());
  const bool positive = rows ? g.y() > 0.0 : g.x() > 0.0;
  std::vector<uint8_t> seen(static_cast<size_t>(w) * h, 0);
  std::vector<int> queue;
  for (int v = v0; v <= v1; ++v)
    for (int u = u0; u <= u1; ++u)
      if (!cloud.valid(u, v)) {
        seen[static_cast<size_t>(v) * w + u] = 1;
        queue.push_back(v * w + u);
      }
  for (size_t head = 0; head < queue.size(); ++head) {
    const int u = queue[head] % w, v = queue[head] / w;
    if (rows ? (positive ? v == h - 1 : v == 0) : (positive ? u == w - 1 : u == 0)) return true;
    const int nu[4] = {u + 1, u - 1, u, u}, nv[4] = {v, v, v + 1, v - 1};
    for (int k = 0; k < 4; ++k) {
      if (nu[k] < 0 || nu[k] >= w || nv[k] < 0 || nv[k] >= h) continue;
      const size_t j = static_cast<size_t>(nv[k]) * w + nu[k];
      if (seen[j] || cloud.valid(nu[k], nv[k])) continue;
      seen[j] = 1;
      queue.push_back(static_cast<int>(j));
    }
  }
  return false;
}

}  // namespace

NormalClasses ClassifyNormals(const NormalImage& normals,
                              const Eigen::Vector3d& gravity_down,
                              const SegmentationParams& p) {
  p.Check();
  NormalClasses c;
  const Eigen::Vector3f g = gravity_down.normalized().cast<float>();
  c.gravity_down_in_camera = g;
  CosinesToGravity(normals, g, &c.abs_cos_to_gravity, &c.has_normal);
  const size_t shared = c.has_normal.size();
  const float* const cos = c.abs_cos_to_gravity.data();
  const uint8_t* const has = c.has_normal.data();
  FlagCosines(
      cos, has, shared, [&](float d) { return d < p.eps_trunk; }, &c.trunk_like_normal);  // Eq. (4)
  FlagCosines(
      cos,
      has,
      shared,
      [&](float d) { return d > 1.0 - p.eps_ground; },
      &c.ground_like_normal);  // Eq. (5)
  return c;
}

namespace {

void CheckClassesFit(const NormalImage& normals, const NormalClasses& classes, const char* what) {
  const size_t shared = normals.shared_normals_in_camera.size();
  if (classes.trunk_like_normal.size() != shared || classes.ground_like_normal.size() != shared)
    throw std::invalid_argument(std::string(what) +
                                ": the classes were not made for these normals (ClassifyNormals "
                                "of the same NormalImage)");
}

/// The pixels whose normal's flag is set.
PixelMask MaskOfFlags(const NormalImage& normals, const std::vector<uint8_t>& flags) {
  PixelMask mask(normals.width_px, normals.height_px);
  const int32_t* const of = normals.normal_of_pixel.data();
  const uint8_t* const flag = flags.data();
  uint8_t* const out = mask.data.data();
  const size_t size = normals.size();
  for (size_t i = 0; i < size; ++i) out[i] = flag[of[i]];
  return mask;
}

}  // namespace

PixelMask TrunkLikeMask(const NormalImage& normals, const NormalClasses& classes) {
  CheckClassesFit(normals, classes, "TrunkLikeMask");
  return MaskOfFlags(normals, classes.trunk_like_normal);
}

PixelMask GroundLikeMask(const NormalImage& normals, const NormalClasses& classes) {
  CheckClassesFit(normals, classes, "GroundLikeMask");
  return MaskOfFlags(normals, classes.ground_like_normal);
}

GroundSegmentation SegmentGround(const OrganisedCloud& cloud,
                                 const NormalImage& normals,
                                 const NormalClasses& classes,
                                 const Eigen::Vector3d& gravity_down,
                                 const SegmentationParams& p) {
  p.Check();
  CheckClassesFit(normals, classes, "SegmentGround");
  GroundSegmentation out;
  out.status = MeasureStatus::kNoGround;
  out.mask = PixelMask(cloud.width_px, cloud.height_px);
  // The ground is large and only feeds the plane fit: grow it on a grid of `stride` pixels,
  // then fill each grown node's cell with its valid ground-like pixels.
  const int stride = std::max(1, static_cast<int>(std::min(cloud.width_px, cloud.height_px) / 160));
  // Seed: the ground pixel whose depth is closest to the mean ground depth (Xiang et al.
  // 2025, 2.2), among those on the grid.
  out.grid_px = stride;
  const GroundSeed seed =
      GroundSeedOf(cloud, normals, classes.ground_like_normal.data(), stride, p.min_region_pixels);
  if (!seed.enough) return out;
  const size_t best = seed.best;
  out.seed = {
      true, static_cast<int>(best % cloud.width_px), static_cast<int>(best / cloud.width_px)};
  const Eigen::Vector3f g = gravity_down.normalized().cast<float>();
  const float grow = static_cast<float>(1.0 - p.ground_grow_eps);
  // Whether each shared normal is ground-like enough to grow over.
  const Cosines cos = CosinesFor(normals, classes, g);
  thread_local std::vector<uint8_t> grows;
  FlagCosines(
      cos.abs_cos,
      cos.has_normal,
      normals.shared_normals_in_camera.size(),
      [&](float d) { return d > grow; },
      &grows);
  const uint8_t* const grows_at = grows.data();
  const int32_t* const of = normals.normal_of_pixel.data();
  const PixelMask nodes = Grow(
      cloud,
      out.seed.u_px,
      out.seed.v_px,
      p,
      [&](int, int, int j) { return grows_at[of[j]] != 0; },
      stride);
  // Each grown node's cell (the stride x stride pixels from the node on: the nodes lie on
  // the seed's grid) filled with its pixels that grow. The plane is fitted to the nodes'
  // points, in pixel order: a stride^2-th of the region's, where RANSAC takes an even
  // subsample of them anyway (GroundPlaneParams::max_points).
  const int w = cloud.width_px, h = cloud.height_px;
  const int u0 = out.seed.u_px % stride, v0 = out.seed.v_px % stride;
  const uint8_t* const grown = nodes.data.data();
  uint8_t* const mask = out.mask.data.data();
  const Eigen::Vector3f* const points = cloud.points_in_camera.data();
  out.points_in_camera.reserve(seed.lattice_count + 1);
  int count = 0;
  // Per row of nodes: its runs of grown nodes, found once, then their cells filled in each of
  // the stride rows.
  struct CellRun {
    int first, end;  ///< columns [first, end)
  };
  thread_local std::vector<CellRun> runs;
  for (int vn = v0; vn < h; vn += stride) {
    const uint8_t* const node_of_row = grown + static_cast<size_t>(vn) * w;
    runs.clear();
    for (int un = u0; un < w; un += stride) {
      if (!node_of_row[un]) continue;
      int last = un;
      while (last + stride < w && node_of_row[last + stride]) last += stride;
      runs.push_back({un, std::min(last + stride, w)});
      un = last;
    }
    if (runs.empty()) continue;
    for (int v = vn; v < std::min(vn + stride, h); ++v) {
      const size_t row = static_cast<size_t>(v) * w;
      const int32_t* const of_row = of + row;
      uint8_t* const mask_row = mask + row;
      for (const CellRun& run : runs)
        for (int u = run.first; u < run.end; ++u) {
          const uint8_t in = grows_at[of_row[u]];
          mask_row[u] = in;
          count += in;
        }
    }
    const size_t row = static_cast<size_t>(vn) * w;
    for (const CellRun& run : runs)
      for (int u = run.first; u < run.end; u += stride)
        if (grown[row + u]) out.points_in_camera.push_back(points[row + u]);
  }
  out.num_pixels = count;
  if (count >= p.min_region_pixels) out.status = MeasureStatus::kOk;
  return out;
}

namespace {

/// SplitForkedRegion over the region's pixel indices, its parts as pixel indices too.
struct PixelSplit {
  RegionSplit kind = RegionSplit::kNone;
  double fork_height_m = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::vector<int>> parts;
};

/// Pixels on either side of a slab's gap for it to count as one.
constexpr int kMinSidePixels = 3;
/// A run of parted slabs is the parting when this share of its slabs with data parted.
constexpr double kMinPartedShare = 0.8;
/// Stems meet at the parting when their gap there is within this share of their mean width.
constexpr double kMeetingGapOfWidth = 0.35;
/// The most bins across the view a slab is counted in.
constexpr double kMaxBins = 2000.0;

/// The region's pixels cut into height slabs and counted in bins across the view.
struct SlabGrid {
  std::vector<float> heights, across;  ///< each pixel's height and place across the view
  float lo = 1e9f, hi = -1e9f, a_lo = 1e9f, a_hi = -1e9f;
  int num_slabs = 0, num_bins = 0;
  double bin = 0.0;         ///< the bins' width, metres
  std::vector<int> counts;  ///< slab-major
  double slab_m = 0.0;
  int SlabOf(size_t k) const {
    return std::min(num_slabs - 1, static_cast<int>((heights[k] - lo) / slab_m));
  }
  double SlabHeight(int s) const { return lo + (s + 0.5) * slab_m; }
};

/// The grid of `pixels`: slabs fork_slab_m high, bins a sixth of the smallest gap wide (at
/// most kMaxBins); num_slabs 0 when the region has no height.
SlabGrid GridOfPixels(const OrganisedCloud& cloud,
                      const std::vector<int>& pixels,
                      const Plane& ground,
                      const Eigen::Vector3d& side_in_camera,
                      const SegmentationParams& p) {
  SlabGrid g;
  g.slab_m = p.fork_slab_m;
  g.heights.resize(pixels.size());
  g.across.resize(pixels.size());
  const Eigen::Vector3f up = ground.normal_up.cast<float>();
  const Eigen::Vector3f side_f = side_in_camera.normalized().cast<float>();
  const float offset = static_cast<float>(ground.offset_m);
  for (size_t k = 0; k < pixels.size(); ++k) {
    const Eigen::Vector3f& q = cloud.points_in_camera[static_cast<size_t>(pixels[k])];
    g.heights[k] = up.dot(q) + offset;
    g.across[k] = side_f.dot(q);
    g.lo = std::min(g.lo, g.heights[k]);
    g.hi = std::max(g.hi, g.heights[k]);
    g.a_lo = std::min(g.a_lo, g.across[k]);
    g.a_hi = std::max(g.a_hi, g.across[k]);
  }
  if (!(g.hi > g.lo)) return g;
  g.num_slabs = static_cast<int>((g.hi - g.lo) / p.fork_slab_m) + 1;
  g.bin = std::max(p.fork_min_gap_m / 6.0, (g.a_hi - g.a_lo) / kMaxBins);
  g.num_bins = static_cast<int>((g.a_hi - g.a_lo) / g.bin) + 1;
  g.counts.assign(static_cast<size_t>(g.num_slabs) * g.num_bins, 0);
  for (size_t k = 0; k < pixels.size(); ++k) {
    const int b = std::min(g.num_bins - 1, static_cast<int>((g.across[k] - g.a_lo) / g.bin));
    ++g.counts[static_cast<size_t>(g.SlabOf(k)) * g.num_bins + b];
  }
  return g;
}

/// A slab's widest gap across the view.
struct SlabSplit {
  bool data = false, parted = false;
  double mid = 0.0, gap = 0.0, width = 0.0;  // gap centre and width; the narrower side
};

/// Each slab's widest gap between occupied bins with kMinSidePixels on either side; parted
/// where the gap and both sides are fork_min_gap_m wide.
std::vector<SlabSplit> SlabSplits(const SlabGrid& g, const SegmentationParams& p) {
  std::vector<SlabSplit> split(static_cast<size_t>(g.num_slabs));
  for (int s = 0; s < g.num_slabs; ++s) {
    const int* c = &g.counts[static_cast<size_t>(s) * g.num_bins];
    int total = 0, first = -1, last = -1;
    for (int b = 0; b < g.num_bins; ++b)
      if (c[b]) {
        total += c[b];
        if (first < 0) first = b;
        last = b;
      }
    SlabSplit& r = split[static_cast<size_t>(s)];
    if (total < 2 * kMinSidePixels) continue;
    r.data = true;
    int left = 0, prev = -1, gap_from = -1, gap_to = -1;
    for (int b = first; b <= last; ++b) {
      if (!c[b]) continue;
      if (prev >= 0 && left >= kMinSidePixels && total - left >= kMinSidePixels &&
          (gap_from < 0 || b - prev > gap_to - gap_from))
        gap_from = prev, gap_to = b;
      left += c[b];
      prev = b;
    }
    if (gap_from < 0) continue;
    r.gap = (gap_to - gap_from) * g.bin;
    r.mid = g.a_lo + (0.5 * (gap_from + gap_to) + 0.5) * g.bin;
    r.width = std::min(gap_from - first, last - gap_to) * g.bin;
    r.parted = r.gap >= p.fork_min_gap_m && r.width >= p.fork_min_gap_m;
  }
  return split;
}

/// The parting: slabs [start, top], and the slabs with data above it. start < 0 for none.
struct PartingRun {
  int start = -1, top = -1, above = 0;
};

/// Whether slabs [run_start, run_top] span fork_min_run_m with kMinPartedShare of them parted.
bool IsParting(const std::vector<SlabSplit>& split,
               int run_start,
               int run_top,
               const SegmentationParams& p) {
  int with_data = 0, parted = 0;
  for (int s = run_start; s <= run_top; ++s) {
    with_data += split[static_cast<size_t>(s)].data;
    parted += split[static_cast<size_t>(s)].parted;
  }
  return (run_top - run_start + 1) * p.fork_slab_m >= p.fork_min_run_m &&
         parted >= kMinPartedShare * with_data;
}

/// Runs of parted slabs read from the top down, each ended below by two unparted slabs in a
/// row (one unparted slab inside is noise): the highest that IsParting is the parting. Above
/// it, one of a fork's stems may have left the view.
PartingRun FindPartingRun(const std::vector<SlabSplit>& split, const SegmentationParams& p) {
  PartingRun out;
  int run_top = -1, run_start = -1, streak = 0, data_above = 0, above = 0;
  for (int s = static_cast<int>(split.size()) - 1; s >= 0; --s) {
    const SlabSplit& r = split[static_cast<size_t>(s)];
    if (!r.data) continue;
    if (r.parted) {
      if (run_top < 0) run_top = s, above = data_above;
      run_start = s;
      streak = 0;
    } else if (++streak >= 2) {
      if (run_top >= 0) {
        if (IsParting(split, run_start, run_top, p)) return {run_start, run_top, above};
        run_top = -1;
      }
      streak = 0;
    }
    ++data_above;
  }
  if (run_top >= 0 && IsParting(split, run_start, run_top, p)) out = {run_start, run_top, above};
  return out;
}

/// The gap and its centre against height over the parting run, by least squares.
struct PartingFit {
  double width = 0.0;         ///< the stems' mean width over the run
  double gap_at_split = 0.0;  ///< the gap's line at the run's foot
  double widening = 0.0;      ///< how much the gap's line widens over the run
  double meet_h = 0.0;        ///< where the gap's line reaches zero, within the region
  double mid_intercept = 0.0, mid_slope = 0.0;  ///< the gap's centre against height
};

PartingFit FitParting(const SlabGrid& g,
                      const std::vector<SlabSplit>& split,
                      const PartingRun& run) {
  double n = 0, sh = 0, shh = 0, sg = 0, shg = 0, sm = 0, shm = 0, width = 0;
  for (int s = run.start; s <= run.top; ++s) {
    const SlabSplit& r = split[static_cast<size_t>(s)];
    if (!r.parted) continue;
    const double hs = g.SlabHeight(s);
    n += 1, sh += hs, shh += hs * hs, sg += r.gap, shg += hs * r.gap;
    sm += r.mid, shm += hs * r.mid, width += r.width;
  }
  PartingFit f;
  f.width = width / n;
  const double det = n * shh - sh * sh;
  const double gap_slope = det > 1e-12 ? (n * shg - sh * sg) / det : 0.0;
  f.mid_slope = det > 1e-12 ? (n * shm - sh * sm) / det : 0.0;
  f.mid_intercept = (sm - f.mid_slope * sh) / n;
  const double split_h = g.lo + run.start * g.slab_m;
  f.gap_at_split = (sg - gap_slope * sh) / n + gap_slope * split_h;
  f.widening = gap_slope * (run.top - run.start + 1) * g.slab_m;
  f.meet_h = std::clamp(
      split_h - f.gap_at_split / std::max(gap_slope, 1e-6), static_cast<double>(g.lo), split_h);
  return f;
}

PixelSplit SplitForkedPixels(const OrganisedCloud& cloud,
                             const std::vector<int>& pixels,
                             const Plane& ground,
                             const Eigen::Vector3d& side_in_camera,
                             const SegmentationParams& p) {
  PixelSplit out;
  const SlabGrid g = GridOfPixels(cloud, pixels, ground, side_in_camera, p);
  if (g.num_slabs == 0) return out;
  const std::vector<SlabSplit> split = SlabSplits(g, p);
  const PartingRun run = FindPartingRun(split, p);
  if (run.start < 0) return out;
  const PartingFit f = FitParting(g, split, run);
  const bool meets = f.gap_at_split <= std::max(p.fork_min_gap_m, kMeetingGapOfWidth * f.width);
  if (meets && f.widening >= p.fork_min_gap_m)
    out.kind = f.meet_h > p.fork_max_split_height_m ? RegionSplit::kHighFork : RegionSplit::kFork;
  else if (f.gap_at_split > f.width && run.above <= 1)  // two stems in view to the region's top
    out.kind = RegionSplit::kApart;
  else
    return out;
  if (out.kind != RegionSplit::kApart) out.fork_height_m = f.meet_h;
  if (out.kind == RegionSplit::kHighFork) {
    out.parts.emplace_back();
    for (size_t k = 0; k < pixels.size(); ++k)
      if (g.SlabOf(k) < run.start) out.parts[0].push_back(pixels[k]);
    return out;
  }
  out.parts.resize(2);  // left, right
  for (size_t k = 0; k < pixels.size(); ++k) {
    const int s = g.SlabOf(k);
    if (s < run.start) continue;
    const SlabSplit& r = split[static_cast<size_t>(s)];
    const double mid = r.parted ? r.mid : f.mid_intercept + f.mid_slope * g.SlabHeight(s);
    out.parts[g.across[k] < mid ? 0 : 1].push_back(pixels[k]);
  }
  return out;
}

}  // namespace

RegionSplitResult SplitForkedRegion(const OrganisedCloud& cloud,
                                    const PixelMask& region,
                                    const Plane& ground,
                                    const Eigen::Vector3d& side_in_camera,
                                    const SegmentationParams& p) {
  std::vector<int> pixels;
  for (size_t k = 0; k < region.data.size(); ++k)
    if (region.data[k]) pixels.push_back(static_cast<int>(k));
  const PixelSplit split = SplitForkedPixels(cloud, pixels, ground, side_in_camera, p);
  RegionSplitResult out;
  out.kind = split.kind;
  out.fork_height_m = split.fork_height_m;
  for (const std::vector<int>& part : split.parts) {
    PixelMask mask(region.width_px, region.height_px);
    for (const int pixel : part) mask.data[static_cast<size_t>(pixel)] = 1;
    out.parts.push_back(std::move(mask));
  }
  return out;
}

namespace {

/// Grows a region from each seed in turn (nearest first, the regions already grown skipped) and
/// keeps those that are stems: tall, or with a vertical surface, spanning min_trunk_span_m of
/// height. Stops after `max_regions` stems or `max_attempts` seeds.
/// Seeds tried per stem asked for, at the least, when every stem in view is grown.
constexpr int kSeedsPerStem = 40;
/// A region this large is marked in a mask and read in memory order (a stem close up on a fine
/// grid): its pixels in growing order would each cost a cache miss.
constexpr int kMaskedRegionPixels = 20000;
/// A region at least this many times taller than wide is a stem whatever its normals say.
constexpr double kTallAspect = 2.0;

/// What the stems grow in.
struct StemScene {
  const OrganisedCloud& cloud;
  const NormalImage& normals;
  const NormalClasses& classes;
  const Plane& ground;
  Eigen::Vector3f gravity_down;  ///< unit
  Eigen::Vector3d side;          ///< the horizontal direction across the view, for a width
  /// Per shared normal (NormalImage::shared_normals_in_camera): |n . g| and whether it is a
  /// normal (the classes', where they were made against the same gravity), and whether it is
  /// ground-like (|n . g| > 1 - eps_ground). A pixel reads its normal's flags.
  Cosines cos;
  std::vector<uint8_t> ground_like;
  bool GroundLike(size_t pixel) const { return ground_like[NormalOf(pixel)] != 0; }
  size_t NormalOf(size_t pixel) const {
    return static_cast<size_t>(normals.normal_of_pixel[pixel]);
  }
};

/// How many stems GrowStems grows, from how many seeds, and whether forked regions are split.
struct GrowStemsParams {
  int max_regions = 1;
  int max_attempts = 50;
  bool split_forks = false;
  bool mean_columns = false;  ///< each stem's mean image column too (to order them)
};

struct GrowStemsResult {
  std::vector<TrunkSegmentation> stems;
  std::vector<double> mean_u_px;  ///< with mean_columns: each stem's mean column
  int attempts = 0;               ///< seeds grown
};

/// A region's extent: its heights above the ground and across the view, its normals, and the
/// pixel standing in for the seed (the seed, or a split part's pixel nearest it).
struct RegionExtent {
  double lo = 1e9, hi = -1e9, left = 1e9, right = -1e9;
  int with_normal = 0, trunk_like = 0;
  int seed_u = 0, seed_v = 0;
};

/// The region's pixels as a mask, and the first and last pixel it holds.
struct RegionMask {
  PixelMask mask;
  size_t first = 0, last = 0;
};

RegionMask MaskOf(const std::vector<int>& pixels, int w, int h) {
  RegionMask m{PixelMask(w, h), 0, 0};
  m.first = m.mask.data.size();
  for (const int pixel : pixels) {
    const size_t k = static_cast<size_t>(pixel);
    m.mask.data[k] = 1;
    m.first = std::min(m.first, k);
    m.last = std::max(m.last, k);
  }
  return m;
}

RegionExtent ExtentOf(const StemScene& sc,
                      const std::vector<int>& pixels,
                      const RegionMask* by_rows,
                      int su,
                      int sv) {
  const int w = sc.cloud.width_px;
  RegionExtent e;
  e.seed_u = su, e.seed_v = sv;
  // A part of a split region may not hold the seed: its pixel nearest the seed stands in.
  // Ties go to the lower index: the same pixel in whatever order the part comes.
  if (pixels.front() != sv * w + su) {
    long seed_d2 = -1;
    for (const int pixel : pixels) {
      const int ku = pixel % w, kv = pixel / w;
      const long d2 =
          static_cast<long>(ku - su) * (ku - su) + static_cast<long>(kv - sv) * (kv - sv);
      if (seed_d2 < 0 || d2 < seed_d2 || (d2 == seed_d2 && pixel < e.seed_v * w + e.seed_u))
        seed_d2 = d2, e.seed_u = ku, e.seed_v = kv;
    }
  }
  // The extents in locals (kept in registers rather than stored through a reference at each
  // pixel), from plain pointers (a byte read may alias anything).
  double lo = e.lo, hi = e.hi, left = e.left, right = e.right;
  int with_normal = 0, trunk_like = 0;
  const Eigen::Vector3f* const points = sc.cloud.points_in_camera.data();
  const int32_t* const normal_of = sc.normals.normal_of_pixel.data();
  const uint8_t* const has_normal = sc.cos.has_normal;
  const uint8_t* const trunk = sc.classes.trunk_like_normal.data();
  const Plane ground = sc.ground;
  const Eigen::Vector3d side = sc.side;
  const auto visit = [&](size_t k) {
    const Eigen::Vector3d q = points[k].cast<double>();
    const double hk = ground.Height(q);
    lo = std::min(lo, hk);
    hi = std::max(hi, hk);
    const double across = side.dot(q);
    left = std::min(left, across);
    right = std::max(right, across);
    const size_t n = static_cast<size_t>(normal_of[k]);
    const int with = has_normal[n];
    with_normal += with;
    trunk_like += with * trunk[n];
  };
  if (!by_rows) {
    for (const int pixel : pixels) visit(static_cast<size_t>(pixel));
  } else {
    const uint8_t* const mask = by_rows->mask.data.data();
    for (size_t k = by_rows->first; k <= by_rows->last; ++k)
      if (mask[k]) visit(k);
  }
  e.lo = lo, e.hi = hi, e.left = left, e.right = right;
  e.with_normal = with_normal;
  e.trunk_like = trunk_like;
  return e;
}

/// The mean image column of a stem's pixels. The columns' sum is an integer, exact in 64 bits
/// (and in a double, below 2^53). A pixel's row is its index over the width in a double,
/// truncated: the quotient of two integers below 2^31 is never rounded up to the next
/// integer, so it truncates to the row. No integer division per pixel.
double MeanColumn(const std::vector<int>& pixels, int width_px) {
  const double w = width_px;
  int64_t sum_u = 0;
  for (const int pixel : pixels) {
    const int v = static_cast<int>(pixel / w);
    sum_u += pixel - v * width_px;
  }
  return static_cast<double>(sum_u) / static_cast<double>(pixels.size());
}

/// The region as a stem when it is one: large enough, and tall or with a surface that stands
/// vertical (most normals meet the trunk condition, as for a big stem seen close up). A bush or
/// a stone is neither.
std::optional<TrunkSegmentation> StemOfRegion(const StemScene& sc,
                                              const std::vector<int>& pixels,
                                              int su,
                                              int sv,
                                              const SegmentationParams& p) {
  const int count = static_cast<int>(pixels.size());
  if (count < p.min_region_pixels) return std::nullopt;
  const int w = sc.cloud.width_px, h = sc.cloud.height_px;
  std::optional<RegionMask> by_rows;
  if (count > kMaskedRegionPixels) by_rows = MaskOf(pixels, w, h);
  const RegionExtent e = ExtentOf(sc, pixels, by_rows ? &*by_rows : nullptr, su, sv);
  const bool tall = e.hi - e.lo >= kTallAspect * (e.right - e.left);
  const bool vertical = tall || e.trunk_like >= p.min_trunk_like_fraction * e.with_normal;
  if (e.hi - e.lo < p.min_trunk_span_m || !vertical) return std::nullopt;
  TrunkSegmentation t;
  t.status = MeasureStatus::kOk;
  t.seed = {true, e.seed_u, e.seed_v};
  if (by_rows) {
    t.mask = std::move(by_rows->mask);
  } else {
    t.mask = PixelMask(w, h);
    for (const int pixel : pixels) t.mask.data[static_cast<size_t>(pixel)] = 1;
  }
  t.height_span_m = e.hi - e.lo;
  return t;
}

/// Grows a region from each candidate seed in turn, nearest first (`candidates`: depth, pixel),
/// and keeps the stems among them (StemOfRegion); with split_forks, a forked region's stems
/// apart (SplitForkedPixels), those of one fork sharing a fork id.
GrowStemsResult GrowStems(const StemScene& sc,
                          const SegmentationParams& p,
                          std::vector<std::pair<float, int>> candidates,
                          const GrowStemsParams& gp) {
  const int w = sc.cloud.width_px, h = sc.cloud.height_px;
  GrowStemsResult out;
  // Nearest first. The first seed usually grows the stem: it is found by one scan, and the
  // heap is built only where more seeds are tried (the same order: no two candidates are equal).
  bool heap = false;
  auto next_nearest = [&]() {
    if (!heap && out.attempts > 0) {
      std::make_heap(candidates.begin(), candidates.end(), std::greater<>());
      heap = true;
    }
    if (heap) {
      std::pop_heap(candidates.begin(), candidates.end(), std::greater<>());
    } else {
      std::iter_swap(std::min_element(candidates.begin(), candidates.end()), candidates.end() - 1);
    }
    const int i = candidates.back().second;
    candidates.pop_back();
    return i;
  };
  PixelMask tried(w, h);
  auto accept = [&](int, int, int j) {
    if (sc.GroundLike(static_cast<size_t>(j))) return false;
    return sc.ground.Height(sc.cloud.points_in_camera[j].cast<double>()) > p.min_height_m;
  };
  auto keep = [&](const std::vector<int>& pixels, int su, int sv, double fork_height_m, int id) {
    std::optional<TrunkSegmentation> t = StemOfRegion(sc, pixels, su, sv, p);
    if (!t) return;
    if (gp.mean_columns) out.mean_u_px.push_back(MeanColumn(pixels, sc.cloud.width_px));
    t->fork_height_m = fork_height_m;
    t->fork_id = id;
    out.stems.push_back(std::move(*t));
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  int forks = 0;
  while (!candidates.empty() && static_cast<int>(out.stems.size()) < gp.max_regions) {
    const int i = next_nearest();
    if (out.attempts >= gp.max_attempts) break;
    if (tried.data[i]) continue;
    ++out.attempts;
    const int su = i % w, sv = i / w;
    // The region's pixels are marked tried as it grows: a region grown once is not seeded
    // again, nor grown into.
    const std::vector<int> region = GrowInto(tried, sc.cloud, su, sv, p, accept);
    PixelSplit split;
    if (gp.split_forks && static_cast<int>(region.size()) >= p.min_region_pixels)
      split = SplitForkedPixels(sc.cloud, region, sc.ground, sc.side, p);
    if (split.kind == RegionSplit::kNone) {
      keep(region, su, sv, nan, 0);
    } else if (split.kind == RegionSplit::kHighFork) {
      keep(split.parts[0], su, sv, split.fork_height_m, ++forks);
    } else {
      const bool fork = split.kind == RegionSplit::kFork;
      const int id = fork ? ++forks : 0;
      const size_t before = out.stems.size();
      for (const std::vector<int>& part : split.parts)
        if (static_cast<int>(out.stems.size()) < gp.max_regions)
          keep(part, su, sv, fork ? split.fork_height_m : nan, id);
      // A fork with one stem kept (the other too small) is no fork in this frame.
      if (fork && out.stems.size() == before + 1) {
        out.stems.back().fork_id = 0;
        out.stems.back().fork_height_m = nan;
      }
    }
  }
  return out;
}

/// The scene for GrowStems: the side direction from gravity and the optical axis.
StemScene SceneOf(const OrganisedCloud& cloud,
                  const NormalImage& normals,
                  const NormalClasses& classes,
                  const Eigen::Vector3d& gravity_down,
                  const Plane& ground,
                  const SegmentationParams& p) {
  Eigen::Vector3d side = gravity_down.cross(Eigen::Vector3d::UnitZ());
  side = side.norm() > 1e-9 ? side.normalized() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3f g = gravity_down.normalized().cast<float>();
  StemScene sc{cloud, normals, classes, ground, g, side, CosinesFor(normals, classes, g), {}};
  const float ground_like = static_cast<float>(1.0 - p.eps_ground);
  FlagCosines(
      sc.cos.abs_cos,
      sc.cos.has_normal,
      normals.shared_normals_in_camera.size(),
      [&](float d) { return d > ground_like; },
      &sc.ground_like);
  return sc;
}

}  // namespace

TrunkSegmentation SegmentTrunk(const OrganisedCloud& cloud,
                               const NormalImage& normals,
                               const NormalClasses& classes,
                               const Eigen::Vector3d& gravity_down,
                               const Plane& ground,
                               const SegmentationParams& p) {
  p.Check();
  CheckClassesFit(normals, classes, "SegmentTrunk");
  const int w = cloud.width_px, h = cloud.height_px;
  TrunkSegmentation out;
  out.status = MeasureStatus::kNoTrunk;
  out.mask = PixelMask(w, h);
  // Central window of M_t pixels, scaled from 500 px at 1440 px (Xiang et al. 2025).
  const int m = std::max(3, static_cast<int>(std::lround(p.seed_window_fraction * std::min(w, h))));
  const int u0 = std::max(0, w / 2 - m / 2), u1 = std::min(w - 1, u0 + m - 1);
  const int v0 = std::max(0, h / 2 - m / 2), v1 = std::min(h - 1, v0 + m - 1);
  std::vector<std::pair<float, int>> candidates;
  int valid = 0;
  for (int v = v0; v <= v1; ++v)
    for (int u = u0; u <= u1; ++u) {
      const int i = v * w + u;
      if (!cloud.valid(u, v)) continue;
      ++valid;
      if (classes.TrunkLike(normals, static_cast<size_t>(i)) &&
          ground.Height(cloud.points_in_camera[i].cast<double>()) > p.min_height_m)
        candidates.emplace_back(cloud.points_in_camera[i].z(), i);
    }
  out.centre_valid_fraction = static_cast<double>(valid) / ((u1 - u0 + 1) * (v1 - v0 + 1));
  if (candidates.empty()) {
    // No depth in the middle of the view. If that empty region reaches the image border on
    // the ground side, something too close for the sensor blocks the view all the way down:
    // sky or open space ends at the horizon, above the ground that is in view.
    if (out.centre_valid_fraction < 0.3 &&
        EmptyRegionReachesGroundSide(cloud, gravity_down, u0, v0, u1, v1))
      out.status = MeasureStatus::kTooClose;
    return out;
  }
  GrowStemsParams gp;
  gp.max_regions = 1;
  gp.max_attempts = p.max_seed_attempts;
  GrowStemsResult grown = GrowStems(
      SceneOf(cloud, normals, classes, gravity_down, ground, p), p, std::move(candidates), gp);
  if (!grown.stems.empty()) {
    const double valid_fraction = out.centre_valid_fraction;
    out = std::move(grown.stems.front());
    out.centre_valid_fraction = valid_fraction;
  }
  out.attempts = grown.attempts;
  return out;
}

std::vector<TrunkSegmentation> SegmentAllTrunks(const OrganisedCloud& cloud,
                                                const NormalImage& normals,
                                                const NormalClasses& classes,
                                                const Eigen::Vector3d& gravity_down,
                                                const Plane& ground,
                                                const SegmentationParams& p,
                                                int max_trunks) {
  p.Check();
  CheckClassesFit(normals, classes, "SegmentAllTrunks");
  if (max_trunks < 1) throw std::invalid_argument("SegmentAllTrunks: max_trunks must be >= 1");
  const int w = cloud.width_px, h = cloud.height_px;
  // Seeds over the whole image, on a grid a few pixels apart: every stem is many pixels wide.
  const int step = std::max(1, std::min(w, h) / 120);
  std::vector<std::pair<float, int>> candidates;
  for (int v = 0; v < h; v += step)
    for (int u = 0; u < w; u += step) {
      const int i = v * w + u;
      if (cloud.valid(u, v) && classes.TrunkLike(normals, static_cast<size_t>(i)) &&
          ground.Height(cloud.points_in_camera[i].cast<double>()) > p.min_height_m)
        candidates.emplace_back(cloud.points_in_camera[i].z(), i);
    }
  GrowStemsParams gp;
  gp.max_regions = max_trunks;
  gp.max_attempts = std::max(p.max_seed_attempts, kSeedsPerStem * max_trunks);
  gp.split_forks = true;
  gp.mean_columns = true;
  GrowStemsResult grown = GrowStems(
      SceneOf(cloud, normals, classes, gravity_down, ground, p), p, std::move(candidates), gp);
  // Left to right in the image.
  std::vector<std::pair<double, size_t>> order;
  for (size_t k = 0; k < grown.stems.size(); ++k) order.emplace_back(grown.mean_u_px[k], k);
  std::sort(order.begin(), order.end());
  std::vector<TrunkSegmentation> out;
  for (const auto& [u, k] : order) {
    grown.stems[k].attempts = grown.attempts;
    out.push_back(std::move(grown.stems[k]));
  }
  return out;
}

}  // namespace forsense3d
