// Quick-look pictures of depth frames.
#pragma once

#include <string>

#include "forsense3d/core/camera.hpp"

namespace forsense3d {

/// Writes `depth` as an 8-bit colour PNG (turbo colour map from the 1st to the 99th percentile
/// of valid depths, near = blue; no data = black), atomically. Throws std::runtime_error.
void WriteDepthPreviewPng(const DepthImage& depth, const std::string& path);

}  // namespace forsense3d
