#pragma once
// Converting a capture or recording to another layout: one walk over its frames for every
// writer (capture folder, RealSense bag, Stray Scanner folder), with one policy for a frame that
// cannot be read.
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "forsense3d/io/capture.hpp"

namespace forsense3d {

/// What a capture or recording is converted to: a capture folder, a RealSense-SDK-layout ROS 1
/// bag, a Stray Scanner folder, a TUM RGB-D folder or a 3D Scanner App export.
enum class ConvertLayout { kCapture, kBag, kStray, kTum, kScanner3d };
const char* ToString(ConvertLayout layout);  ///< "capture", "bag", "stray", "tum", "scanner3d"
/// Throws std::invalid_argument listing the choices.
ConvertLayout ParseConvertLayout(const std::string& name);

/// One frame, read for a writer.
struct FrameForWriting {
  size_t index = 0;                 ///< in the capture's frames
  const FrameInfo* info = nullptr;  ///< the capture's frame
  DepthImage depth;
  std::optional<RgbImage> rgb;  ///< where asked for, and the frame's colour image reads
};

/// What a walk over a capture's frames wrote and left out.
struct FramesWritten {
  int written = 0;  ///< frames handed to the writer
  std::vector<std::string>
      skipped;  ///< frames left out: each one's depth could not be read, and why
  std::vector<std::string> colour_left_out;  ///< frames written without their colour image, and why
};

/// Reads each frame's depth (and its colour image, with `with_rgb`) and hands it to `write`, in
/// order. The one policy of every conversion: a frame whose depth cannot be read (CaptureError)
/// is left out and named in `skipped`, and the rest are still written; a colour image that
/// cannot be read leaves its frame without one, named in `colour_left_out`. `progress(done,
/// total)` after each frame. What `write` throws ends the walk.
FramesWritten ForEachReadableFrame(const Capture& capture,
                                   bool with_rgb,
                                   const std::function<void(const FrameForWriting&)>& write,
                                   const std::function<void(int, int)>& progress = {});

/// `capture` as a capture folder at `dir` (docs/capture-format.md: capture.json, depth/, rgb/
/// where it has colour, frames.csv with each frame's time, own gravity and pose, and its
/// truth.json), written atomically (replacing `dir` when `overwrite`). Frames follow
/// ForEachReadableFrame's policy; when none can be read nothing is written (written == 0).
/// Throws std::runtime_error or CaptureError naming the file when writing fails.
FramesWritten WriteCaptureFolder(const Capture& capture,
                                 const std::string& dir,
                                 bool overwrite,
                                 const std::function<void(int, int)>& progress = {});

}  // namespace forsense3d
