// A binary image over a frame's pixels: the trunk and ground regions, and what refines them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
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
    // Counted in runs of 255 bytes into a byte (which then cannot overflow): the loop
    // vectorises on bytes, not on the ints a count of each byte would widen them to.
    const uint8_t* const p = data.data();
    const size_t size = data.size();
    size_t n = 0;
    for (size_t i = 0; i < size;) {
      const size_t end = size - i > 255 ? i + 255 : size;
      uint8_t run = 0;
      for (; i < end; ++i) run = static_cast<uint8_t>(run + (p[i] != 0));
      n += run;
    }
    return static_cast<int>(n);
  }
};

/// The first non-zero byte of [begin, end), or end: a region is a small part of a frame, so
/// eight zero bytes are skipped at once.
inline const uint8_t* FirstSet(const uint8_t* begin, const uint8_t* end) {
  const uint8_t* p = begin;
  for (uint64_t eight = 0; end - p >= 8; p += 8) {
    std::memcpy(&eight, p, sizeof eight);
    if (eight != 0) break;
  }
  while (p < end && !*p) ++p;
  return p;
}

}  // namespace forsense3d
