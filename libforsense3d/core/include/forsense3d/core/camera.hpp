// Pinhole intrinsics, depth images and the pixel <-> point maps of the camera frame.
//
// Camera frame: OpenCV's (x right, y down, z forward), metres. Pixel (u, v) = (column, row);
// integer pixel coordinates are pixel centres. Depth is z-depth along the optical axis.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace forsense3d {

/// Pinhole intrinsics of one image stream.
/// A camera's pose in a world frame (odometry, SLAM or a synthetic scene): a point p_c in the
/// camera frame (x right, y down, z forward) lies at rotation * p_c + position_m in the world.
struct CameraPoseInWorld {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< world_from_camera's rotation
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();    ///< the camera centre in the world
};

struct Intrinsics {
  int width_px = 0;    ///< image width
  int height_px = 0;   ///< image height
  double fx_px = 0.0;  ///< focal length along u
  double fy_px = 0.0;  ///< focal length along v
  double cx_px = 0.0;  ///< principal point, u
  double cy_px = 0.0;  ///< principal point, v

  /// Throws std::invalid_argument naming the first bad field (non-positive size, non-finite
  /// or non-positive focal length, non-finite principal point).
  void Check() const;
  /// The same camera with the image scaled by `factor` along both axes (pixel centres kept).
  Intrinsics Scaled(double factor) const;
  bool operator==(const Intrinsics& other) const;
};

/// A z-depth image in metres, row-major; 0 marks "no data".
struct DepthImage {
  int width_px = 0;
  int height_px = 0;
  std::vector<float> depth_m;  ///< width_px * height_px values, row-major

  DepthImage() = default;
  DepthImage(int width, int height, float fill_m = 0.0f);

  float at(int u, int v) const { return depth_m[static_cast<size_t>(v) * width_px + u]; }
  float& at(int u, int v) { return depth_m[static_cast<size_t>(v) * width_px + u]; }
  bool valid(int u, int v) const { return at(u, v) > 0.0f; }
  bool empty() const { return depth_m.empty(); }
  int NumValid() const;
};

/// An 8-bit colour image, row-major, three bytes per pixel in R, G, B order.
struct RgbImage {
  int width_px = 0;
  int height_px = 0;
  std::vector<uint8_t> rgb;

  RgbImage() = default;
  RgbImage(int w, int h) : width_px(w), height_px(h), rgb(static_cast<size_t>(w) * h * 3, 0) {}
  const uint8_t* at(int u, int v) const {
    return &rgb[(static_cast<size_t>(v) * width_px + u) * 3];
  }
  uint8_t* at(int u, int v) { return &rgb[(static_cast<size_t>(v) * width_px + u) * 3]; }
  bool empty() const { return rgb.empty(); }
};

/// Camera-frame point of pixel (u, v) at z-depth z (pinhole model; Eq. 1 of
/// Xiang et al. 2025, inverted).
inline Eigen::Vector3d Deproject(const Intrinsics& k, double u_px, double v_px, double z_m) {
  return {(u_px - k.cx_px) * z_m / k.fx_px, (v_px - k.cy_px) * z_m / k.fy_px, z_m};
}

/// Pixel coordinates of a camera-frame point (z must be positive).
inline Eigen::Vector2d Project(const Intrinsics& k, const Eigen::Vector3d& p_in_camera) {
  return {k.fx_px * p_in_camera.x() / p_in_camera.z() + k.cx_px,
          k.fy_px * p_in_camera.y() / p_in_camera.z() + k.cy_px};
}

/// The pixel of stream `to` on the ray through pixel (u, v) of stream `from`, for two streams
/// that share a viewpoint (an rgb stream registered to the depth stream): u' = cx' + fx' (u -
/// cx) / fx, likewise v.
inline Eigen::Vector2d MapPixel(const Intrinsics& from, const Intrinsics& to, double u, double v) {
  return {to.cx_px + to.fx_px * (u - from.cx_px) / from.fx_px,
          to.cy_px + to.fy_px * (v - from.cy_px) / from.fy_px};
}

/// Direction of the ray through pixel (u, v), scaled so that its z component is 1: the ray
/// parameter along it is then the z-depth.
inline Eigen::Vector3d PixelRay(const Intrinsics& k, double u_px, double v_px) {
  return {(u_px - k.cx_px) / k.fx_px, (v_px - k.cy_px) / k.fy_px, 1.0};
}

}  // namespace forsense3d
