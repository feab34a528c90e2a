// Writing the forsense3d capture format (docs/capture-format.md), atomically.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>

#include "forsense3d/core/camera.hpp"
#include "forsense3d/io/capture.hpp"

namespace forsense3d {

/// One frame to write.
struct FrameToWrite {
  std::string name;
  const DepthImage* depth = nullptr;  ///< metres; 0 = no data
  std::optional<double> timestamp_s;
  std::optional<Eigen::Vector3d> gravity_in_camera;
  std::optional<CameraPoseInWorld> world_from_camera;
};

/// Writes a capture atomically: everything goes into a hidden sibling folder, which replaces
/// `dir` only when Commit() succeeds. Without Commit() the partial folder is removed.
class CaptureWriter {
 public:
  /// Throws std::runtime_error when `dir` exists and is not empty and `overwrite` is false.
  CaptureWriter(std::string dir, CaptureInfo info, bool overwrite = false);
  ~CaptureWriter();
  CaptureWriter(const CaptureWriter&) = delete;
  CaptureWriter& operator=(const CaptureWriter&) = delete;

  /// Writes depth/<name>.png (depth rounded to the capture's depth_scale; values that do not fit
  /// in 16 bits become 0 = no data).
  void AddFrame(const FrameToWrite& frame);
  /// Writes rgb/<name>.png (the capture must have rgb intrinsics of the image's size).
  void AddRgbFrame(const std::string& name, const RgbImage& image);
  /// Adds a text file at `relative_name` inside the capture (truth.json, scene.json, ...).
  void AddTextFile(const std::string& relative_name, const std::string& text);
  /// Writes capture.json and frames.csv, then moves the folder into place.
  void Commit();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace forsense3d
