// The recording readers behind OpenRecording (private to io/).
#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "forsense3d/io/recording.hpp"

namespace forsense3d::detail {

/// Indices 0..n-1 that `options` pick (first_frame, end_frame, every).
std::vector<size_t> PickedFrames(size_t n, const RecordingOptions& options);

/// A frame name from its index in the recording: six digits, zero-padded.
std::string FrameName(size_t index);

Capture OpenRos1BagRecording(const std::string& path, const RecordingOptions& options);
/// ARKit's camera (x right, y up, z back) against this project's (x right, y down, z
/// forward): the same matrix both ways. The Stray Scanner reader and writer share it.
inline const Eigen::Matrix3d& ArkitFromCamera() {
  static const Eigen::Matrix3d m = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  return m;
}

/// Gravity (down, unit) in the camera frame of a pose in ARKit's world, whose y is up: its -y
/// seen from the camera. Both iPhone readers take it from their poses.
inline Eigen::Vector3d ArkitGravityInCamera(const Eigen::Matrix3d& world_from_camera) {
  return world_from_camera.transpose() * Eigen::Vector3d(0.0, -1.0, 0.0);
}

Capture OpenStrayScannerRecording(const std::string& dir, const RecordingOptions& options);
Capture OpenTumRecording(const std::string& dir, const RecordingOptions& options);
Capture OpenScanner3dRecording(const std::string& dir, const RecordingOptions& options);

/// The intrinsics (fx, fy, cx, cy) of a TUM folder without an intrinsics file, by its name:
/// TUM's calibration of the camera it names (rgbd_dataset_freiburg1_..., 2 or 3), else TUM's
/// default for its 640x480 sequences (`*named` false); nullopt for images of another size.
/// `*camera` names where they come from. The reader and the writer share it.
std::optional<std::array<double, 4>> TumPublishedIntrinsics(
    const std::string& folder_name, int width_px, int height_px, bool* named, std::string* camera);

/// The Kinect's accelerometer reads the reaction to gravity (up) in the sensor's axes: x to
/// the camera's left, y up, z forward. Down in this project's camera frame (x right, y down,
/// z forward) is -(-ax, -ay, az) = (ax, ay, -az); the same map takes down back to a reading
/// (up to its length). The TUM reader and writer share it.
inline Eigen::Vector3d TumDownFromAccelerometer(const Eigen::Vector3d& a) {
  return {a.x(), a.y(), -a.z()};
}
Capture OpenRosbag2Recording(const std::string& input, const RecordingOptions& options);
/// MCAP `files` (one file, or a rosbag2 folder's) as the recording `input`.
Capture OpenMcapRecording(const std::string& input,
                          const std::vector<std::string>& files,
                          const RecordingOptions& options);

/// Whether a path a recording names (metadata.yaml's files, TUM's depth.txt) stays inside its
/// folder: relative, and no ".." that climbs out of it once normalised. Paths from a file are
/// never trusted to point elsewhere.
inline bool StaysInsideFolder(const std::string& relative) {
  const std::filesystem::path p(relative);
  if (relative.empty() || p.is_absolute() || p.has_root_name() || p.has_root_directory())
    return false;
  const std::filesystem::path n = p.lexically_normal();
  return !n.empty() && *n.begin() != "..";
}

}  // namespace forsense3d::detail
