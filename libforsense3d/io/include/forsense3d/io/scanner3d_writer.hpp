// Writing a capture as a 3D Scanner App "All Data" export (the iPhone app's layout, which
// io/recording.hpp reads): what `convert --to scanner3d` writes, so that a synthetic iPhone
// walk-by, with GPS, is measured through the same reader as a real export.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>

#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/convert.hpp"

namespace forsense3d {

struct Scanner3dWriteParams {
  /// Each posed frame's GPS fix from its camera's position, the capture's world taken as x east
  /// and y north of this latitude and longitude (degrees; a synthetic walk's GPS, exact); none
  /// when not given.
  std::optional<std::array<double, 2>> gps_origin_deg;
  int colour_every = 3;  ///< a frame_NNNNN.jpg every this many frames, as the app writes them
};

struct Scanner3dWriteResult {
  FramesWritten frames;  ///< the depth frames written, and those left out (io/convert.hpp)
  int posed_frames = 0;  ///< of those written, with a pose in frame_NNNNN.json
  int gps_frames = 0;    ///< of those written, with a latitude and longitude
  /// ARKit's world (y up) from the capture's world (as StrayWriteResult's): the poses, and so
  /// every position measured from the folder, are in ARKit's world.
  Eigen::Matrix3d arkit_from_world = Eigen::Matrix3d::Identity();
};

/// Writes `capture` to `dir` (atomically; replacing it when `overwrite`), as the app exports
/// "All Data":
/// - depth_NNNNN.png (16-bit millimetres) and conf_NNNNN.png (2 where there is depth, 0 where
///   there is none) for every frame written, numbered from 0;
/// - frame_NNNNN.json: `intrinsics` (3x3, row-major) at the colour camera's size (the capture's
///   colour size where it has one, else 7.5 times a 256-wide depth map, else 4 times the
///   depth), `cameraPoseARFrame` (4x4 row-major camera-to-world in ARKit's axes) where the
///   frame has a pose, `time`, `frame_index`, and `latitude`, `longitude`, `altitude` and
///   `horizontalAccuracy` with params.gps_origin_deg;
/// - frame_NNNNN.jpg every params.colour_every frames at the colour size: the capture's colour
///   image where its size matches, else a black one (the reader takes the colour size from it);
/// - info.json: the frame count, the sensor text, and the first fix as gpsLatitude and
///   gpsLongitude.
/// Frames follow ForEachReadableFrame's policy. Throws std::runtime_error naming the file on
/// failure, CaptureError when no frame can be read.
Scanner3dWriteResult WriteScanner3dFolder(const Capture& capture,
                                          const std::string& dir,
                                          bool overwrite,
                                          const Scanner3dWriteParams& params = {});

}  // namespace forsense3d
