// A capture: the frames of one recording, whatever it was read from (a capture folder:
// io/capture_folder.hpp; a recording: io/recording.hpp), its intrinsics and gravity, and its
// depth frames read to metres with the no-data codes dropped.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "forsense3d/core/camera.hpp"

namespace forsense3d {

/// A problem with a capture on disk: names the file and says what is wrong with it.
class CaptureError : public std::runtime_error {
 public:
  CaptureError(std::string file, std::string problem);
  const std::string& file() const { return file_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string file_;
  std::string problem_;
};

/// Contents of capture.json.
/// The device a recording names (a RealSense SDK bag's /device_N/info records): informative
/// only, never interpreted. An empty field was not recorded.
struct DeviceInfo {
  std::string name;                                          ///< e.g. "Intel RealSense D435"
  std::string serial_number;                                 ///< e.g. "728612070259"
  std::string firmware_version;                              ///< e.g. "05.09.14.00"
  std::vector<std::pair<std::string, std::string>> records;  ///< every key and value, in order
  bool empty() const { return records.empty(); }
};

struct CaptureInfo {
  std::string sensor;             ///< free text; informative only, never interpreted
  Intrinsics depth;               ///< depth stream intrinsics
  double depth_scale_m = 0.001;   ///< metres per depth PNG unit
  std::optional<Intrinsics> rgb;  ///< colour stream intrinsics, registered to the depth view
  std::optional<Eigen::Vector3d> gravity_in_camera;  ///< unit vector pointing down, camera frame
  /// The depth stream's maximum range as the recording states it (capture.json's
  /// depth.max_range_m, a RealSense SDK bag's "Max Distance" option); 0 when it states none,
  /// and kDefaultMaxRangeM applies. Depth beyond it is no data (ReadDepthFrame).
  double max_range_m = 0.0;
  DeviceInfo device;  ///< what the recording says of its device; informative only
};

/// The maximum range where a recording states none: no depth camera forsense3d reads measures
/// a stem beyond it (time-of-flight phones 4-5 m, the D455 some 20 m at most), and the 16-bit
/// codes above it (65.535 m at 1 mm units) are recorders' and filters' no-data values.
inline constexpr double kDefaultMaxRangeM = 20.0;

/// The 16-bit depth code that is no data in every format read (the saturated value).
inline constexpr uint16_t kSaturatedDepthCode = 65535;

/// Pixels ReadDepthFrame took as no data, beyond the zeros.
struct DepthDrops {
  long saturated = 0;     ///< kSaturatedDepthCode (or its value in metres, from a recording)
  long beyond_range = 0;  ///< beyond the recording's maximum range (kDefaultMaxRangeM if none)
  long not_finite = 0;    ///< NaN or infinite (float depth images)
  long total() const { return saturated + beyond_range + not_finite; }
};

/// One fix of a GPS track, on the recording's clock (FrameInfo::timestamp_s).
struct GpsFix {
  double timestamp_s = 0.0;
  double latitude_deg = 0.0, longitude_deg = 0.0;  ///< WGS 84
};

/// Where a frame's gravity direction came from.
enum class GravitySource { kFrame, kCapture, kNone };
const char* ToString(GravitySource source);

/// One frame of a capture as listed on disk.
struct FrameInfo {
  std::string name;                   ///< file name without extension, e.g. "000012"
  std::string depth_path;             ///< absolute or capture-relative path of the depth PNG
  std::string rgb_path;               ///< colour image path; empty when the frame has none
  std::optional<double> timestamp_s;  ///< from frames.csv
  std::optional<Eigen::Vector3d> gravity_in_camera;    ///< from frames.csv; overrides the capture's
  std::optional<CameraPoseInWorld> world_from_camera;  ///< from frames.csv, when it has poses
  /// world_from_camera was estimated from the depth frames (walkby/odometry.hpp), not
  /// recorded: its world is the first frame's camera frame, and it drifts.
  bool pose_from_odometry = false;
};

/// Where a capture's frames come from when they are not PNG files in a capture folder: a
/// recording opened by OpenRecording (io/recording.hpp). Safe to call from several threads.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// Frame `index` (of Capture::frames) in metres. Throws CaptureError naming the file and the
  /// record, byte offset or row.
  virtual DepthImage ReadDepth(size_t index) const = 0;
  /// Its colour image; throws CaptureError when there is none or it cannot be decoded.
  virtual RgbImage ReadRgb(size_t index) const;
  /// Its gravity (camera frame, pointing down) where the recording gives one that is read only
  /// when asked for (a ROS recording's accelerometer); nullopt otherwise.
  virtual std::optional<Eigen::Vector3d> Gravity(size_t index) const;
};

/// What a capture is read from (io/recording.hpp opens each).
enum class RecordingFormat {
  kCapture,       ///< a forsense3d capture folder (docs/capture-format.md)
  kRos1Bag,       ///< a ROS 1 bag: the RealSense SDK / Viewer layout or realsense-ros
  kStrayScanner,  ///< an iPhone Stray Scanner folder (depth/, odometry.csv, camera_matrix.csv)
  kTum,           ///< a TUM RGB-D folder (depth.txt, 16-bit PNGs at 5000 per metre)
  kRosbag2,       ///< a rosbag2 folder (metadata.yaml with .db3 or .mcap files), or a .db3 file
  kMcap,          ///< an MCAP file (ROS 2 messages in CDR)
  kScanner3d,     ///< a 3D Scanner App "All Data" export (frame_NNNNN.json, depth_NNNNN.png)
};

/// How a rosbag2 recording stores its messages.
enum class Rosbag2Storage { kNone, kSqlite3, kMcap };

/// An opened, validated capture. Frames are in lexical order of their file names.
struct Capture {
  std::string root;
  CaptureInfo info;
  std::vector<FrameInfo> frames;
  std::string truth_path;  ///< path of truth.json; empty when there is none
  RecordingFormat format = RecordingFormat::kCapture;
  Rosbag2Storage storage = Rosbag2Storage::kNone;  ///< a rosbag2 recording's storage
  /// The recording's reader; null for a capture folder (frames are its PNG files).
  std::shared_ptr<const FrameSource> source;
  /// What the recording holds, a line each (for `info`): its streams, and what was skipped.
  std::vector<std::string> streams;
  std::vector<std::string> warnings;  ///< damage found while opening, each naming where
  /// The recording's own GPS fixes (a 3D Scanner App export's, per frame), on its clock; a
  /// walk-by places its trees on the Earth with them when given no --origin or --gps.
  std::vector<GpsFix> gps_track;

  /// The gravity of frame `index`: the frame's own (frames.csv, or the recording's: FrameInfo,
  /// then FrameSource::Gravity), then the capture's (capture.json).
  std::optional<Eigen::Vector3d> Gravity(size_t index, GravitySource* origin = nullptr) const;
};

/// The capture's format in words, as `info` prints it and the results database records it:
/// "capture", "ROS 1 bag", "rosbag2 (sqlite3)", "rosbag2 (MCAP)", "MCAP", "Stray Scanner
/// folder", "TUM RGB-D folder", "3D Scanner App folder".
std::string FormatDescription(const Capture& capture);

/// Decodes and validates frame `index` to metres (from the recording through Capture::source
/// when there is one). Throws CaptureError naming the PNG (or the recording and its record)
/// when it is unreadable, not 16-bit single-channel, or not of the size capture.json (the
/// camera info) gives. The saturated code (65535), depth beyond the maximum range
/// (CaptureInfo::max_range_m, else kDefaultMaxRangeM) and non-finite values read as 0 (no
/// data); `drops`, when given, counts them.
DepthImage ReadDepthFrame(const Capture& capture, size_t index, DepthDrops* drops = nullptr);

/// Decodes frame `index`'s colour image. Throws CaptureError naming the file when there is
/// none, it is unreadable, or its size differs from capture.json's rgb intrinsics.
RgbImage ReadRgbFrame(const Capture& capture, size_t index);

/// Checks frame `index`'s PNG header (signature, size, bit depth, colour type) without decoding
/// (a recording's frame is decoded). Throws CaptureError like ReadDepthFrame.
void CheckDepthFrameHeader(const Capture& capture, size_t index);

}  // namespace forsense3d
