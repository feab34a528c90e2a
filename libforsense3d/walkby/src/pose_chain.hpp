// Camera poses composed and inverted, kept orthonormal: what the odometry chains (private to
// the walkby layer: odometry.cpp and the module's odometry_icp.cpp).
#pragma once

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include "forsense3d/core/camera.hpp"

namespace forsense3d::detail {

/// The rotation nearest `r` (its SVD's U V^T): ICP's results and long chains of products
/// drift off orthonormal, and inverses by transposition would amplify it.
inline Eigen::Matrix3d Orthonormal(const Eigen::Matrix3d& r) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d q = svd.matrixU() * svd.matrixV().transpose();
  if (q.determinant() < 0.0) {
    Eigen::Matrix3d u = svd.matrixU();
    u.col(2) = -u.col(2);
    q = u * svd.matrixV().transpose();
  }
  return q;
}

inline CameraPoseInWorld Compose(const CameraPoseInWorld& a, const CameraPoseInWorld& b) {
  CameraPoseInWorld c;
  c.rotation = Orthonormal(a.rotation * b.rotation);
  c.position_m = a.rotation * b.position_m + a.position_m;
  return c;
}

inline CameraPoseInWorld Inverse(const CameraPoseInWorld& a) {
  CameraPoseInWorld c;
  c.rotation = a.rotation.transpose();
  c.position_m = -(c.rotation * a.position_m);
  return c;
}

}  // namespace forsense3d::detail
