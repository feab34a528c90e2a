#include "forsense3d/measure/ground_plane.hpp"

// PCL's RANSAC and plane model instantiated here from PCL's headers (PCL_NO_PRECOMPILE), so
// that the library needs only libpcl_common at run time: PCL's precompiled segmentation and
// sample-consensus libraries hold every model for every point type, and resolving their
// 130,000 symbols cost each command about 65 ms at its start.
#define PCL_NO_PRECOMPILE
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/ransac.h>
#include <pcl/sample_consensus/sac_model_plane.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace forsense3d {

void GroundPlaneParams::Check() const {
  if (!(distance_threshold_m > 0.0))
    throw std::invalid_argument("GroundPlaneParams: distance_threshold_m must be > 0");
  if (max_iterations < 1) throw std::invalid_argument("GroundPlaneParams: max_iterations < 1");
  if (max_points < 3) throw std::invalid_argument("GroundPlaneParams: max_points < 3");
  if (max_refine_points < 3)
    throw std::invalid_argument("GroundPlaneParams: max_refine_points < 3");
  if (min_inliers < 3) throw std::invalid_argument("GroundPlaneParams: min_inliers < 3");
  if (!(max_tilt_deg > 0.0 && max_tilt_deg <= 90.0))
    throw std::invalid_argument("GroundPlaneParams: max_tilt_deg must be in (0, 90]");
}

namespace {

struct RansacPlane {
  bool ok = false;
  Plane plane;
  int num_points = 0;
  int num_inliers = 0;
  double rms_m = 0.0;
};

// Least-squares plane (centroid and smallest principal direction) through the points within
// `threshold` of `plane`; returns the inlier count.
int RefinePlane(const std::vector<Eigen::Vector3f>& pts,
                double threshold,
                Plane& plane,
                double* rms) {
  // The sums in locals; the outer products' six distinct entries (p_i p_j is p_j p_i, to the
  // bit), mirrored once at the end.
  double sx = 0.0, sy = 0.0, sz = 0.0, xx = 0.0, xy = 0.0, xz = 0.0, yy = 0.0, yz = 0.0, zz = 0.0;
  int n = 0;
  for (const Eigen::Vector3f& pf : pts) {
    const Eigen::Vector3d p = pf.cast<double>();
    if (!(std::abs(plane.Height(p)) <= threshold)) continue;  // a NaN point too
    const double x = p.x(), y = p.y(), z = p.z();
    sx += x, sy += y, sz += z;
    xx += x * x, xy += x * y, xz += x * z;
    yy += y * y, yz += y * z, zz += z * z;
    ++n;
  }
  if (n < 3) return n;
  const Eigen::Vector3d sum(sx, sy, sz);
  Eigen::Matrix3d outer;
  outer << xx, xy, xz, xy, yy, yz, xz, yz, zz;
  const Eigen::Vector3d c = sum / n;
  const Eigen::Matrix3d cov = outer / n - c * c.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  Eigen::Vector3d normal = es.eigenvectors().col(0);
  if (normal.dot(plane.normal_up) < 0.0) normal = -normal;
  plane.normal_up = normal;
  plane.offset_m = -normal.dot(c);
  *rms = std::sqrt(std::max(0.0, es.eigenvalues()(0)));
  return n;
}

/// Even subsampling keeps the run time bounded and deterministic.
std::vector<Eigen::Vector3f> Subsample(const std::vector<Eigen::Vector3f>& all, int max_points) {
  const size_t stride = std::max<size_t>(1, all.size() / static_cast<size_t>(max_points));
  std::vector<Eigen::Vector3f> pts;
  pts.reserve(all.size() / stride + 1);
  for (size_t i = 0; i < all.size(); i += stride)
    if (all[i].allFinite()) pts.push_back(all[i]);
  return pts;
}

/// RANSAC on points already subsampled (`pts`), then the least-squares plane through the
/// inliers among `refine_pts` (a larger subsample: their count bounds its precision, not
/// RANSAC's).
RansacPlane RansacOn(const std::vector<Eigen::Vector3f>& pts,
                     const std::vector<Eigen::Vector3f>& refine_pts,
                     const GroundPlaneParams& params) {
  RansacPlane out;
  out.num_points = static_cast<int>(pts.size());
  if (out.num_points < params.min_inliers) return out;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->points.resize(pts.size());
  for (size_t i = 0; i < pts.size(); ++i)
    cloud->points[i] = pcl::PointXYZ(pts[i].x(), pts[i].y(), pts[i].z());
  cloud->width = static_cast<uint32_t>(pts.size());
  cloud->height = 1;
  // What pcl::SACSegmentation does for SACMODEL_PLANE and SAC_RANSAC without optimising the
  // coefficients: the plane model (not "random": a fixed seed, reproducible), RANSAC at the
  // threshold with at most max_iterations samples, probability 0.99, one thread.
  const auto model = std::make_shared<pcl::SampleConsensusModelPlane<pcl::PointXYZ>>(cloud, false);
  pcl::RandomSampleConsensus<pcl::PointXYZ> ransac(model, params.distance_threshold_m);
  ransac.setProbability(0.99);
  ransac.setMaxIterations(params.max_iterations);
  ransac.setNumberOfThreads(-1);
  if (!ransac.computeModel(0)) return out;
  pcl::Indices inliers;
  ransac.getInliers(inliers);
  Eigen::VectorXf coeffs(model->getModelSize());
  ransac.getModelCoefficients(coeffs);
  if (coeffs.size() != 4 || static_cast<int>(inliers.size()) < params.min_inliers) return out;
  Eigen::Vector3d n(coeffs[0], coeffs[1], coeffs[2]);
  const double len = n.norm();
  if (!(len > 0.0)) return out;
  out.plane.normal_up = n / len;
  out.plane.offset_m = coeffs[3] / len;
  for (int iter = 0; iter < 2; ++iter)
    out.num_inliers = RefinePlane(refine_pts, params.distance_threshold_m, out.plane, &out.rms_m);
  out.ok = out.num_inliers >= params.min_inliers;
  return out;
}

RansacPlane Ransac(const std::vector<Eigen::Vector3f>& all, const GroundPlaneParams& params) {
  return RansacOn(
      Subsample(all, params.max_points), Subsample(all, params.max_refine_points), params);
}

/// The plane with the origin (the camera) on its positive side.
Plane FacingCamera(Plane p) {
  if (p.offset_m < 0.0) {
    p.normal_up = -p.normal_up;
    p.offset_m = -p.offset_m;
  }
  return p;
}

}  // namespace

GroundPlaneResult FitGroundPlane(const std::vector<Eigen::Vector3f>& points,
                                 const Eigen::Vector3d& gravity_down,
                                 const GroundPlaneParams& params) {
  params.Check();
  GroundPlaneResult r;
  r.status = MeasureStatus::kNoGround;
  const RansacPlane rp = Ransac(points, params);
  r.num_points = rp.num_points;
  if (!rp.ok) return r;
  r.plane = rp.plane;
  if (r.plane.normal_up.dot(gravity_down) > 0.0) {
    r.plane.normal_up = -r.plane.normal_up;
    r.plane.offset_m = -r.plane.offset_m;
  }
  r.num_inliers = rp.num_inliers;
  r.rms_m = rp.rms_m;
  r.tilt_deg = std::acos(std::clamp(-r.plane.normal_up.dot(gravity_down.normalized()), -1.0, 1.0)) *
               180.0 / M_PI;
  if (r.tilt_deg <= params.max_tilt_deg) r.status = MeasureStatus::kOk;
  return r;
}

std::vector<ScenePlane> FitScenePlanes(const std::vector<Eigen::Vector3f>& points,
                                       int max_planes,
                                       double min_fraction,
                                       const GroundPlaneParams& params) {
  params.Check();
  std::vector<ScenePlane> planes;
  std::vector<Eigen::Vector3f> left = Subsample(points, params.max_points);
  const double total = static_cast<double>(left.size());
  while (static_cast<int>(planes.size()) < max_planes) {
    const RansacPlane rp = RansacOn(left, left, params);
    if (!rp.ok || rp.num_inliers < min_fraction * total) break;
    planes.push_back({FacingCamera(rp.plane), rp.num_inliers});
    std::vector<Eigen::Vector3f> rest;
    rest.reserve(left.size());
    for (const Eigen::Vector3f& p : left)
      if (std::abs(rp.plane.Height(p.cast<double>())) > params.distance_threshold_m)
        rest.push_back(p);
    left.swap(rest);
  }
  return planes;
}

}  // namespace forsense3d
