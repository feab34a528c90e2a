// Writing a capture as a TUM RGB-D folder (the layout of TUM's published sequences, which
// io/recording.hpp reads): what `convert --to tum` writes, so that a capture is measured
// through the same reader as a published sequence.
#pragma once

#include <string>

#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/convert.hpp"

namespace forsense3d {

struct TumWriteResult {
  FramesWritten frames;      ///< the depth frames written, and those left out (io/convert.hpp)
  int posed_frames = 0;      ///< of those written, with a line in groundtruth.txt
  int gravity_frames = 0;    ///< of those written, with a sample in accelerometer.txt
  int colour_frames = 0;     ///< of those written, with a colour image in rgb/
  bool calibration = false;  ///< calibration.txt written (intrinsics TUM's lookup would miss)
};

/// Writes `capture` to `dir` (atomically; replacing it when `overwrite`), as TUM publishes a
/// sequence:
/// - depth/T.png: 16-bit, 5000 units per metre (depth beyond 13.1 m, which the format cannot
///   hold, as no data), listed in depth.txt with each frame's time T (its timestamp, else
///   frame number / 30 s);
/// - rgb/T.png and rgb.txt: the colour images, where the capture's colour is registered to
///   the depth view at its size (TUM's depth is registered to its colour camera);
/// - groundtruth.txt: each posed frame's "T tx ty tz qx qy qz qw" (the camera's optical frame
///   in the capture's world);
/// - accelerometer.txt: each frame with gravity, one sample "T ax ay az" at 9.81 m/s^2 in the
///   Kinect's axes (x left, y up, z forward: the reaction to gravity);
/// - calibration.txt ("fx fy cx cy") only where the reader would not find the intrinsics from
///   the folder's name (a freiburg1, 2 or 3 camera, else TUM's 640x480 default).
/// Frames follow ForEachReadableFrame's policy. Throws std::runtime_error naming the file on
/// failure, CaptureError when no frame can be read.
TumWriteResult WriteTumFolder(const Capture& capture, const std::string& dir, bool overwrite);

}  // namespace forsense3d
