// PCL's integral-image normals on the same organised cloud, for comparison with ComputeNormals.
// PCL instantiated here from its headers: only libpcl_common is needed at run time (see
// measure/src/ground_plane.cpp).
#define PCL_NO_PRECOMPILE
#include <pcl/features/integral_image_normal.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <limits>

#include "forsense3d/measure/normals.hpp"

namespace forsense3d {

NormalImage ComputeNormalsPcl(const OrganisedCloud& cloud, const NormalParams& params) {
  params.Check();
  const int w = cloud.width_px, h = cloud.height_px;
  const int k = params.step_px > 0 ? params.step_px : AutoNormalStep(w, h);
  const int r = params.smooth_radius_px > 0 ? params.smooth_radius_px : k;
  pcl::PointCloud<pcl::PointXYZ>::Ptr in(new pcl::PointCloud<pcl::PointXYZ>);
  in->width = static_cast<uint32_t>(w);
  in->height = static_cast<uint32_t>(h);
  in->is_dense = false;
  in->points.resize(static_cast<size_t>(w) * h);
  for (size_t i = 0; i < in->points.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points_in_camera[i];
    in->points[i].x = p.x();
    in->points[i].y = p.y();
    in->points[i].z = p.z();
  }
  pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setNormalEstimationMethod(ne.AVERAGE_3D_GRADIENT);
  ne.setMaxDepthChangeFactor(static_cast<float>(params.max_relative_spread));
  ne.setNormalSmoothingSize(static_cast<float>(k + r));
  ne.setInputCloud(in);
  pcl::PointCloud<pcl::Normal> normals;
  ne.compute(normals);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  NormalImage out;
  out.width_px = w;
  out.height_px = h;
  // One normal per pixel, and the NaN one (index 0) for the pixels without.
  out.shared_normals_in_camera.assign(1, Eigen::Vector3f(nan, nan, nan));
  out.normal_of_pixel.assign(static_cast<size_t>(w) * h, 0);
  for (size_t i = 0; i < normals.points.size(); ++i) {
    const pcl::Normal& n = normals.points[i];
    if (!std::isfinite(n.normal_x) || !cloud.points_in_camera[i].allFinite()) continue;
    Eigen::Vector3f v(n.normal_x, n.normal_y, n.normal_z);
    if (v.dot(cloud.points_in_camera[i]) > 0.0f) v = -v;
    out.normal_of_pixel[i] = static_cast<int32_t>(out.shared_normals_in_camera.size());
    out.shared_normals_in_camera.push_back(v.normalized());
  }
  return out;
}

}  // namespace forsense3d
