// Frame-to-frame ICP odometry on the depth frames (OpenCV contrib's rgbd::ICPOdometry, a
// point-to-plane ICP over an image pyramid), chained and held to gravity: the on-demand module
// "odometry" (core/module.hpp), so that only a walk-by without recorded poses loads OpenCV's
// rgbd library and what it needs (calib3d, features2d, OpenGL, X11).
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/partitioner.h>
#include <oneapi/tbb/task_arena.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <mutex>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/rgbd/depth.hpp>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>
#include <utility>

#include "forsense3d/core/module.hpp"
#include "forsense3d/core/robust_stats.hpp"
#include "forsense3d/io/capture.hpp"
#include "forsense3d/walkby/odometry.hpp"
#include "pose_chain.hpp"

namespace forsense3d {

using detail::Compose;
using detail::Inverse;
using detail::Orthonormal;

namespace {

constexpr double kPi = 3.14159265358979323846;

/// The depth image at 1/downsample of its size (every n-th pixel, so that no depth is mixed
/// across a stem's edge), as OpenCV's CV_32FC1 in metres; 0 where there is none.
cv::Mat DepthMat(const DepthImage& d, int n) {
  cv::Mat m(d.height_px / n, d.width_px / n, CV_32FC1);
  for (int v = 0; v < m.rows; ++v) {
    float* row = m.ptr<float>(v);
    for (int u = 0; u < m.cols; ++u) {
      const float z = d.at(u * n, v * n);
      row[u] = std::isfinite(z) && z > 0.0f ? z : 0.0f;
    }
  }
  return m;
}

cv::Mat CameraMatrix(const Intrinsics& k, int n) {
  return (cv::Mat_<double>(3, 3) << k.fx_px / n,
          0.0,
          k.cx_px / n,
          0.0,
          k.fy_px / n,
          k.cy_px / n,
          0.0,
          0.0,
          1.0);
}

cv::Ptr<cv::rgbd::ICPOdometry> MakeIcp(const Intrinsics& k, const OdometryParams& p) {
  return cv::rgbd::ICPOdometry::create(CameraMatrix(k, p.downsample),
                                       static_cast<float>(p.min_depth_m),
                                       static_cast<float>(p.max_depth_m),
                                       static_cast<float>(p.max_depth_diff_m),
                                       static_cast<float>(p.points_fraction),
                                       p.icp_iterations);
}

Eigen::Matrix4d ToEigen(const cv::Mat& rt) {
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = rt.at<double>(r, c);
  return m;
}

/// current_from_previous (OpenCV's Rt: dst_p = Rt * src_p) of a previous_from_current step.
cv::Mat ToRt(const CameraPoseInWorld& previous_from_current) {
  cv::Mat rt = cv::Mat::eye(4, 4, CV_64FC1);
  const Eigen::Matrix3d r = previous_from_current.rotation.transpose();
  const Eigen::Vector3d t = -r * previous_from_current.position_m;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) rt.at<double>(i, j) = r(i, j);
    rt.at<double>(i, 3) = t(i);
  }
  return rt;
}

double AngleDeg(const Eigen::Matrix3d& r) { return Eigen::AngleAxisd(r).angle() * 180.0 / kPi; }

/// The step's point residual: pixels of `from` on a coarse grid moved into `to` by the step
/// and compared with `to`'s depth where they land. The rms of the agreeing ones (within
/// max_depth_diff_m) and their share of those that land on a depth.
void StepResidual(const cv::Mat& from,
                  const cv::Mat& to,
                  const cv::Mat& k,
                  const Eigen::Matrix4d& current_from_previous,
                  double max_diff_m,
                  double* rms_m,
                  double* agree_share) {
  const double fx = k.at<double>(0, 0), fy = k.at<double>(1, 1), cx = k.at<double>(0, 2),
               cy = k.at<double>(1, 2);
  double ss = 0.0;
  int agree = 0, landed = 0;
  for (int v = 0; v < from.rows; v += 4)
    for (int u = 0; u < from.cols; u += 4) {
      const float z = from.at<float>(v, u);
      if (!(z > 0.0f)) continue;
      const Eigen::Vector4d p((u - cx) * z / fx, (v - cy) * z / fy, z, 1.0);
      const Eigen::Vector4d q = current_from_previous * p;
      if (!(q.z() > 0.0)) continue;
      const int u2 = static_cast<int>(std::lround(fx * q.x() / q.z() + cx));
      const int v2 = static_cast<int>(std::lround(fy * q.y() / q.z() + cy));
      if (u2 < 0 || v2 < 0 || u2 >= to.cols || v2 >= to.rows) continue;
      const float z2 = to.at<float>(v2, u2);
      if (!(z2 > 0.0f)) continue;
      ++landed;
      const double d = q.z() - z2;
      if (std::abs(d) > max_diff_m) continue;
      ++agree;
      ss += d * d;
    }
  *rms_m = agree > 0 ? std::sqrt(ss / agree) : 0.0;
  *agree_share = landed > 0 ? static_cast<double>(agree) / landed : 0.0;
}

/// The least share of a step's landed points that must agree for the step to be accepted.
constexpr double kMinAgreeShare = 0.5;

struct Step {
  /// Where the camera stands in the camera frame of frame `reference` (a keyframe, or the
  /// previous readable frame where ICP failed); null where ICP failed.
  std::optional<CameraPoseInWorld> reference_from_current;
  size_t reference = 0;
  double rms_m = 0.0;
  bool remapped = false;  ///< a direction the view did not constrain came from the motion
  bool readable = false;
  int gap = 1;  ///< frames since the previous readable frame
};

/// Where the view constrains the step: the point-to-plane information matrix of `to`'s points
/// (every 4th pixel of pyramid level 0, with their normals), H = sum J J^T with
/// J = ((p / r) x n, n), r the points' rms range so that turns and shifts weigh alike (point-
/// to-plane ICP: a residual n . (w x p + t)). Per point, each eigenvalue of H / N is the mean
/// squared constraint along its direction: a flat ground gives ~0 for the shifts along it and
/// the turn about its normal.
struct Constraint {
  Eigen::Matrix<double, 6, 6> directions = Eigen::Matrix<double, 6, 6>::Identity();
  Eigen::Matrix<double, 6, 1> strength = Eigen::Matrix<double, 6, 1>::Ones();  ///< per point
  double range_m = 1.0;
};

Constraint ViewConstraint(const cv::rgbd::OdometryFrame& to) {
  Constraint c;
  if (to.pyramidCloud.empty() || to.pyramidNormals.empty()) return c;
  const cv::Mat& cloud = to.pyramidCloud[0];
  const cv::Mat& normals = to.pyramidNormals[0];
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> pn;
  double ss = 0.0;
  for (int v = 0; v < cloud.rows; v += 4)
    for (int u = 0; u < cloud.cols; u += 4) {
      const cv::Vec3f& p = cloud.at<cv::Vec3f>(v, u);
      const cv::Vec3f& n = normals.at<cv::Vec3f>(v, u);
      const Eigen::Vector3d pe(p[0], p[1], p[2]), ne(n[0], n[1], n[2]);
      if (!(p[2] > 0.0f) || !pe.allFinite() || !ne.allFinite() || ne.norm() < 0.5) continue;
      pn.emplace_back(pe, ne.normalized());
      ss += pe.squaredNorm();
    }
  if (pn.size() < 50) return c;
  c.range_m = std::sqrt(ss / static_cast<double>(pn.size()));
  Eigen::Matrix<double, 6, 6> h = Eigen::Matrix<double, 6, 6>::Zero();
  for (const auto& [p, n] : pn) {
    Eigen::Matrix<double, 6, 1> j;
    j << (p / c.range_m).cross(n), n;
    h += j * j.transpose();
  }
  h /= static_cast<double>(pn.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(h);
  c.directions = eig.eigenvectors();
  c.strength = eig.eigenvalues();
  return c;
}

/// The step with its poorly constrained directions (strength below `min_strength`) taken from
/// `guess` instead (the step's change from the guess projected onto the constrained ones).
/// `remapped` is set when any was.
CameraPoseInWorld Remap(const CameraPoseInWorld& step,
                        const CameraPoseInWorld& guess,
                        const Constraint& c,
                        double min_strength,
                        bool* remapped) {
  const CameraPoseInWorld d = Compose(Inverse(guess), step);  // in the current frame
  const Eigen::AngleAxisd aa(d.rotation);
  Eigen::Matrix<double, 6, 1> delta;
  delta << aa.angle() * aa.axis() * c.range_m, d.position_m;
  Eigen::Matrix<double, 6, 1> kept = Eigen::Matrix<double, 6, 1>::Zero();
  *remapped = false;
  for (int i = 0; i < 6; ++i) {
    if (c.strength[i] < min_strength) {
      *remapped = true;
      continue;
    }
    kept += c.directions.col(i) * c.directions.col(i).dot(delta);
  }
  if (!*remapped) return step;
  CameraPoseInWorld out;
  const Eigen::Vector3d w = kept.head<3>() / c.range_m;
  out.rotation = w.norm() > 0 ? Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix()
                              : Eigen::Matrix3d::Identity();
  out.position_m = kept.tail<3>();
  return Compose(guess, out);
}

/// A frame ready for the ICP: OpenCV's cached pyramids, and per level the pixels its ICP uses
/// as the current (destination) frame's points (its normals mask: valid depth and normal, a
/// random share of points_fraction), listed once, in raster order.
struct IcpFrame {
  cv::Ptr<cv::rgbd::OdometryFrame> cv_frame;
  struct Pixel {
    int u, v;
    float depth_m;
  };
  std::vector<std::vector<Pixel>> selected;  // per pyramid level
};

/// Per worker, kept from step to step (no allocation per iteration): which source pixel has a
/// correspondence at this iteration (a stamp per pixel, so that no pass clears it) and which
/// selected point holds it; the projection's tables; the normal equations' per-point values.
struct IcpScratch {
  std::vector<uint32_t> stamp;
  std::vector<int> owner;
  std::vector<float> owner_depth_m;
  std::vector<int> hits;
  std::vector<int> sorted;
  std::vector<float> tables;
  std::vector<cv::Point3f> moved;
  std::vector<cv::Vec3f> normals;
  std::vector<float> diffs;
  uint32_t generation = 0;
  void Fit(size_t pixels) {
    if (stamp.size() < pixels) {
      stamp.assign(pixels, 0);
      owner.resize(pixels);
      owner_depth_m.resize(pixels);
      generation = 0;
    }
    if (++generation == 0) {  // wrapped: every stamp is stale again
      std::fill(stamp.begin(), stamp.end(), 0);
      generation = 1;
    }
  }
};

/// Two doubles, summed lane by lane (GCC's and Clang's vector extension: SSE2 on x86-64).
using D2 = double __attribute__((vector_size(16)));

/// One correspondence: a pixel of the source (key) frame's level and the current frame's.
struct Corresp {
  int u0, v0, u1, v1;
};

/// The correspondences of the current frame's selected points at one level, under the
/// source_from_current motion `rt_inv` (projective association, as OpenCV's rgbd ICP makes
/// them: each point moved into the source camera by K R K^-1 and K t, kept where it lands on a
/// valid source pixel within max_diff_m of its depth; where two land on one pixel the nearer
/// holds it), listed in the source's raster order. The arithmetic is OpenCV's, operation for
/// operation (float tables per column and row, float depths; OpenCV contrib 4.6,
/// modules/rgbd/src/odometry.cpp, computeCorresps), so that the steps are its own.
void Correspondences(const cv::Mat& k,
                     const cv::Mat& k_inv,
                     const cv::Mat& rt_inv,
                     const cv::Mat& depth0,
                     const cv::Mat& mask0,
                     const cv::Mat& depth1,
                     const std::vector<IcpFrame::Pixel>& points1,
                     float max_diff_m,
                     IcpScratch& s,
                     std::vector<Corresp>& out) {
  cv::Mat kt = rt_inv(cv::Rect(3, 0, 1, 3)).clone();
  kt = k * kt;
  const double* kt_p = kt.ptr<const double>();
  const cv::Mat r = rt_inv(cv::Rect(0, 0, 3, 3)).clone();
  const cv::Mat krk_inv = k * r * k_inv;
  const double* m = krk_inv.ptr<const double>();
  CV_Assert(depth0.size() == depth1.size());
  const int cols1 = depth1.cols, rows1 = depth1.rows;
  s.tables.resize(3 * static_cast<size_t>(cols1 + rows1));
  float* x_u = s.tables.data();  // KRK^-1 row 0 times u, then rows 1 and 2
  float* y_u = x_u + cols1;
  float* z_u = y_u + cols1;
  float* x_v = z_u + cols1;  // KRK^-1 row 0's v and constant terms, then rows 1 and 2
  float* y_v = x_v + rows1;
  float* z_v = y_v + rows1;
  for (int u = 0; u < cols1; ++u) {
    x_u[u] = static_cast<float>(m[0] * u);
    y_u[u] = static_cast<float>(m[3] * u);
    z_u[u] = static_cast<float>(m[6] * u);
  }
  for (int v = 0; v < rows1; ++v) {
    x_v[v] = static_cast<float>(m[1] * v + m[2]);
    y_v[v] = static_cast<float>(m[4] * v + m[5]);
    z_v[v] = static_cast<float>(m[7] * v + m[8]);
  }
  const int cols0 = depth0.cols, rows0 = depth0.rows;
  const size_t pixels = static_cast<size_t>(cols0) * static_cast<size_t>(rows0);
  s.Fit(pixels);
  s.hits.clear();
  for (int i = 0; i < static_cast<int>(points1.size()); ++i) {
    const IcpFrame::Pixel& p = points1[static_cast<size_t>(i)];
    const float d1 = p.depth_m;
    const float z = static_cast<float>(d1 * (z_u[p.u] + z_v[p.v]) + kt_p[2]);
    if (!(z > 0)) continue;
    const float z_inv = 1.f / z;
    const int u0 = cvRound(z_inv * (d1 * (x_u[p.u] + x_v[p.v]) + kt_p[0]));
    const int v0 = cvRound(z_inv * (d1 * (y_u[p.u] + y_v[p.v]) + kt_p[1]));
    if (u0 < 0 || v0 < 0 || u0 >= cols0 || v0 >= rows0) continue;
    const float d0 = depth0.at<float>(v0, u0);
    if (!mask0.at<uchar>(v0, u0) || !(std::abs(z - d0) <= max_diff_m)) continue;
    const int at = v0 * cols0 + u0;
    if (s.stamp[static_cast<size_t>(at)] == s.generation) {
      if (z > s.owner_depth_m[static_cast<size_t>(at)]) continue;  // the nearer one holds it
    } else {
      s.stamp[static_cast<size_t>(at)] = s.generation;
      s.hits.push_back(at);
    }
    s.owner[static_cast<size_t>(at)] = i;
    s.owner_depth_m[static_cast<size_t>(at)] = z;
  }
  // The source's raster order (the order OpenCV sums them in): a radix sort, 9 bits a pass.
  const size_t n = s.hits.size();
  s.sorted.resize(n);
  constexpr int kBits = 9;
  constexpr size_t kBuckets = size_t{1} << kBits;
  std::vector<int>* from = &s.hits;
  std::vector<int>* to = &s.sorted;
  for (int shift = 0; (size_t{1} << shift) < pixels; shift += kBits) {
    auto bucket = [shift](int a) { return static_cast<size_t>(a >> shift) & (kBuckets - 1); };
    std::array<int, kBuckets + 1> start{};  // where each bucket's entries begin
    for (const int a : *from) ++start[bucket(a) + 1];
    for (size_t b = 0; b < kBuckets; ++b) start[b + 1] += start[b];
    for (const int a : *from) (*to)[static_cast<size_t>(start[bucket(a)]++)] = a;
    std::swap(from, to);
  }
  out.resize(n);
  for (size_t j = 0; j < n; ++j) {
    const int at = (*from)[j];
    const IcpFrame::Pixel& p = points1[static_cast<size_t>(s.owner[static_cast<size_t>(at)])];
    out[j] = Corresp{at % cols0, at / cols0, p.u, p.v};
  }
}

/// The point-to-plane normal equations of the correspondences under the current_from_source
/// motion `rt` (OpenCV's rgbd ICP's: each residual n1 . (p1 - Rt p0) weighted by
/// 1 / (sigma + |residual|), sigma their rms; unknowns the turn and the shift, ksi = (w, t)),
/// summed in the correspondences' order with OpenCV's arithmetic (OpenCV contrib 4.6,
/// modules/rgbd/src/odometry.cpp, calcICPLsmMatrices).
#if defined(__GNUC__) && !defined(__clang__)
// GCC 12's SLP vectorizer drops the float rounding of the weighted normal where it is widened
// back to double for the last two unknowns (it reuses the double product), which changes the
// sums in their last digits: this function is left unvectorised.
__attribute__((optimize("no-tree-slp-vectorize")))
#endif
void NormalEquations(const cv::Mat& cloud0,
                     const cv::Mat& rt,
                     const cv::Mat& cloud1,
                     const cv::Mat& normals1,
                     const std::vector<Corresp>& corresps,
                     IcpScratch& s,
                     cv::Mat& ata,
                     cv::Mat& atb) {
  const double* t = rt.ptr<const double>();
  const size_t n = corresps.size();
  std::vector<cv::Point3f>& moved = s.moved;
  std::vector<cv::Vec3f>& normals = s.normals;  // read once, in the first pass
  std::vector<float>& diffs = s.diffs;
  moved.resize(n);
  normals.resize(n);
  diffs.resize(n);
  double sigma = 0;
  for (size_t i = 0; i < n; ++i) {
    const Corresp& c = corresps[i];
    const cv::Point3f& p0 = cloud0.at<cv::Point3f>(c.v0, c.u0);
    cv::Point3f q;
    q.x = static_cast<float>(p0.x * t[0] + p0.y * t[1] + p0.z * t[2] + t[3]);
    q.y = static_cast<float>(p0.x * t[4] + p0.y * t[5] + p0.z * t[6] + t[7]);
    q.z = static_cast<float>(p0.x * t[8] + p0.y * t[9] + p0.z * t[10] + t[11]);
    const cv::Vec3f& n1 = normals1.at<cv::Vec3f>(c.v1, c.u1);
    const cv::Point3f d = cloud1.at<cv::Point3f>(c.v1, c.u1) - q;
    moved[i] = q;
    normals[i] = n1;
    diffs[i] = n1[0] * d.x + n1[1] * d.y + n1[2] * d.z;
    sigma += diffs[i] * diffs[i];
  }
  sigma = std::sqrt(sigma / static_cast<int>(n));
  // The sums two at a time: a[y] holds row y of A^T A as three pairs of columns, of which only
  // the pairs reaching the diagonal or right of it are summed (the pair (0, 1) of row 1, say,
  // sums a[1][0] too, unused). Each entry is still its own sum, term after term in the
  // correspondences' order, of the same double products: the same bits as one at a time.
  D2 a[6][3] = {};
  D2 b[3] = {};
  for (size_t i = 0; i < n; ++i) {
    double w = sigma + std::abs(diffs[i]);
    w = w > DBL_EPSILON ? 1. / w : 1.;
    const cv::Vec3f nw = normals[i] * w;
    const cv::Point3f& p = moved[i];
    const double row[6] = {-p.z * nw[1] + p.y * nw[2],
                           p.z * nw[0] - p.x * nw[2],
                           -p.y * nw[0] + p.x * nw[1],
                           nw[0],
                           nw[1],
                           nw[2]};
    const D2 pairs[3] = {{row[0], row[1]}, {row[2], row[3]}, {row[4], row[5]}};
    for (int y = 0; y < 6; ++y) {
      const D2 ry = {row[y], row[y]};
      for (int k = y / 2; k < 3; ++k) a[y][k] += ry * pairs[k];
    }
    const D2 wd = {w, w}, dd = {static_cast<double>(diffs[i]), static_cast<double>(diffs[i])};
    for (int k = 0; k < 3; ++k) b[k] += pairs[k] * wd * dd;  // (row * w) * diff, as OpenCV's
  }
  ata = cv::Mat(6, 6, CV_64FC1);
  atb = cv::Mat(6, 1, CV_64FC1);
  auto entry = [&](int y, int x) { return a[y][x / 2][x % 2]; };
  for (int y = 0; y < 6; ++y) {
    for (int x = 0; x < 6; ++x) ata.at<double>(y, x) = x >= y ? entry(y, x) : entry(x, y);
    atb.at<double>(y) = b[y / 2][y % 2];
  }
}

/// The motion of the twist ksi = (w, t): exp of its 4x4 matrix, as OpenCV's rgbd ICP takes it.
cv::Mat TwistMotion(const cv::Mat& ksi) {
  const double* k = ksi.ptr<const double>();
  Eigen::Matrix4d twist;
  twist << 0., -k[2], k[1], k[3], k[2], 0., -k[0], k[4], -k[1], k[0], 0, k[5], 0., 0., 0., 0.;
  const Eigen::Matrix4d g = twist.exp();
  cv::Mat rt(4, 4, CV_64FC1);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) rt.at<double>(r, c) = g(r, c);
  return rt;
}

/// OpenCV's rgbd ICP (ICPOdometry::compute: point-to-plane Gauss-Newton over the pyramid, the
/// coarsest level first, each step's twist solved by Cholesky and applied by its exponential;
/// OpenCV contrib 4.6, modules/rgbd/src/odometry.cpp, RGBDICPOdometryImpl) from the points
/// listed once per frame: the same steps to the bit (odometry_test), without OpenCV's passes
/// over every pixel of the level at each iteration (a correspondence image filled, scanned and
/// listed). `rt` (current_from_source) as OpenCV's; false where it fails or moves beyond its
/// limits from `init_rt`.
bool IcpLoop(const cv::rgbd::ICPOdometry& icp,
             const IcpFrame& from,
             const IcpFrame& to,
             const cv::Mat& init_rt,
             IcpScratch& scratch,
             cv::Mat& rt) {
  const cv::rgbd::OdometryFrame& src = *from.cv_frame;
  const cv::rgbd::OdometryFrame& dst = *to.cv_frame;
  const cv::Mat iterations = icp.getIterationCounts();
  const int levels = static_cast<int>(iterations.total());
  std::vector<cv::Mat> k(static_cast<size_t>(levels));
  for (int i = 0; i < levels; ++i) {
    cv::Mat level;
    if (i == 0)
      icp.getCameraMatrix().convertTo(level, CV_64F);
    else
      level = 0.5f * k[static_cast<size_t>(i - 1)];
    level.at<double>(2, 2) = 1.;
    k[static_cast<size_t>(i)] = level;
  }
  constexpr int kMinCorresps = 20 * 6;
  constexpr double kMinDeterminant = 1e-6;
  const float max_diff_m = static_cast<float>(icp.getMaxDepthDiff());
  cv::Mat result = init_rt.clone();
  bool ok = false;
  std::vector<Corresp> corresps;
  for (int level = levels - 1; level >= 0; --level) {
    const size_t l = static_cast<size_t>(level);
    const cv::Mat k_inv = k[l].inv(cv::DECOMP_SVD);
    for (int it = 0; it < iterations.at<int>(level); ++it) {
      const cv::Mat result_inv = result.inv(cv::DECOMP_SVD);
      Correspondences(k[l],
                      k_inv,
                      result_inv,
                      src.pyramidDepth[l],
                      src.pyramidMask[l],
                      dst.pyramidDepth[l],
                      to.selected[l],
                      max_diff_m,
                      scratch,
                      corresps);
      if (static_cast<int>(corresps.size()) < kMinCorresps) break;
      cv::Mat ata, atb, ksi;
      NormalEquations(src.pyramidCloud[l],
                      result,
                      dst.pyramidCloud[l],
                      dst.pyramidNormals[l],
                      corresps,
                      scratch,
                      ata,
                      atb);
      const double det = cv::determinant(ata);
      if (std::abs(det) < kMinDeterminant || std::isnan(det) || std::isinf(det)) break;
      cv::solve(ata, atb, ksi, cv::DECOMP_CHOLESKY);
      result = TwistMotion(ksi) * result;
      ok = true;
    }
  }
  rt = result;
  if (!ok) return false;
  const cv::Mat delta = result * init_rt.inv(cv::DECOMP_SVD);
  cv::Mat rvec;
  cv::Rodrigues(delta(cv::Rect(0, 0, 3, 3)), rvec);
  return cv::norm(delta(cv::Rect(3, 0, 1, 3))) <= icp.getMaxTranslation() &&
         cv::norm(rvec) * 180. / CV_PI <= icp.getMaxRotation();
}

std::optional<CameraPoseInWorld> Icp(const cv::rgbd::ICPOdometry& icp,
                                     IcpFrame& from,
                                     IcpFrame& to,
                                     const cv::Mat& k,
                                     const OdometryParams& p,
                                     const CameraPoseInWorld& guess,
                                     IcpScratch& scratch,
                                     double* rms_m,
                                     bool* remapped = nullptr) {
  cv::Mat rt;
  bool ok = false;
  try {
    ok = p.opencv_icp_loop ? icp.compute(from.cv_frame, to.cv_frame, rt, ToRt(guess))
                           : IcpLoop(icp, from, to, ToRt(guess), scratch, rt);
  } catch (const cv::Exception&) {
    ok = false;  // too few correspondences at some pyramid level
  }
  if (!ok || rt.empty()) return std::nullopt;
  const Eigen::Matrix4d current_from_previous = ToEigen(rt);
  if (!current_from_previous.allFinite()) return std::nullopt;
  const Eigen::Matrix4d previous_from_current = current_from_previous.inverse();
  CameraPoseInWorld step;
  step.rotation = Orthonormal(previous_from_current.topLeftCorner<3, 3>());
  step.position_m = previous_from_current.topRightCorner<3, 1>();
  bool remap = false;
  const Constraint constraint = ViewConstraint(*to.cv_frame);
  step = Remap(step, guess, constraint, p.min_constraint, &remap);
  if (remapped) *remapped = remap;
  const CameraPoseInWorld moved_back = Inverse(step);  // current_from_previous
  Eigen::Matrix4d cfp = Eigen::Matrix4d::Identity();
  cfp.topLeftCorner<3, 3>() = moved_back.rotation;
  cfp.topRightCorner<3, 1>() = moved_back.position_m;
  double rms = 0.0, share = 0.0;
  StepResidual(from.cv_frame->depth, to.cv_frame->depth, k, cfp, p.max_depth_diff_m, &rms, &share);
  if (share < kMinAgreeShare) return std::nullopt;
  if (rms_m) *rms_m = rms;
  return step;
}

IcpFrame PrepareFrame(const cv::rgbd::ICPOdometry& icp, const DepthImage& depth, int downsample) {
  IcpFrame f;
  f.cv_frame = cv::rgbd::OdometryFrame::create(cv::Mat(), DepthMat(depth, downsample));
  icp.prepareFrameCache(f.cv_frame, cv::rgbd::OdometryFrame::CACHE_ALL);
  const cv::rgbd::OdometryFrame& c = *f.cv_frame;
  f.selected.resize(c.pyramidNormalsMask.size());
  for (size_t l = 0; l < c.pyramidNormalsMask.size(); ++l) {
    const cv::Mat& mask = c.pyramidNormalsMask[l];
    const cv::Mat& depth_m = c.pyramidDepth[l];
    for (int v = 0; v < mask.rows; ++v) {
      const uchar* row = mask.ptr<uchar>(v);
      for (int u = 0; u < mask.cols; ++u)
        if (row[u]) f.selected[l].push_back({u, v, depth_m.at<float>(v, u)});
    }
  }
  return f;
}

/// The steps of frames [first, last), each against the current keyframe (frame-to-keyframe
/// ICP: the error of one step is not summed frame after frame while the camera stays near the
/// keyframe), chained from a frame or two before `first` so that the first step has a motion
/// to start from. A frame becomes the keyframe once it is keyframe_distance_m or
/// keyframe_turn_deg from the last, or when ICP fails.
void RunChunk(const Capture& capture,
              const OdometryParams& p,
              size_t first,
              size_t last,
              std::vector<Step>& steps,
              std::vector<std::optional<Eigen::Vector3d>>& frame_gravity) {
  const cv::Ptr<cv::rgbd::ICPOdometry> icp = MakeIcp(capture.info.depth, p);
  const cv::Mat k = CameraMatrix(capture.info.depth, p.downsample);
  IcpScratch scratch;
  IcpFrame key;
  size_t key_index = 0, previous_index = 0;
  bool any = false;
  CameraPoseInWorld key_from_previous;
  // The motion expected per frame (previous_from_current): the last step's shift, without its
  // turn (a hand-held camera's heading holds on average; a turn kept would spin it where the
  // view cannot say).
  CameraPoseInWorld velocity;
  // The frames' own gravity (an accelerometer's; the capture's one value does not say how this
  // camera is held), for the chaining: read here by the run's worker, each frame's two frames
  // after its depth, when a recording's chunks holding the samples around it have just been
  // decompressed for the depth (and are still in its cache, Ros1BagParams::cached_chunks).
  constexpr size_t kGravityLag = 2;
  size_t next_gravity = first;
  auto read_gravity_up_to = [&](size_t end) {
    for (; next_gravity < std::min(end, last); ++next_gravity) {
      GravitySource origin = GravitySource::kNone;
      const std::optional<Eigen::Vector3d> g = capture.Gravity(next_gravity, &origin);
      if (g && origin == GravitySource::kFrame) frame_gravity[next_gravity] = g;
    }
  };
  for (size_t i = first >= 2 ? first - 2 : 0; i < last; ++i) {
    if (i > kGravityLag) read_gravity_up_to(i - kGravityLag);
    IcpFrame current;
    try {
      current = PrepareFrame(*icp, ReadDepthFrame(capture, i), p.downsample);
    } catch (const CaptureError&) {
      continue;  // no pose for it; the next readable frame steps from the previous one
    }
    if (i >= first) steps[i].readable = true;
    if (!any) {
      key = std::move(current);
      key_index = previous_index = i;
      any = true;
      continue;
    }
    const int gap = static_cast<int>(i - previous_index);
    CameraPoseInWorld guess = key_from_previous;
    for (int g = 0; g < gap; ++g) guess = Compose(guess, velocity);
    double rms = 0.0;
    bool remapped = false;
    std::optional<CameraPoseInWorld> s =
        Icp(*icp, key, current, k, p, guess, scratch, &rms, &remapped);
    if (s) {  // the motion since the previous frame, within the limits
      const CameraPoseInWorld moved = Compose(Inverse(key_from_previous), *s);
      if (moved.position_m.norm() > gap * p.max_step_translation_m ||
          AngleDeg(moved.rotation) > gap * p.max_step_rotation_deg)
        s.reset();
    }
    Step step;
    step.readable = true;
    step.gap = gap;
    if (s) {
      step.reference_from_current = s;
      step.reference = key_index;
      step.rms_m = rms;
      step.remapped = remapped;
      if (gap == 1) velocity.position_m = Compose(Inverse(key_from_previous), *s).position_m;
      key_from_previous = *s;
    } else {
      step.reference = previous_index;  // the motion kept from the previous frame
    }
    if (i >= first) steps[i] = step;
    if (!s || s->position_m.norm() > p.keyframe_distance_m ||
        AngleDeg(s->rotation) > p.keyframe_turn_deg) {
      key = std::move(current);
      key_index = i;
      key_from_previous = CameraPoseInWorld{};
    }
    previous_index = i;
  }
  read_gravity_up_to(last);
}

/// The rotation turning `a` onto `b` by `gain` of the angle between them.
Eigen::Matrix3d PartialAlignment(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double gain) {
  const Eigen::Vector3d axis = a.cross(b);
  const double s = axis.norm(), c = a.dot(b);
  if (s < 1e-12) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(gain * std::atan2(s, c), axis / s).toRotationMatrix();
}

}  // namespace

FORSENSE3D_MODULE_BUILD_ENTRY

namespace {

/// EstimateOdometryStep (odometry.hpp).
std::optional<CameraPoseInWorld> OdometryStepByIcp(const DepthImage& from,
                                                   const DepthImage& to,
                                                   const Intrinsics& depth_intrinsics,
                                                   const OdometryParams& params,
                                                   const CameraPoseInWorld& guess,
                                                   double* rms_m) {
  params.Check();
  const cv::Ptr<cv::rgbd::ICPOdometry> icp = MakeIcp(depth_intrinsics, params);
  IcpFrame a = PrepareFrame(*icp, from, params.downsample);
  IcpFrame b = PrepareFrame(*icp, to, params.downsample);
  IcpScratch scratch;
  return Icp(
      *icp, a, b, CameraMatrix(depth_intrinsics, params.downsample), params, guess, scratch, rms_m);
}

/// EstimateCameraPoses (odometry.hpp).
OdometryResult CameraPosesByIcp(const Capture& capture,
                                const OdometryParams& params,
                                int threads,
                                const std::function<void(int, int)>& progress) {
  params.Check();
  const size_t n = capture.frames.size();
  std::vector<Step> steps(n);
  std::vector<std::optional<Eigen::Vector3d>> frame_gravity(n);
  const size_t chunk = static_cast<size_t>(params.chunk_frames);
  const int num_chunks = static_cast<int>((n + chunk - 1) / chunk);
  std::mutex progress_mutex;
  int frames_done = 0;
  // The chunks are independent (each starts from identity): a oneTBB loop over them in an arena
  // of `threads` workers. The first exception of any chunk (an unreadable frame is not one:
  // RunChunk records it) cancels the chunks not yet started and reaches the caller once the
  // running ones have stopped.
  tbb::task_arena arena(std::max(threads, 1));
  arena.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<int>(0, num_chunks, 1),
        [&](const tbb::blocked_range<int>& range) {
          for (int c = range.begin(); c < range.end(); ++c) {
            const size_t first = static_cast<size_t>(c) * chunk;
            const size_t last = std::min(n, first + chunk);
            RunChunk(capture, params, first, last, steps, frame_gravity);
            if (progress) {
              const std::lock_guard<std::mutex> lock(progress_mutex);
              frames_done += static_cast<int>(last - first);
              progress(frames_done, static_cast<int>(n));
            }
          }
        },
        tbb::simple_partitioner());
  });

  // Chained in frame order; a failed step keeps the last measured motion, and the tilt is
  // drawn towards the gravity of the first frame that has one.
  OdometryResult out;
  out.world_from_camera.assign(n, std::nullopt);
  out.steps.assign(n, OdometryStep::kUnreadable);
  std::optional<CameraPoseInWorld> pose;  // the previous readable frame's
  CameraPoseInWorld velocity;             // the last measured step's shift (previous_from_current)
  std::optional<Eigen::Vector3d> down_in_world;
  double rms_sum = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const Step& s = steps[i];
    if (!s.readable) {
      ++out.num_unreadable;
      continue;
    }
    std::optional<CameraPoseInWorld> next;
    if (!pose) {
      next = CameraPoseInWorld{};
      out.steps[i] = OdometryStep::kFirst;
    } else if (s.reference_from_current && out.world_from_camera[s.reference]) {
      next = Compose(*out.world_from_camera[s.reference], *s.reference_from_current);
      if (s.gap == 1) velocity.position_m = Compose(Inverse(*pose), *next).position_m;
      out.steps[i] = OdometryStep::kIcp;
      ++out.num_icp;
      if (s.remapped) ++out.num_remapped;
      rms_sum += s.rms_m;
    } else {
      CameraPoseInWorld step;
      for (int g = 0; g < s.gap; ++g) step = Compose(step, velocity);
      next = Compose(*pose, step);
      out.steps[i] = OdometryStep::kKept;
      ++out.num_kept;
    }
    if (pose) out.path_length_m += (next->position_m - pose->position_m).norm();
    // The tilt is drawn towards the first frame's gravity (a frame's own).
    if (const std::optional<Eigen::Vector3d>& g = frame_gravity[i]) {
      const Eigen::Vector3d down = next->rotation * g->normalized();
      if (!down_in_world)
        down_in_world = down;
      else
        next->rotation =
            PartialAlignment(down, *down_in_world, params.gravity_gain) * next->rotation;
    }
    out.world_from_camera[i] = next;
    pose = next;
  }
  out.mean_icp_rms_m = out.num_icp > 0 ? rms_sum / out.num_icp : 0.0;
  return out;
}

}  // namespace

// The module's entries (odometry.cpp calls them), their results through the last argument.
extern "C" __attribute__((visibility("default"))) void forsense3d_estimate_odometry_step(
    const DepthImage& from,
    const DepthImage& to,
    const Intrinsics& depth_intrinsics,
    const OdometryParams& params,
    const CameraPoseInWorld& guess,
    double* rms_m,
    std::optional<CameraPoseInWorld>* step) {
  *step = OdometryStepByIcp(from, to, depth_intrinsics, params, guess, rms_m);
}

extern "C" __attribute__((visibility("default"))) void forsense3d_estimate_camera_poses(
    const Capture& capture,
    const OdometryParams& params,
    int threads,
    const std::function<void(int, int)>& progress,
    OdometryResult* result) {
  *result = CameraPosesByIcp(capture, params, threads, progress);
}

}  // namespace forsense3d
