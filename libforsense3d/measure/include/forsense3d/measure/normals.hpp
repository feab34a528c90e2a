// Per-pixel normals of an organised cloud (Xiang et al. 2025, Eqs. 2-3).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "forsense3d/lifting/lifting.hpp"

namespace forsense3d {

struct NormalParams {
  int step_px = 0;           ///< tangent half-step k; 0 = short image side / 160 (at least 1)
  int smooth_radius_px = 0;  ///< box smoothing radius of the points first; 0 = same as step
  double max_relative_spread = 0.05;  ///< a window whose depth spread exceeds this fraction of
                                      ///< its depth straddles an edge: no normal there
  void Check() const;
};

/// Unit normals in the camera frame, facing the camera; NaN where none could be computed.
/// Pixels share normals (ComputeNormals gives every pixel its grid node's): each pixel holds
/// the index of its normal in a list of the distinct ones, which costs a third of a normal per
/// pixel to write and to read.
struct NormalImage {
  int width_px = 0;
  int height_px = 0;
  /// The distinct normals, NaN ones among them (a pixel without a normal points to one).
  std::vector<Eigen::Vector3f> shared_normals_in_camera;
  /// Per pixel, row-major: its normal's index in shared_normals_in_camera.
  std::vector<int32_t> normal_of_pixel;

  size_t size() const { return normal_of_pixel.size(); }
  /// Pixel i's normal (i = v * width_px + u).
  const Eigen::Vector3f& at(size_t i) const {
    return shared_normals_in_camera[static_cast<size_t>(normal_of_pixel[i])];
  }
  const Eigen::Vector3f& at(int u, int v) const {
    return at(static_cast<size_t>(v) * width_px + u);
  }
  bool valid(size_t i) const { return at(i).x() == at(i).x(); }
  bool valid(int u, int v) const { return valid(static_cast<size_t>(v) * width_px + u); }
};

/// The step a NormalParams with step_px = 0 uses for an image of this size.
int AutoNormalStep(int width_px, int height_px);
/// Grid spacing of ComputeNormals for tangent step k: k (the tangents span one node each way).
int NormalGridStride(int step_px);

/// n = T_u x T_v / |T_u x T_v| with the tangents T_u = P(u+k, v) - P(u-k, v) and
/// T_v = P(u, v+k) - P(u, v-k) (Eqs. 2-3), P the box mean of the valid points around a pixel
/// (separable running sums, O(1) per node), oriented towards the camera. The normals are
/// computed on a grid of s = NormalGridStride(k) pixels, the box mean sampled on the same grid
/// (its nodes within the smoothing radius, rounded up to a whole number of nodes: a (s^2)-th of
/// the pixels read), and each pixel takes its nearest node's normal where its depth agrees
/// with the node's mean.
NormalImage ComputeNormals(const OrganisedCloud& cloud, const NormalParams& params = {});
/// The same, each pixel's depth for the agreement read from `depth`, the image the cloud was
/// lifted from (LiftToCloud: a point's z is its pixel's depth, NaN where that is not above 0,
/// and neither agrees with any node): a quarter of the bytes the cloud's points take. Throws
/// std::invalid_argument where its size is not the cloud's.
NormalImage ComputeNormals(const OrganisedCloud& cloud,
                           const DepthImage& depth,
                           const NormalParams& params = {});

/// The same through PCL's IntegralImageNormalEstimation (AVERAGE_3D_GRADIENT), for comparison.
NormalImage ComputeNormalsPcl(const OrganisedCloud& cloud, const NormalParams& params = {});

}  // namespace forsense3d
