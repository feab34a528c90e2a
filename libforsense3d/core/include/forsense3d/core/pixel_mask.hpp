// A binary image over a frame's pixels: the trunk and ground regions, and what refines them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace forsense3d {

/// A binary image, row-major; 1 = in the region.
struct PixelMask {
  int width_px = 0;
  int height_px = 0;
  std::vector<uint8_t> data;

  PixelMask() = default;
  PixelMask(int w, int h) : width_px(w), height_px(h), data(static_cast<size_t>(w) * h, 0) {}
  bool at(int u, int v) const { return data[static_cast<size_t>(v) * width_px + u] != 0; }
  bool empty() const { return data.empty(); }
  /// Pixels in the region.
  int Count() const {
    int n = 0;
    for (uint8_t b : data) n += b != 0;
    return n;
  }
};

}  // namespace forsense3d
