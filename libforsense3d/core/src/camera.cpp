#include "forsense3d/core/camera.hpp"

#include <cmath>
#include <stdexcept>

namespace forsense3d {

void Intrinsics::Check() const {
  if (width_px <= 0) throw std::invalid_argument("intrinsics: width must be positive");
  if (height_px <= 0) throw std::invalid_argument("intrinsics: height must be positive");
  if (!std::isfinite(fx_px) || fx_px <= 0.0)
    throw std::invalid_argument("intrinsics: fx must be finite and positive");
  if (!std::isfinite(fy_px) || fy_px <= 0.0)
    throw std::invalid_argument("intrinsics: fy must be finite and positive");
  if (!std::isfinite(cx_px)) throw std::invalid_argument("intrinsics: cx must be finite");
  if (!std::isfinite(cy_px)) throw std::invalid_argument("intrinsics: cy must be finite");
}

Intrinsics Intrinsics::Scaled(double factor) const {
  Intrinsics k = *this;
  k.width_px = static_cast<int>(std::lround(width_px * factor));
  k.height_px = static_cast<int>(std::lround(height_px * factor));
  k.fx_px = fx_px * factor;
  k.fy_px = fy_px * factor;
  // Pixel centres sit at integer coordinates: the edge at -0.5 maps to -0.5.
  k.cx_px = (cx_px + 0.5) * factor - 0.5;
  k.cy_px = (cy_px + 0.5) * factor - 0.5;
  return k;
}

bool Intrinsics::operator==(const Intrinsics& o) const {
  return width_px == o.width_px && height_px == o.height_px && fx_px == o.fx_px &&
         fy_px == o.fy_px && cx_px == o.cx_px && cy_px == o.cy_px;
}

DepthImage::DepthImage(int width, int height, float fill_m)
    : width_px(width),
      height_px(height),
      depth_m(static_cast<size_t>(width) * static_cast<size_t>(height), fill_m) {}

int DepthImage::NumValid() const {
  int n = 0;
  for (float z : depth_m) n += z > 0.0f ? 1 : 0;
  return n;
}

}  // namespace forsense3d
