#include "forsense3d/synth/splat.hpp"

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
  std::vector<double> spacing(pts.size());
  std::vector<int8_t> convex_side(pts.size(), 0);
  const bool vote = p.curved && p.cull_back_faces;
  // One nearest-neighbour search per point serves the normal and spacing (the first k + 1,
  // the point itself included), the patch fit and the outside vote (the first kp + 1).
  const int kp = p.curved ? std::max(p.patch_neighbours, 6) : 0;
  const size_t row = static_cast<size_t>(std::max(k, kp) + 1);
  std::vector<int> nb_idx(pts.size() * row, -1);
  std::vector<float> nb_d2(pts.size() * row, 0.0f);
  std::vector<int> nb_found(pts.size(), 0);
  out.outside.assign(pts.size(), 0);
#pragma omp parallel for schedule(dynamic, 256)
  for (long i = 0; i < static_cast<long>(pts.size()); ++i) {
    std::vector<int> found_idx(row);
    std::vector<float> found_d2(row);
    const int found = tree.nearestKSearch(
        (*cloud)[static_cast<size_t>(i)], static_cast<int>(row), found_idx, found_d2);
    const size_t base = static_cast<size_t>(i) * row;
    for (int j = 0; j < found; ++j) {
      nb_idx[base + static_cast<size_t>(j)] = found_idx[static_cast<size_t>(j)];
      nb_d2[base + static_cast<size_t>(j)] = found_d2[static_cast<size_t>(j)];
    }
    nb_found[static_cast<size_t>(i)] = found;
    const std::vector<int> idx(found_idx.begin(), found_idx.begin() + std::min(found, k + 1));
    const float* d2 = found_d2.data();
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    double dist = 0.0;
    int n = 0;
    for (size_t j = 0; j < idx.size(); ++j) {
      mean += pts[static_cast<size_t>(idx[j])];
      if (idx[j] != i) {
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
    const Eigen::Vector3d nrm = eig.eigenvectors().col(0).normalized();
    const Eigen::Vector3d e1 = eig.eigenvectors().col(2).normalized();
    out.normals[static_cast<size_t>(i)] = nrm;
    out.tangents[static_cast<size_t>(i)] = e1;
    spacing[static_cast<size_t>(i)] = dist / std::max(n, 1);
  }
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
#pragma omp parallel for schedule(dynamic, 256)
  for (long i = 0; i < static_cast<long>(pts.size()); ++i) {
    const Eigen::Vector3d nrm = out.normals[static_cast<size_t>(i)];
    const Eigen::Vector3d e1 = out.tangents[static_cast<size_t>(i)];
    const Eigen::Vector3d e2 = nrm.cross(e1);
    // Points duplicated k times over (quantised scans) have spacing 0: they get 0.5 mm.
    const double r = std::clamp(p.radius_factor * spacing[static_cast<size_t>(i)], 0.0005, cap);
    out.radii_m[static_cast<size_t>(i)] = r;
    // The patch: the height field w = f + g . q + 1/2 q^T H q over the tangent plane (q = (u, v)
    // along e1, e2, w along the normal), fitted by least squares to the point and its
    // patch_neighbours nearest neighbours (a moving least squares surface); the splat's centre
    // moves onto it (by f) and its principal curvatures are kept within
    // +/- max_curvature_factor / r.
    if (p.curved) {
      const size_t base = static_cast<size_t>(i) * row;
      const int* pidx = nb_idx.data() + base;
      const float* pd2 = nb_d2.data() + base;
      const int found = std::min(nb_found[static_cast<size_t>(i)], kp + 1);
      if (found >= 7) {
        Eigen::MatrixXd a(found, 6);
        Eigen::VectorXd b(found);
        int self_row = -1;
        for (int j = 0; j < found; ++j) {
          const size_t nb = static_cast<size_t>(pidx[j]);
          if (nb == static_cast<size_t>(i)) self_row = j;
          const Eigen::Vector3d d = pts[nb] - pts[static_cast<size_t>(i)];
          const double u = d.dot(e1), v = d.dot(e2);
          a.row(j) << 0.5 * u * u, u * v, 0.5 * v * v, u, v, 1.0;
          b(j) = d.dot(nrm);
        }
        const Eigen::VectorXd x = a.colPivHouseholderQr().solve(b);
        if (x.allFinite()) {
          Eigen::Matrix2d hm;
          hm << x(0), x(1), x(1), x(2);
          const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> he(hm);
          const double kmax = p.max_curvature_factor / r;
          const Eigen::Vector2d k2 = he.eigenvalues().cwiseMax(-kmax).cwiseMin(kmax);
          hm = he.eigenvectors() * k2.asDiagonal() * he.eigenvectors().transpose();
          // The fitted surface's slope at the point (each component within +/-1), and its
          // offset from the point, kept within r.
          const Eigen::Vector2d g = Eigen::Vector2d(x(3), x(4)).cwiseMax(-1.0).cwiseMin(1.0);
          out.patches[static_cast<size_t>(i)] << hm(0, 0), hm(0, 1), hm(1, 1), g(0), g(1);
          out.centres_m[static_cast<size_t>(i)] += std::clamp(x(5), -r, r) * nrm;
          // Which side is outside: a surface bends away from its outside (w = -u^2 / 2R on a
          // cylinder with w outwards), so the sign of the strongest curvature says it where
          // that bending stands clear of the fit's noise (over 3 residual RMS at the
          // neighbourhood's edge).
          const double k_strong = std::abs(he.eigenvalues()(0)) > std::abs(he.eigenvalues()(1))
                                      ? he.eigenvalues()(0)
                                      : he.eigenvalues()(1);
          const double rms = std::sqrt((a * x - b).squaredNorm() / std::max(1, found - 6)) + 1e-5;
          // A point further off its neighbours' surface (fitted without it) than
          // max_offset_factor x r, and than 4 of that fit's residual RMS (a noisy scan is not
          // made of strays), is a stray (a mixed return, a leaf): it is not drawn.
          if (self_row >= 0 && found >= 8) {
            Eigen::MatrixXd a2(found - 1, 6);
            Eigen::VectorXd b2(found - 1);
            for (int j = 0, kept = 0; j < found; ++j)
              if (j != self_row) {
                a2.row(kept) = a.row(j);
                b2(kept++) = b(j);
              }
            const Eigen::VectorXd x2 = a2.colPivHouseholderQr().solve(b2);
            const double rms2 =
                std::sqrt((a2 * x2 - b2).squaredNorm() / std::max(1, found - 7)) + 1e-5;
            if (x2.allFinite() && std::abs(x2(5)) > std::max(p.max_offset_factor * r, 4.0 * rms2))
              out.radii_m[static_cast<size_t>(i)] = 0.0;
          }
          const double reach2 = static_cast<double>(pd2[found - 1]);
          if (0.5 * std::abs(k_strong) * reach2 > 3.0 * rms)
            convex_side[static_cast<size_t>(i)] = k_strong < 0.0 ? 1 : -1;
        }
      }
    }
  }
  if (vote) {
    // Each point takes the side its neighbours' clear curvatures agree on (a clear majority,
    // at least 3 votes); where they do not, the patch stays two-sided.
    out.outside.assign(pts.size(), 0);
    for (size_t i = 0; i < pts.size(); ++i) {
      int tally = 0, voters = 0;
      const int n = std::min(nb_found[i], kp + 1);
      for (int j = 0; j < n; ++j) {
        const int nb = nb_idx[i * row + static_cast<size_t>(j)];
        if (convex_side[static_cast<size_t>(nb)] == 0) continue;
        const double c = out.normals[i].dot(out.normals[static_cast<size_t>(nb)]);
        if (std::abs(c) < 0.5) continue;
        tally +=
            c > 0.0 ? convex_side[static_cast<size_t>(nb)] : -convex_side[static_cast<size_t>(nb)];
        ++voters;
      }
      if (std::abs(tally) >= 3 && 2 * std::abs(tally) > voters)
        out.outside[i] = static_cast<int8_t>(tally > 0 ? 1 : -1);
    }
  }
  return out;
}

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
  std::vector<float> zbuf(npx, std::numeric_limits<float>::infinity());
  std::vector<float> tol(npx, 0.0f);
  std::vector<double> sum_w(npx, 0.0), sum_wz(npx, 0.0);
  for (int pass = 0; pass < 2; ++pass)
    for (size_t i = 0; i < s.centres_m.size(); ++i) {
      const Eigen::Vector3d c = camera_from_world * (s.centres_m[i] - pose.position_m);
      const double r = s.radii_m[i];
      if (!(r > 0.0)) continue;  // a stray (MakeSplats)
      if (c.z() > max_depth_m + r) continue;
      const Eigen::Vector3d n = camera_from_world * s.normals[i];
      const Eigen::Vector3d e1 = camera_from_world * s.tangents[i];
      const Eigen::Vector3d e2 = camera_from_world * s.normals[i].cross(s.tangents[i]);
      const SplatCloud::Patch& pa = s.patches[i];
      const int facing = s.outside.empty() ? 0 : s.outside[i];
      Eigen::Matrix2d hm;
      hm << pa(0), pa(1), pa(1), pa(2);
      const Eigen::Vector2d g(pa(3), pa(4));
      // The patch lies within a ball of radius rb about its point: |w| <= |H| r^2 / 2 + |g| r.
      const double wmax =
          0.5 * std::max(std::abs(pa(0)) + std::abs(pa(1)), std::abs(pa(1)) + std::abs(pa(2))) * r *
              r +
          g.lpNorm<1>() * r;
      const double rb = std::sqrt(r * r + wmax * wmax);
      if (!(c.z() - rb > 0.01)) continue;
      // Pixels the patch can cover: the projection of the box [c - rb, c + rb] (exact bounds
      // off the optical axis too).
      const double zn = c.z() - rb, zf = c.z() + rb;
      const double ulo = std::min((c.x() - rb) / zn, (c.x() - rb) / zf);
      const double uhi = std::max((c.x() + rb) / zn, (c.x() + rb) / zf);
      const double vlo = std::min((c.y() - rb) / zn, (c.y() - rb) / zf);
      const double vhi = std::max((c.y() + rb) / zn, (c.y() + rb) / zf);
      const int u0 = std::max(0, static_cast<int>(std::floor(k.fx_px * ulo + k.cx_px)));
      const int u1 = std::min(w - 1, static_cast<int>(std::ceil(k.fx_px * uhi + k.cx_px)));
      const int v0 = std::max(0, static_cast<int>(std::floor(k.fy_px * vlo + k.cy_px)));
      const int v1 = std::min(h - 1, static_cast<int>(std::ceil(k.fy_px * vhi + k.cy_px)));
      if (u0 > u1 || v0 > v1) continue;
      // Ray t d (d.z = 1, so t is the z-depth) against the patch: in the splat's frame
      // q(t) = t a - b, w(t) = t dw - cw, and 1/2 q^T H q + g . q - w = 0 is
      // alpha t^2 + beta t + gamma = 0.
      const Eigen::Vector2d bq(e1.dot(c), e2.dot(c));
      const double cw = n.dot(c);
      const double gamma = 0.5 * bq.dot(hm * bq) - g.dot(bq) + cw;
      for (int v = v0; v <= v1; ++v)
        for (int u = u0; u <= u1; ++u) {
          const Eigen::Vector3d d = PixelRay(k, u, v);
          const Eigen::Vector2d aq(e1.dot(d), e2.dot(d));
          const double nd = n.dot(d);
          const double alpha = 0.5 * aq.dot(hm * aq);
          const double beta = -aq.dot(hm * bq) + g.dot(aq) - nd;
          double t = NAN;
          if (std::abs(alpha) < 1e-12) {
            if (std::abs(beta) < 1e-12) continue;
            t = -gamma / beta;
          } else {
            const double disc = beta * beta - 4.0 * alpha * gamma;
            if (disc < 0.0) continue;
            // Stable roots; the nearer one in front of the camera and on the patch wins.
            const double sq = std::sqrt(disc);
            const double qq = -0.5 * (beta + std::copysign(sq, beta));
            double t1 = qq / alpha, t2 = std::abs(qq) > 1e-300 ? gamma / qq : t1;
            if (t1 > t2) std::swap(t1, t2);
            t = NAN;
            for (double tc : {t1, t2}) {
              if (!(tc > 0.0)) continue;
              const Eigen::Vector2d qc = tc * aq - bq;
              if (qc.squaredNorm() <= r * r) {
                t = tc;
                break;
              }
            }
          }
          if (!(t > 0.0)) continue;
          // The inside of a surface (seen through a gap in the scan) is not drawn.
          if (facing != 0 && facing * nd > 0.1 * d.norm()) continue;
          const Eigen::Vector2d qh = t * aq - bq;
          const double q = qh.squaredNorm() / (r * r);
          if (q > 1.0) continue;
          const size_t px = static_cast<size_t>(v) * w + u;
          if (pass == 0) {
            if (t < zbuf[px]) {
              zbuf[px] = static_cast<float>(t);
              // Neighbouring discs of one surface differ in depth by about their spacing times
              // the tangent of the incidence angle: at grazing incidence (ground) by more.
              const double cos_i = std::abs(nd) / d.norm();
              const double tan_i =
                  std::sqrt(std::max(0.0, 1.0 - cos_i * cos_i)) / std::max(cos_i, 1e-3);
              tol[px] =
                  static_cast<float>(std::max(std::clamp(r * tan_i, 0.5 * r, 3.0 * r), 0.005));
            }
          } else if (t <= zbuf[px] + tol[px]) {
            const double wgt = 1.0 - q + 1e-6;
            sum_w[px] += wgt;
            sum_wz[px] += wgt * t;
          }
        }
    }
  for (size_t px = 0; px < npx; ++px)
    if (sum_w[px] > 0.0) zbuf[px] = static_cast<float>(sum_wz[px] / sum_w[px]);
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
