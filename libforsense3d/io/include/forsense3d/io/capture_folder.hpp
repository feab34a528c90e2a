// The forsense3d capture format (docs/capture-format.md): opening and validating one (writing:
// io/capture_writer.hpp; the frames read: io/capture.hpp).
//
//   <capture>/capture.json          sensor, depth intrinsics and scale, optional rgb, gravity
//   <capture>/depth/<frame>.png     16-bit single-channel; value * depth_scale = z-depth (m);
//                                   0 = none
//   <capture>/rgb/<frame>.png|jpg   optional colour image with the same frame name
//   <capture>/frames.csv            optional: frame,timestamp_s,gravity_x,gravity_y,gravity_z
//   <capture>/truth.json            optional ground truth (io/truth.hpp)
#pragma once

#include <string>

#include "forsense3d/io/capture.hpp"

namespace forsense3d {

inline constexpr const char* kCaptureFormat = "forsense3d-capture/1";

/// Opens `dir`, parses capture.json (and frames.csv) and lists the frames. Throws CaptureError
/// on a missing or malformed capture.json, bad intrinsics, a missing or empty depth folder, or a
/// malformed frames.csv. Frame images are not decoded here.
Capture OpenCapture(const std::string& dir);

}  // namespace forsense3d
