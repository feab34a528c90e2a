// The depth of the iPhone apps' folders (private to io/): Stray Scanner's and 3D Scanner App's
// exports both hold ARKit's LiDAR depth in millimetres with its confidence, and intrinsics at
// the colour camera's size.
#pragma once

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "forsense3d/io/capture.hpp"

namespace forsense3d::detail {

/// A .npy array of uint16 (millimetres) or float32/float64 (metres), 2-D, C order.
DepthImage ReadNpyDepth(const std::string& file);

/// Frames from files: 16-bit PNG millimetres (or .npy), each with its confidence map (ARKit's
/// 0 low, 1 medium, 2 high; pixels below `min_confidence` dropped) and colour image (PNG or
/// JPEG at colour_width_px x colour_height_px), "" where a frame has none.
class ArkitDepthSource : public FrameSource {
 public:
  std::vector<std::string> depth_files, confidence_files, colour_files;
  int min_confidence = 1;  ///< keep pixels at or above this
  int colour_width_px = 0, colour_height_px = 0;
  DepthImage ReadDepth(size_t i) const override;
  RgbImage ReadRgb(size_t i) const override;
};

/// The depth map's intrinsics: the colour camera's `k` (fx fy cx cy) scaled to the depth map's
/// `dw` x `dh` by the colour frames' width `rgb_w` (0 when unknown: then twice the principal
/// point), pixel centres kept (u_depth + 0.5 = s (u_rgb + 0.5)). `*scale` is s. Throws
/// CaptureError naming `dir` when they are not valid.
Intrinsics ArkitDepthIntrinsics(const std::array<double, 4>& k,
                                int dw,
                                int dh,
                                int rgb_w,
                                const std::string& dir,
                                double* scale);

/// The colour camera an iPhone layout's writer gives a capture: its size (the capture's colour
/// size where it has one, else 7.5 times a 256-wide depth map, else 4 times the depth) and the
/// depth intrinsics scaled to it (u_depth + 0.5 = s (u_rgb + 0.5)), exactly as
/// ArkitDepthIntrinsics scales them back; `fits` when the capture's colour frames have that size.
struct ArkitColourCamera {
  int width_px = 0, height_px = 0;
  std::array<double, 4> k{};  ///< fx fy cx cy at the colour size
  bool fits = false;
};
ArkitColourCamera ArkitColourCameraFor(const CaptureInfo& info);

/// A depth frame as the apps write it: 16-bit millimetres (0 where there is no depth or it
/// exceeds 65.535 m) and its confidence map (2, high, where there is depth; 0 elsewhere).
void ArkitDepthPngs(const DepthImage& depth, cv::Mat* millimetres, cv::Mat* confidence);

/// ARKit's world (y up) from the capture's world: the rotation that takes the capture's up
/// (against its posed frames' gravity) to +y; the identity where no posed frame has gravity.
/// The Stray Scanner and 3D Scanner App writers turn the poses by it.
Eigen::Matrix3d ArkitFromWorld(const Capture& capture);

}  // namespace forsense3d::detail
