#include "forsense3d/synth/splat.hpp"

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace forsense3d::synth {

void SplatParams::Check() const {
  if (neighbours < 3) throw std::invalid_argument("SplatParams: neighbours must be >= 3");
  if (!(radius_factor > 0.0)) throw std::invalid_argument("SplatParams: radius_factor must be > 0");
  if (!(max_radius_m > 0.0)) throw std::invalid_argument("SplatParams: max_radius_m must be > 0");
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
  std::vector<double> spacing(pts.size());
#pragma omp parallel for schedule(dynamic, 256)
  for (long i = 0; i < static_cast<long>(pts.size()); ++i) {
    std::vector<int> idx(static_cast<size_t>(k + 1));
    std::vector<float> d2(static_cast<size_t>(k + 1));
    tree.nearestKSearch((*cloud)[static_cast<size_t>(i)], k + 1, idx, d2);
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
    out.normals[static_cast<size_t>(i)] = eig.eigenvectors().col(0).normalized();
    spacing[static_cast<size_t>(i)] = n > 0 ? dist / n : p.max_radius_m;
    // Duplicated points (quantised scans) have no spacing: give them a small disc.
    out.radii_m[static_cast<size_t>(i)] = std::clamp(
        p.radius_factor * spacing[static_cast<size_t>(i)], 0.0005, p.max_radius_m);
  }
  std::nth_element(spacing.begin(), spacing.begin() + spacing.size() / 2, spacing.end());
  out.median_spacing_m = spacing[spacing.size() / 2];
  return out;
}

RenderedFrame RenderSplats(const SplatCloud& s,
                           const CameraPose& pose,
                           const Intrinsics& k,
                           double max_depth_m,
                           double ground_height_m) {
  k.Check();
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
      if (!(c.z() - r > 0.01) || c.z() > max_depth_m) continue;
      const Eigen::Vector3d n = camera_from_world * s.normals[i];
      // Pixels the disc can cover: the projection of the box [c - r, c + r] (exact bounds
      // off the optical axis too).
      const double zn = c.z() - r, zf = c.z() + r;
      const double ulo = std::min((c.x() - r) / zn, (c.x() - r) / zf);
      const double uhi = std::max((c.x() + r) / zn, (c.x() + r) / zf);
      const double vlo = std::min((c.y() - r) / zn, (c.y() - r) / zf);
      const double vhi = std::max((c.y() + r) / zn, (c.y() + r) / zf);
      const int u0 = std::max(0, static_cast<int>(std::floor(k.fx_px * ulo + k.cx_px)));
      const int u1 = std::min(w - 1, static_cast<int>(std::ceil(k.fx_px * uhi + k.cx_px)));
      const int v0 = std::max(0, static_cast<int>(std::floor(k.fy_px * vlo + k.cy_px)));
      const int v1 = std::min(h - 1, static_cast<int>(std::ceil(k.fy_px * vhi + k.cy_px)));
      if (u0 > u1 || v0 > v1) continue;
      const double nc = n.dot(c);
      for (int v = v0; v <= v1; ++v)
        for (int u = u0; u <= u1; ++u) {
          const Eigen::Vector3d d = PixelRay(k, u, v);  // z = 1: t is the z-depth
          const double nd = n.dot(d);
          if (std::abs(nd) < 1e-9) continue;
          const double t = nc / nd;
          if (!(t > 0.0)) continue;
          const double q = (t * d - c).squaredNorm() / (r * r);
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
