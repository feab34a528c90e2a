// Writing a capture as a Stray Scanner folder (the iPhone app's layout, which io/recording.hpp
// reads): what `convert --to stray` writes, so that a synthetic iPhone walk-by is measured
// through the same reader as a real recording.
#pragma once

#include <Eigen/Core>
#include <string>

#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/convert.hpp"

namespace forsense3d {

struct StrayWriteResult {
  FramesWritten frames;  ///< the depth frames written, and those left out (io/convert.hpp)
  int posed_frames = 0;  ///< of those written, with a row in odometry.csv
  /// ARKit's world (y up) from the capture's world: the rotation that takes the capture's up
  /// (against its gravity) to +y; the poses, and so every position measured from the folder,
  /// are in ARKit's world.
  Eigen::Matrix3d arkit_from_world = Eigen::Matrix3d::Identity();
};

/// Writes `capture` to `dir` (atomically; replacing it when `overwrite`):
/// - depth/NNNNNN.png: 16-bit millimetres, confidence/NNNNNN.png: 2 where there is depth, 0
///   where there is none;
/// - camera_matrix.csv: the intrinsics at the colour camera's size (the capture's rgb size
///   where it has one, else 7.5 times a 256-wide depth map, else 4 times the depth), and
///   rgb.mp4 at that size (the capture's colour frames where their size matches, else black
///   frames), as the app records them and the reader scales them back;
/// - odometry.csv: each posed frame's time and camera pose in ARKit's world and camera axes.
/// Frames follow ForEachReadableFrame's policy (one that cannot be read is left out, the rest
/// numbered in order). Throws std::runtime_error naming the file on failure, CaptureError when
/// no frame can be read.
StrayWriteResult WriteStrayScannerFolder(const Capture& capture,
                                         const std::string& dir,
                                         bool overwrite);

}  // namespace forsense3d
