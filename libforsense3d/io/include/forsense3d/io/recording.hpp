// Recordings in: a capture folder, or what the devices record (docs/recordings.md), opened as a
// Capture whose frames are read from the recording (Capture::source). Everything the method
// needs comes from the recording itself: intrinsics and depth units from its messages, gravity
// from its accelerometer, camera poses from its odometry; nothing from a sensor's name.
#pragma once

#include <array>
#include <optional>
#include <string>

#include "forsense3d/io/capture.hpp"

namespace forsense3d {

/// RecordingFormat (io/capture.hpp): "capture", "bag", "stray", "tum", "rosbag2", "mcap"
const char* ToString(RecordingFormat format);
/// One of those names; throws std::invalid_argument listing them otherwise.
RecordingFormat ParseRecordingFormat(const std::string& name);

struct RecordingOptions {
  std::optional<RecordingFormat> format;  ///< detected from the path when not given
  /// Frames first_frame .. end_frame - 1 of the recording's depth frames (end_frame < 0: to the
  /// end), every `every`-th of them.
  int first_frame = 0;
  int end_frame = -1;
  int every = 1;
  /// Accelerometer samples within this of a frame's time are averaged for its gravity.
  double gravity_window_s = 0.1;
  /// ROS recordings: a depth frame takes the colour image nearest in time within this (the
  /// streams are recorded apart; a colour image farther off shows another moment).
  double colour_within_s = 0.02;
  /// Stray Scanner: keep the depth of pixels whose confidence is low (0); dropped by default.
  bool keep_low_confidence = false;
  /// ROS 1 bags, MCAP and rosbag2 files: the decompressed bytes one file may cost (0: 64 times
  /// its size plus 1 GiB) and the most messages it lists (0: 50 million).
  uint64_t max_decompressed_bytes = 0;
  uint64_t max_messages = 0;
  /// Any recording: the depth stream's fx, fy, cx, cy (pixels, at the depth image's size) in
  /// place of what the recording states or lacks (`--intrinsics`).
  std::optional<std::array<double, 4>> depth_intrinsics;
  void Check() const;  ///< throws std::invalid_argument naming the bad field
};

/// "fx,fy,cx,cy" (four numbers, commas or spaces between them) into
/// options.depth_intrinsics. Throws std::invalid_argument saying what is wrong.
void ParseIntrinsics(const std::string& text, RecordingOptions* options);

/// The format of `path`: a folder with odometry.csv or camera_matrix.csv and depth/ is a Stray
/// Scanner folder, one with depth.txt a TUM folder, one with metadata.yaml or .db3 files a
/// rosbag2 folder, any other folder a capture; a file starting with "#ROSBAG V2.0" a ROS 1
/// bag, an SQLite file a rosbag2 .db3, one with the MCAP magic an MCAP file. Throws CaptureError
/// naming the path when it does not exist or is none of these.
RecordingFormat DetectRecordingFormat(const std::string& path);

/// Opens `path` as options.format (or as detected) and picks the frames options ask for. A
/// recording file's ground truth, when it has one, is PATH.truth.json (io/truth.hpp).
/// Throws CaptureError naming the file and what is wrong when the recording cannot give a
/// capture (no depth stream, no camera info); damage after the recording's start is listed in
/// Capture::warnings, with every frame before it still readable.
Capture OpenRecording(const std::string& path, const RecordingOptions& options = {});

/// Parses "A:B" (either side may be empty) into options.first_frame / end_frame. Throws
/// std::invalid_argument saying what is wrong.
void ParseFrameRange(const std::string& range, RecordingOptions* options);

}  // namespace forsense3d
