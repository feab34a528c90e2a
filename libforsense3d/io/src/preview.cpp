#include "forsense3d/io/preview.hpp"

#include <algorithm>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <vector>

#include "forsense3d/io/atomic_write.hpp"
#include "image_codec.hpp"

namespace forsense3d {

void WriteDepthPreviewPng(const DepthImage& depth, const std::string& path) {
  std::vector<float> valid;
  valid.reserve(depth.depth_m.size());
  for (float z : depth.depth_m)
    if (z > 0.0f) valid.push_back(z);
  float lo = 0.0f, hi = 1.0f;
  if (!valid.empty()) {
    const size_t i1 = valid.size() / 100, i99 = valid.size() - 1 - valid.size() / 100;
    std::nth_element(valid.begin(), valid.begin() + i1, valid.end());
    lo = valid[i1];
    std::nth_element(valid.begin(), valid.begin() + i99, valid.end());
    hi = std::max(valid[i99], lo + 1e-3f);
  }
  cv::Mat grey(depth.height_px, depth.width_px, CV_8UC1);
  for (int v = 0; v < depth.height_px; ++v)
    for (int u = 0; u < depth.width_px; ++u) {
      const float z = depth.at(u, v);
      const float t = std::clamp((z - lo) / (hi - lo), 0.0f, 1.0f);
      grey.at<uint8_t>(v, u) = static_cast<uint8_t>(1.0f + 254.0f * t);
    }
  cv::Mat colour;
  cv::applyColorMap(grey, colour, cv::COLORMAP_TURBO);
  for (int v = 0; v < depth.height_px; ++v)
    for (int u = 0; u < depth.width_px; ++u)
      if (!(depth.at(u, v) > 0.0f)) colour.at<cv::Vec3b>(v, u) = cv::Vec3b(0, 0, 0);
  std::string bytes;
  if (!detail::EncodePng(colour, -1, &bytes))
    throw std::runtime_error(path + ": PNG encoding failed");
  WriteFileAtomic(path, bytes);
}

}  // namespace forsense3d
