#include "forsense3d/synth/splat.hpp"

// PCL instantiated here from its headers: only libpcl_common is needed at run time (see
// measure/src/ground_plane.cpp).
#define PCL_NO_PRECOMPILE
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace forsense3d::synth {

void SplatParams::Check() const {
  if (neighbours < 3) throw std::invalid_argument("SplatParams: neighbours must be >= 3");
  if (!(radius_factor > 0.0)) throw std::invalid_argument("SplatParams: radius_factor must be > 0");
  if (!(max_radius_m > 0.0)) throw std::invalid_argument("SplatParams: max_radius_m must be > 0");
  if (!(max_radius_relative >= 1.0))
    throw std::invalid_argument("SplatParams: max_radius_relative must be >= 1");
  if (curved && !(max_offset_factor > 0.0))
    throw std::invalid_argument("SplatParams: max_offset_factor must be > 0");
  if (curved && patch_neighbours < 6)
    throw std::invalid_argument("SplatParams: patch_neighbours must be >= 6");
  if (!(max_curvature_factor >= 0.0))
    throw std::invalid_argument("SplatParams: max_curvature_factor must be >= 0");
}

namespace {

/// Each point's nearest neighbours (the point itself first), `row` per point.
struct NeighbourTable {
  size_t row = 0;
  std::vector<int> idx;
  std::vector<float> d2;
  std::vector<int> found;
};

/// The splat's tangent frame from its k nearest neighbours' covariance (the normal along the
/// smallest eigenvector, the first tangent along the largest), and the mean distance to them.
void TangentFrame(const std::vector<Eigen::Vector3d>& pts,
                  size_t i,
                  const std::vector<int>& idx,
                  const float* d2,
                  SplatCloud* out,
                  double* spacing) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double dist = 0.0;
  int n = 0;
  for (size_t j = 0; j < idx.size(); ++j) {
    mean += pts[static_cast<size_t>(idx[j])];
    if (idx[j] != static_cast<int>(i)) {
      dist += std::sqrt(static_cast<double>(d2[j]));
      ++n;
    }
  }
  mean /= static_cast<double>(idx.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int j : idx) {
    const Eigen::Vector3d d = pts[static_cast<size_t>(j)] - mean;
    cov += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  out->normals[i] = eig.eigenvectors().col(0).normalized();
  out->tangents[i] = eig.eigenvectors().col(2).normalized();
  *spacing = dist / std::max(n, 1);
}

/// One nearest-neighbour search per point serves the normal and spacing (the first k + 1, the
/// point itself included), the patch fit and the outside vote (the first kp + 1).
NeighbourTable FramesAndNeighbours(const std::vector<Eigen::Vector3d>& pts,
                                   const pcl::PointCloud<pcl::PointXYZ>& cloud,
                                   const pcl::KdTreeFLANN<pcl::PointXYZ>& tree,
                                   int k,
                                   int kp,
                                   SplatCloud* out,
                                   std::vector<double>* spacing) {
  NeighbourTable nb;
  nb.row = static_cast<size_t>(std::max(k, kp)) + 1;
  nb.idx.assign(pts.size() * nb.row, -1);
  nb.d2.assign(pts.size() * nb.row, 0.0f);
  nb.found.assign(pts.size(), 0);
  const size_t row = nb.row;
#pragma omp parallel for schedule(dynamic, 256)
  for (long i = 0; i < static_cast<long>(pts.size()); ++i) {
    std::vector<int> found_idx(row);
    std::vector<float> found_d2(row);
    const int found = tree.nearestKSearch(
        cloud[static_cast<size_t>(i)], static_cast<int>(row), found_idx, found_d2);
    const size_t base = static_cast<size_t>(i) * row;
    for (int j = 0; j < found; ++j) {
      nb.idx[base + static_cast<size_t>(j)] = found_idx[static_cast<size_t>(j)];
      nb.d2[base + static_cast<size_t>(j)] = found_d2[static_cast<size_t>(j)];
    }
    nb.found[static_cast<size_t>(i)] = found;
    const std::vector<int> idx(found_idx.begin(), found_idx.begin() + std::min(found, k + 1));
    TangentFrame(pts,
                 static_cast<size_t>(i),
                 idx,
                 found_d2.data(),
                 out,
                 &(*spacing)[static_cast<size_t>(i)]);
  }
  return nb;
}

/// Whether the point is a stray: further off its neighbours' surface (fitted without it) than
/// max_offset_factor x r, and than 4 of that fit's residual RMS (a noisy scan is not made of
/// strays) - a mixed return, a leaf.
bool IsStray(const Eigen::MatrixXd& a,
             const Eigen::VectorXd& b,
             int self_row,
             double r,
             const SplatParams& p) {
  const int found = static_cast<int>(a.rows());
  Eigen::MatrixXd a2(found - 1, 6);
  Eigen::VectorXd b2(found - 1);
  for (int j = 0, kept = 0; j < found; ++j)
    if (j != self_row) {
      a2.row(kept) = a.row(j);
      b2(kept++) = b(j);
    }
  const Eigen::VectorXd x2 = a2.colPivHouseholderQr().solve(b2);
  const double rms2 = std::sqrt((a2 * x2 - b2).squaredNorm() / std::max(1, found - 7)) + 1e-5;
  return x2.allFinite() && std::abs(x2(5)) > std::max(p.max_offset_factor * r, 4.0 * rms2);
}

/// The patch: the height field w = f + g . q + 1/2 q^T H q over the tangent plane (q = (u, v)
/// along e1, e2, w along the normal), fitted by least squares to the point and its
/// patch_neighbours nearest neighbours (a moving least squares surface); the splat's centre
/// moves onto it (by f) and its principal curvatures are kept within +/- max_curvature_factor
/// / r. Returns which side is outside where its curvature says it clearly (+1, -1), else 0.
int8_t FitPatch(const std::vector<Eigen::Vector3d>& pts,
                size_t i,
                const NeighbourTable& nb,
                int kp,
                double r,
                const SplatParams& p,
                SplatCloud* out) {
  const int* pidx = nb.idx.data() + i * nb.row;
  const float* pd2 = nb.d2.data() + i * nb.row;
  const int found = std::min(nb.found[i], kp + 1);
  if (found < 7) return 0;
  const Eigen::Vector3d nrm = out->normals[i], e1 = out->tangents[i], e2 = nrm.cross(e1);
  Eigen::MatrixXd a(found, 6);
  Eigen::VectorXd b(found);
  int self_row = -1;
  for (int j = 0; j < found; ++j) {
    const size_t n = static_cast<size_t>(pidx[j]);
    if (n == i) self_row = j;
    const Eigen::Vector3d d = pts[n] - pts[i];
    const double u = d.dot(e1), v = d.dot(e2);
    a.row(j) << 0.5 * u * u, u * v, 0.5 * v * v, u, v, 1.0;
    b(j) = d.dot(nrm);
  }
  const Eigen::VectorXd x = a.colPivHouseholderQr().solve(b);
  if (!x.allFinite()) return 0;
  Eigen::Matrix2d hm;
  hm << x(0), x(1), x(1), x(2);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> he(hm);
  const double kmax = p.max_curvature_factor / r;
  const Eigen::Vector2d k2 = he.eigenvalues().cwiseMax(-kmax).cwiseMin(kmax);
  hm = he.eigenvectors() * k2.asDiagonal() * he.eigenvectors().transpose();
  // The fitted surface's slope at the point (each component within +/-1), and its offset from
  // the point, kept within r.
  const Eigen::Vector2d g = Eigen::Vector2d(x(3), x(4)).cwiseMax(-1.0).cwiseMin(1.0);
  out->patches[i] << hm(0, 0), hm(0, 1), hm(1, 1), g(0), g(1);
  out->centres_m[i] += std::clamp(x(5), -r, r) * nrm;
  // Which side is outside: a surface bends away from its outside (w = -u^2 / 2R on a cylinder
  // with w outwards), so the sign of the strongest curvature says it where that bending stands
  // clear of the fit's noise (over 3 residual RMS at the neighbourhood's edge).
  const double k_strong = std::abs(he.eigenvalues()(0)) > std::abs(he.eigenvalues()(1))
                              ? he.eigenvalues()(0)
                              : he.eigenvalues()(1);
  const double rms = std::sqrt((a * x - b).squaredNorm() / std::max(1, found - 6)) + 1e-5;
  if (self_row >= 0 && found >= 8 && IsStray(a, b, self_row, r, p)) out->radii_m[i] = 0.0;
  const double reach2 = static_cast<double>(pd2[found - 1]);
  if (0.5 * std::abs(k_strong) * reach2 > 3.0 * rms) return k_strong < 0.0 ? 1 : -1;
  return 0;
}

/// Each point takes the side its neighbours' clear curvatures agree on (a clear majority, at
/// least 3 votes); where they do not, the patch stays two-sided.
void VoteOutside(const NeighbourTable& nb,
                 const std::vector<int8_t>& convex_side,
                 int kp,
                 SplatCloud* out) {
  const size_t n_pts = out->normals.size();
  out->outside.assign(n_pts, 0);
  for (size_t i = 0; i < n_pts; ++i) {
    int tally = 0, voters = 0;
    const int n = std::min(nb.found[i], kp + 1);
    for (int j = 0; j < n; ++j) {
      const int other = nb.idx[i * nb.row + static_cast<size_t>(j)];
      if (convex_side[static_cast<size_t>(other)] == 0) continue;
      const double c = out->normals[i].dot(out->normals[static_cast<size_t>(other)]);
      if (std::abs(c) < 0.5) continue;
      tally += c > 0.0 ? convex_side[static_cast<size_t>(other)]
                       : -convex_side[static_cast<size_t>(other)];
      ++voters;
    }
    if (std::abs(tally) >= 3 && 2 * std::abs(tally) > voters)
      out->outside[i] = static_cast<int8_t>(tally > 0 ? 1 : -1);
  }
}

}  // namespace

SplatCloud MakeSplats(const std::vector<Eigen::Vector3d>& pts, const SplatParams& p) {
  p.Check();
  const int k = p.neighbours;
  if (static_cast<int>(pts.size()) <= k)
    throw std::invalid_argument("MakeSplats: needs more points than neighbours");
  // Coordinates relative to the centroid, so that float precision suffices in the KD-tree.
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& q : pts) origin += q;
  origin /= static_cast<double>(pts.size());
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->reserve(pts.size());
  for (const Eigen::Vector3d& q : pts) {
    const Eigen::Vector3d r = q - origin;
    cloud->push_back(pcl::PointXYZ(
        static_cast<float>(r.x()), static_cast<float>(r.y()), static_cast<float>(r.z())));
  }
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(cloud);
  SplatCloud out;
  out.centres_m = pts;
  out.normals.resize(pts.size());
  out.radii_m.resize(pts.size());
  out.tangents.resize(pts.size());
  out.patches.assign(pts.size(), SplatCloud::Patch::Zero());
  out.outside.assign(pts.size(), 0);
  std::vector<double> spacing(pts.size());
  const int kp = p.curved ? std::max(p.patch_neighbours, 6) : 0;
  const NeighbourTable nb = FramesAndNeighbours(pts, *cloud, tree, k, kp, &out, &spacing);
  {
    std::vector<double> sorted = spacing;
    std::nth_element(
        sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
    out.median_spacing_m = sorted[sorted.size() / 2];
  }
  // The cap: max_radius_m, or max_radius_relative typical radii where the scan is sparser.
  const double cap =
      std::max(p.max_radius_m, p.max_radius_relative * p.radius_factor * out.median_spacing_m);
  out.max_radius_m = cap;
  std::vector<int8_t> convex_side(pts.size(), 0);
#pragma omp parallel for schedule(dynamic, 256)
  for (long i = 0; i < static_cast<long>(pts.size()); ++i) {
    // Points duplicated k times over (quantised scans) have spacing 0: they get 0.5 mm.
    const double r = std::clamp(p.radius_factor * spacing[static_cast<size_t>(i)], 0.0005, cap);
    out.radii_m[static_cast<size_t>(i)] = r;
    if (p.curved)
      convex_side[static_cast<size_t>(i)] =
          FitPatch(pts, static_cast<size_t>(i), nb, kp, r, p, &out);
  }
  if (p.curved && p.cull_back_faces) VoteOutside(nb, convex_side, kp, &out);
  return out;
}

namespace {

/// A splat's patch in the camera frame: its point, normal, tangents, curvature and slope, its
/// radius, and the ball of radius rb about its point that holds it.
struct CameraPatch {
  Eigen::Vector3d c, n, e1, e2;
  Eigen::Matrix2d hm;
  Eigen::Vector2d g;
  double r = 0.0, rb = 0.0;
  int facing = 0;  ///< which side is outside (SplatCloud::outside), 0 for both
  // The ray t d against the patch: in the splat's frame q(t) = t a - b, w(t) = t dw - cw.
  Eigen::Vector2d bq;
  double gamma = 0.0;
};

/// Splat i's patch, its point `c` already in the camera frame.
CameraPatch PatchOf(const SplatCloud& s,
                    size_t i,
                    const Eigen::Matrix3d& camera_from_world,
                    const Eigen::Vector3d& c) {
  CameraPatch pt;
  pt.c = c;
  pt.r = s.radii_m[i];
  pt.n = camera_from_world * s.normals[i];
  pt.e1 = camera_from_world * s.tangents[i];
  pt.e2 = camera_from_world * s.normals[i].cross(s.tangents[i]);
  const SplatCloud::Patch& pa = s.patches[i];
  pt.facing = s.outside.empty() ? 0 : s.outside[i];
  pt.hm << pa(0), pa(1), pa(1), pa(2);
  pt.g = Eigen::Vector2d(pa(3), pa(4));
  // The patch lies within a ball of radius rb about its point: |w| <= |H| r^2 / 2 + |g| r.
  const double r = pt.r;
  const double wmax =
      0.5 * std::max(std::abs(pa(0)) + std::abs(pa(1)), std::abs(pa(1)) + std::abs(pa(2))) * r * r +
      pt.g.lpNorm<1>() * r;
  pt.rb = std::sqrt(r * r + wmax * wmax);
  pt.bq = Eigen::Vector2d(pt.e1.dot(pt.c), pt.e2.dot(pt.c));
  const double cw = pt.n.dot(pt.c);
  pt.gamma = 0.5 * pt.bq.dot(pt.hm * pt.bq) - pt.g.dot(pt.bq) + cw;
  return pt;
}

/// The pixels the patch can cover: the projection of the box [c - rb, c + rb] (exact bounds
/// off the optical axis too); false where none.
bool PixelBox(const CameraPatch& pt, const Intrinsics& k, int* u0, int* u1, int* v0, int* v1) {
  const Eigen::Vector3d& c = pt.c;
  const double rb = pt.rb;
  const double zn = c.z() - rb, zf = c.z() + rb;
  const double ulo = std::min((c.x() - rb) / zn, (c.x() - rb) / zf);
  const double uhi = std::max((c.x() + rb) / zn, (c.x() + rb) / zf);
  const double vlo = std::min((c.y() - rb) / zn, (c.y() - rb) / zf);
  const double vhi = std::max((c.y() + rb) / zn, (c.y() + rb) / zf);
  *u0 = std::max(0, static_cast<int>(std::floor(k.fx_px * ulo + k.cx_px)));
  *u1 = std::min(k.width_px - 1, static_cast<int>(std::ceil(k.fx_px * uhi + k.cx_px)));
  *v0 = std::max(0, static_cast<int>(std::floor(k.fy_px * vlo + k.cy_px)));
  *v1 = std::min(k.height_px - 1, static_cast<int>(std::ceil(k.fy_px * vhi + k.cy_px)));
  return *u0 <= *u1 && *v0 <= *v1;
}

/// The depth t at which the ray t d (d.z = 1) meets the patch, 1/2 q^T H q + g . q - w = 0 as
/// alpha t^2 + beta t + gamma = 0 (stable roots; the nearer one in front of the camera and on
/// the patch wins); NaN where it misses.
double RayOnPatch(const CameraPatch& pt, const Eigen::Vector3d& d, const Eigen::Vector2d& aq) {
  const double nd = pt.n.dot(d);
  const double alpha = 0.5 * aq.dot(pt.hm * aq);
  const double beta = -aq.dot(pt.hm * pt.bq) + pt.g.dot(aq) - nd;
  const double gamma = pt.gamma;
  if (std::abs(alpha) < 1e-12) {
    if (std::abs(beta) < 1e-12) return NAN;
    return -gamma / beta;
  }
  const double disc = beta * beta - 4.0 * alpha * gamma;
  if (disc < 0.0) return NAN;
  const double sq = std::sqrt(disc);
  const double qq = -0.5 * (beta + std::copysign(sq, beta));
  double t1 = qq / alpha, t2 = std::abs(qq) > 1e-300 ? gamma / qq : t1;
  if (t1 > t2) std::swap(t1, t2);
  for (double tc : {t1, t2}) {
    if (!(tc > 0.0)) continue;
    const Eigen::Vector2d qc = tc * aq - pt.bq;
    if (qc.squaredNorm() <= pt.r * pt.r) return tc;
  }
  return NAN;
}

/// The splatting buffers: the nearest disc per pixel, the depth tolerance behind it, and the
/// blended depths.
struct SplatBuffers {
  std::vector<float> zbuf, tol;
  std::vector<double> sum_w, sum_wz;
  explicit SplatBuffers(size_t npx)
      : zbuf(npx, std::numeric_limits<float>::infinity()),
        tol(npx, 0.0f),
        sum_w(npx, 0.0),
        sum_wz(npx, 0.0) {}
};

/// One pass of splat i over its pixels: pass 0 keeps the nearest depth per pixel (and how far
/// behind it a disc of the same surface may lie), pass 1 blends the depths within it.
void SplatOnce(const CameraPatch& pt, const Intrinsics& k, int pass, SplatBuffers* b) {
  int u0, u1, v0, v1;
  if (!PixelBox(pt, k, &u0, &u1, &v0, &v1)) return;
  const double r = pt.r;
  for (int v = v0; v <= v1; ++v)
    for (int u = u0; u <= u1; ++u) {
      const Eigen::Vector3d d = PixelRay(k, u, v);
      const Eigen::Vector2d aq(pt.e1.dot(d), pt.e2.dot(d));
      const double t = RayOnPatch(pt, d, aq);
      if (!(t > 0.0)) continue;
      const double nd = pt.n.dot(d);
      // The inside of a surface (seen through a gap in the scan) is not drawn.
      if (pt.facing != 0 && pt.facing * nd > 0.1 * d.norm()) continue;
      const Eigen::Vector2d qh = t * aq - pt.bq;
      const double q = qh.squaredNorm() / (r * r);
      if (q > 1.0) continue;
      const size_t px = static_cast<size_t>(v) * k.width_px + u;
      if (pass == 0) {
        if (t < b->zbuf[px]) {
          b->zbuf[px] = static_cast<float>(t);
          // Neighbouring discs of one surface differ in depth by about their spacing times
          // the tangent of the incidence angle: at grazing incidence (ground) by more.
          const double cos_i = std::abs(nd) / d.norm();
          const double tan_i =
              std::sqrt(std::max(0.0, 1.0 - cos_i * cos_i)) / std::max(cos_i, 1e-3);
          b->tol[px] = static_cast<float>(std::max(std::clamp(r * tan_i, 0.5 * r, 3.0 * r), 0.005));
        }
      } else if (t <= b->zbuf[px] + b->tol[px]) {
        const double wgt = 1.0 - q + 1e-6;
        b->sum_w[px] += wgt;
        b->sum_wz[px] += wgt * t;
      }
    }
}

}  // namespace

RenderedFrame RenderSplats(const SplatCloud& s,
                           const CameraPose& pose,
                           const Intrinsics& k,
                           double max_depth_m,
                           double ground_height_m) {
  k.Check();
  const size_t n_splats = s.centres_m.size();
  if (s.normals.size() != n_splats || s.tangents.size() != n_splats ||
      s.radii_m.size() != n_splats || s.patches.size() != n_splats ||
      (!s.outside.empty() && s.outside.size() != n_splats))
    throw std::invalid_argument("RenderSplats: the splat cloud's arrays differ in size");
  const int w = k.width_px, h = k.height_px;
  RenderedFrame out;
  out.depth = DepthImage(w, h);
  out.kind.assign(static_cast<size_t>(w) * h, static_cast<uint8_t>(HitKind::kNone));
  out.tree_id.assign(static_cast<size_t>(w) * h, -1);
  const Eigen::Matrix3d camera_from_world = pose.world_from_camera.transpose();
  // Two passes (surface splatting): the nearest disc per pixel fixes the visible surface; then
  // the depths of all discs within a small tolerance behind it are blended with weights that
  // fall to zero at each disc's rim, so that overlapping flat discs give a smooth surface
  // instead of scales.
  const size_t npx = static_cast<size_t>(w) * h;
  SplatBuffers b(npx);
  for (int pass = 0; pass < 2; ++pass)
    for (size_t i = 0; i < s.centres_m.size(); ++i) {
      const double r = s.radii_m[i];
      if (!(r > 0.0)) continue;  // a stray (MakeSplats)
      const Eigen::Vector3d c = camera_from_world * (s.centres_m[i] - pose.position_m);
      if (c.z() > max_depth_m + r) continue;
      const CameraPatch pt = PatchOf(s, i, camera_from_world, c);
      if (!(pt.c.z() - pt.rb > 0.01)) continue;
      SplatOnce(pt, k, pass, &b);
    }
  std::vector<float>& zbuf = b.zbuf;
  for (size_t px = 0; px < npx; ++px)
    if (b.sum_w[px] > 0.0) zbuf[px] = static_cast<float>(b.sum_wz[px] / b.sum_w[px]);
  const bool ground = std::isfinite(ground_height_m);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const size_t i = static_cast<size_t>(v) * w + u;
      float z = zbuf[i];
      uint8_t kind = std::isfinite(z) ? static_cast<uint8_t>(HitKind::kStem)
                                      : static_cast<uint8_t>(HitKind::kNone);
      if (ground) {
        const Eigen::Vector3d dw = pose.world_from_camera * PixelRay(k, u, v);
        if (dw.z() < -1e-9) {
          const double t = (ground_height_m - pose.position_m.z()) / dw.z();
          if (t > 0.0 && t < max_depth_m && t < z) {
            z = static_cast<float>(t);
            kind = static_cast<uint8_t>(HitKind::kGround);
          }
        }
      }
      if (std::isfinite(z) && z <= max_depth_m) {
        out.depth.depth_m[i] = z;
        out.kind[i] = kind;
        if (kind == static_cast<uint8_t>(HitKind::kStem)) out.tree_id[i] = 1;
      }
    }
  return out;
}

}  // namespace forsense3d::synth
