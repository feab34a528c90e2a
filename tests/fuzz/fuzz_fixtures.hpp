// Small valid files for the fuzz targets' fixed parts and for their seeds (make_seeds.cpp),
// written with the project's own writers and encoders where it has them (CaptureWriter, the
// ROS message encoders) and by the formats' specs where it has none (MCAP, .npy, MP4 boxes).
// The fixtures are small (32 x 24 depth) so that every input decodes fast.
#pragma once

#include <lz4frame.h>
#include <sqlite3.h>
#include <zlib.h>
#include <zstd.h>

#include <Eigen/Core>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <string>
#include <vector>

#include "forsense3d/core/camera.hpp"
#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/capture_writer.hpp"
#include "forsense3d/io/ros_message_encoders.hpp"
#include "forsense3d/io/ros_messages.hpp"
#include "forsense3d/measure/chord.hpp"

namespace forsense3d::fuzz {

/// A harness bug (a fixture that cannot be made), not a finding in the reader.
[[noreturn]] inline void FixtureFailed(const std::string& what) {
  std::fprintf(stderr, "fuzz: fixture: %s\n", what.c_str());
  std::abort();
}

/// The fixtures' depth camera.
inline Intrinsics FixtureIntrinsics() { return Intrinsics{32, 24, 30.0, 30.0, 15.5, 11.5}; }

/// A depth ramp (1-2 m) with a hole, a saturated pixel and one beyond the default range.
inline DepthImage RampDepth(const Intrinsics& k, float offset_m = 0.0f) {
  DepthImage d(k.width_px, k.height_px);
  for (int v = 0; v < k.height_px; ++v)
    for (int u = 0; u < k.width_px; ++u)
      d.at(u, v) = offset_m + 1.0f + 0.02f * static_cast<float>(u) + 0.01f * static_cast<float>(v);
  d.at(3, 4) = 0.0f;
  d.at(5, 6) = 65.535f;
  d.at(7, 8) = 30.0f;
  return d;
}

/// Writes a capture folder at `dir` with CaptureWriter: `frames` frames named 000000, 000001,
/// ..., each with a timestamp; gravity for the capture and on the second frame, a camera pose
/// on every frame from the third; with `rgb`, colour intrinsics and a colour PNG per frame.
inline CaptureInfo WriteFixtureCapture(const std::string& dir, int frames, bool rgb) {
  CaptureInfo info;
  info.sensor = "fuzz fixture";
  info.depth = FixtureIntrinsics();
  info.depth_scale_m = 0.001;
  info.gravity_in_camera = Eigen::Vector3d(0.0, 1.0, 0.0);
  if (rgb) info.rgb = FixtureIntrinsics();
  CaptureWriter w(dir, info, /*overwrite=*/true);
  for (int i = 0; i < frames; ++i) {
    char name[16];
    std::snprintf(name, sizeof(name), "%06d", i);
    const DepthImage d = RampDepth(info.depth, 0.1f * static_cast<float>(i));
    FrameToWrite f;
    f.name = name;
    f.depth = &d;
    f.timestamp_s = 0.033 * i;
    if (i == 1) f.gravity_in_camera = Eigen::Vector3d(0.1, 0.98, 0.1);
    if (i >= 2) {
      CameraPoseInWorld pose;
      pose.position_m = Eigen::Vector3d(0.5 * i, 0.0, 0.0);
      f.world_from_camera = pose;
    }
    w.AddFrame(f);
    if (rgb) {
      RgbImage im(info.depth.width_px, info.depth.height_px);
      for (size_t k = 0; k < im.rgb.size(); ++k) im.rgb[k] = static_cast<uint8_t>(k * 7 + i);
      w.AddRgbFrame(name, im);
    }
  }
  w.Commit();
  return info;
}

/// `m` as PNG bytes (16-bit for CV_16UC1, 8-bit for CV_8UC1).
inline std::string Png(const cv::Mat& m) {
  std::vector<uchar> buf;
  if (!cv::imencode(".png", m, buf)) FixtureFailed("cannot encode a PNG");
  return std::string(buf.begin(), buf.end());
}

/// A 16-bit depth PNG of `w` x `h` pixels: millimetres from `base_mm`, one pixel 0.
inline std::string DepthPng16(int w, int h, uint16_t base_mm) {
  cv::Mat m(h, w, CV_16UC1);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) m.at<uint16_t>(v, u) = static_cast<uint16_t>(base_mm + 3 * u + v);
  m.at<uint16_t>(0, 0) = 0;
  return Png(m);
}

/// An 8-bit Stray Scanner confidence map (0 low, 1 medium, 2 high).
inline std::string ConfidencePng8(int w, int h) {
  cv::Mat m(h, w, CV_8UC1);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) m.at<uint8_t>(v, u) = static_cast<uint8_t>((u + v) % 3);
  return Png(m);
}

/// The table parameters the chord LUT target checks its cache files against (make_seeds.cpp
/// writes a table built with them): small, so that a cache file is a few kilobytes.
inline ChordLutParams FuzzLutParams() {
  ChordLutParams p;
  p.m1 = 40;
  p.n1 = 40;
  p.m2 = 16;
  p.n2 = 16;
  return p;
}

// ---- byte builders ----------------------------------------------------------------------------

inline void PutU8(std::string& s, uint8_t v) { s.push_back(static_cast<char>(v)); }
inline void PutU16(std::string& s, uint16_t v) { s.append(reinterpret_cast<const char*>(&v), 2); }
inline void PutU32(std::string& s, uint32_t v) { s.append(reinterpret_cast<const char*>(&v), 4); }
inline void PutU64(std::string& s, uint64_t v) { s.append(reinterpret_cast<const char*>(&v), 8); }
inline void PutBe32(std::string& s, uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) PutU8(s, static_cast<uint8_t>(v >> shift));
}

/// An MP4 box: big-endian size, type, content.
inline std::string Mp4Box(const char* type, const std::string& content) {
  std::string b;
  PutBe32(b, static_cast<uint32_t>(8 + content.size()));
  b.append(type, 4);
  return b + content;
}

/// An MP4 file holding what the Stray Scanner reader looks at: ftyp, then moov / trak / tkhd
/// (version 0) with the video track's width and height (16.16 fixed point).
inline std::string Mp4(int w, int h) {
  std::string tkhd(84, '\0');  // version 0, flags, times, track id, duration, matrix, ...
  const uint32_t fixed_w = static_cast<uint32_t>(w) << 16, fixed_h = static_cast<uint32_t>(h) << 16;
  std::string wh;
  PutBe32(wh, fixed_w);
  PutBe32(wh, fixed_h);
  tkhd.replace(76, 8, wh);
  std::string ftyp = "isom";
  PutBe32(ftyp, 0x200);
  ftyp += "isomiso2mp41";
  return Mp4Box("ftyp", ftyp) + Mp4Box("moov", Mp4Box("trak", Mp4Box("tkhd", tkhd)));
}

/// A .npy array (format 1.0, C order) of uint16 millimetres, `h` rows of `w`.
inline std::string NpyU16(int w, int h, uint16_t base_mm) {
  std::string header = "{'descr': '<u2', 'fortran_order': False, 'shape': (" + std::to_string(h) +
                       ", " + std::to_string(w) + "), }";
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string b = "\x93NUMPY";
  PutU8(b, 1);
  PutU8(b, 0);
  PutU16(b, static_cast<uint16_t>(header.size()));
  b += header;
  for (int i = 0; i < w * h; ++i) PutU16(b, static_cast<uint16_t>(base_mm + i % 500));
  return b;
}

// ---- recording folders -------------------------------------------------------------------------

/// A file of a recording folder: its path inside the folder and its bytes.
struct FolderFile {
  std::string path;
  std::string bytes;
};

/// A Stray Scanner folder of two 32 x 24 frames: depth and confidence PNGs, the colour camera's
/// matrix (at 128 x 96, the size rgb.mp4's track gives), odometry with a pose for the first
/// frame and none (nan, the app's low-res mode) for the second, and accelerometer samples
/// around both frames' times.
inline std::vector<FolderFile> StrayFolderFiles() {
  std::string imu = "timestamp, a_x, a_y, a_z, alpha_x, alpha_y, alpha_z\n";
  for (int i = 0; i < 8; ++i) imu += std::to_string(0.01 * i) + ", 0.1, -9.8, 0.2, 0, 0, 0\n";
  return {{"depth/000000.png", DepthPng16(32, 24, 1500)},
          {"depth/000001.png", DepthPng16(32, 24, 1600)},
          {"confidence/000000.png", ConfidencePng8(32, 24)},
          {"confidence/000001.png", ConfidencePng8(32, 24)},
          {"camera_matrix.csv", "120.0,0.0,63.5\n0.0,120.0,47.5\n0.0,0.0,1.0\n"},
          {"odometry.csv",
           "timestamp, frame, x, y, z, qx, qy, qz, qw\n"
           "0.0, 000000, 0.1, 0.0, 0.2, 0.0, 0.0, 0.0, 1.0\n"
           "0.033, 1, nan, nan, nan, nan, nan, nan, nan\n"},
          {"imu.csv", imu},
          {"rgb.mp4", Mp4(128, 96)}};
}

/// A TUM RGB-D folder of two 32 x 24 frames (5000 units per metre): depth.txt, calibration.txt
/// ("fx fy cx cy"), groundtruth.txt poses within 20 ms of the first frame, accelerometer
/// samples around both frames' times, and rgb.txt with a colour image for the first frame.
inline std::vector<FolderFile> TumFolderFiles() {
  cv::Mat colour(24, 32, CV_8UC3, cv::Scalar(40, 120, 200));
  return {{"depth/1.000000.png", DepthPng16(32, 24, 7500)},
          {"accelerometer.txt",
           "# accelerometer data\n# timestamp ax ay az\n0.98 0.1 9.7 -0.5\n1.02 0.1 9.8 -0.4\n"},
          {"rgb.txt", "# color images\n# timestamp filename\n1.005 rgb/1.005.png\n"},
          {"rgb/1.005.png", Png(colour)},
          {"depth/1.033000.png", DepthPng16(32, 24, 8000)},
          {"depth.txt",
           "# depth maps\n# file: 'fixture'\n# timestamp filename\n"
           "1.000000 depth/1.000000.png\n1.033000 depth/1.033000.png\n"},
          {"calibration.txt", "30.0 30.0 15.5 11.5\n"},
          {"groundtruth.txt",
           "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n"
           "0.995 0.1 0.2 1.5 0.0 0.0 0.0 1.0\n1.010 0.11 0.2 1.5 0.0 0.0 0.0 1.0\n"}};
}

/// A 3D Scanner App export of two 32 x 24 frames: depth and confidence PNGs, each frame's JSON
/// (intrinsics at the 128 x 96 colour size, an ARKit pose, time, GPS), the first frame's colour
/// JPEG and info.json.
inline std::vector<FolderFile> Scanner3dFolderFiles() {
  cv::Mat colour(96, 128, CV_8UC3, cv::Scalar(40, 120, 200));
  std::vector<uchar> jpg;
  if (!cv::imencode(".jpg", colour, jpg)) FixtureFailed("cannot encode a JPEG");
  auto frame_json = [](int n, double t, double lat) {
    return "{\"frame_index\": " + std::to_string(n) + ", \"time\": " + std::to_string(t) +
           ", \"intrinsics\": [120, 0, 63.5, 0, 120, 47.5, 0, 0, 1], \"cameraPoseARFrame\": "
           "[1, 0, 0, 0.1, 0, 1, 0, 0, 0, 0, 1, 0.2, 0, 0, 0, 1], \"latitude\": " +
           std::to_string(lat) +
           ", \"longitude\": 8.7, \"altitude\": 400, "
           "\"horizontalAccuracy\": 3}";
  };
  return {{"depth_00000.png", DepthPng16(32, 24, 1500)},
          {"depth_00001.png", DepthPng16(32, 24, 1600)},
          {"conf_00000.png", ConfidencePng8(32, 24)},
          {"conf_00001.png", ConfidencePng8(32, 24)},
          {"frame_00000.json", frame_json(0, 10.0, 47.5)},
          {"frame_00001.json", frame_json(1, 10.1, 47.50001)},
          {"frame_00000.jpg", std::string(jpg.begin(), jpg.end())},
          {"info.json",
           "{\"title\": \"fixture\", \"frames\": 2, \"gpsLatitude\": 47.5, "
           "\"gpsLongitude\": 8.7}"}};
}

// ---- ROS recordings (realsense-ros 4.x topics, ROS 2 names) ------------------------------------

inline const char* const kDepthTopic = "/camera/camera/depth/image_rect_raw";
inline const char* const kInfoTopic = "/camera/camera/depth/camera_info";
inline const char* const kAccelTopic = "/camera/camera/accel/sample";

/// A 16UC1 depth image message of `w` x `h` pixels, all `mm`.
inline RosImage Depth16(int w, int h, uint16_t mm) {
  RosImage im;
  im.header.stamp_ns = 1000000000ull;
  im.header.frame_id = "camera_depth_optical_frame";
  im.width = static_cast<uint32_t>(w);
  im.height = static_cast<uint32_t>(h);
  im.encoding = "16UC1";
  im.step = static_cast<uint32_t>(2 * w);
  im.data.resize(static_cast<size_t>(2 * w * h));
  for (size_t i = 0; i < im.data.size() / 2; ++i) std::memcpy(im.data.data() + 2 * i, &mm, 2);
  return im;
}

/// The camera info of a `w` x `h` depth stream.
inline RosCameraInfo CameraInfo(int w, int h) {
  RosCameraInfo info;
  info.header.frame_id = "camera_depth_optical_frame";
  info.width = static_cast<uint32_t>(w);
  info.height = static_cast<uint32_t>(h);
  info.distortion_model = "plumb_bob";
  info.d = {0.0, 0.0, 0.0, 0.0, 0.0};
  info.k = {20.0, 0.0, (w - 1) / 2.0, 0.0, 20.0, (h - 1) / 2.0, 0.0, 0.0, 1.0};
  return info;
}

/// An accelerometer sample of a camera at rest, upright.
inline RosImu RestingImu() {
  RosImu imu;
  imu.linear_acceleration = Eigen::Vector3d(0.0, -9.8, 0.0);
  return imu;
}

/// The time of frame `i` (30 fps from 1 s).
inline uint64_t FrameTimeNs(int i) {
  return 1000000000ull + 33000000ull * static_cast<uint64_t>(i);
}

/// MCAP records as the spec lays them out (https://mcap.dev/spec): schemas and channels
/// outside chunks, messages into the open chunk.
class McapBuilder {
 public:
  void Schema(uint16_t id, const std::string& name) {
    std::string c;
    PutU16(c, id), Str(c, name), Str(c, "ros2msg"), PutU32(c, 0);
    Record(out_, 0x03, c);
  }
  void Channel(uint16_t id, uint16_t schema, const std::string& topic) {
    std::string c;
    PutU16(c, id), PutU16(c, schema), Str(c, topic), Str(c, "cdr"), PutU32(c, 0);
    Record(out_, 0x04, c);
  }
  void Message(uint16_t channel, uint64_t t, const std::vector<uint8_t>& data) {
    std::string c;
    PutU16(c, channel), PutU32(c, seq_++), PutU64(c, t), PutU64(c, t);
    c.append(reinterpret_cast<const char*>(data.data()), data.size());
    Record(chunk_, 0x05, c);
  }
  /// Closes the open chunk: "" (none), "lz4" (a frame) or "zstd"; with its CRC.
  void CloseChunk(const std::string& compression) {
    std::string packed;
    if (compression == "lz4") {
      packed.resize(LZ4F_compressFrameBound(chunk_.size(), nullptr));
      packed.resize(
          LZ4F_compressFrame(packed.data(), packed.size(), chunk_.data(), chunk_.size(), nullptr));
    } else if (compression == "zstd") {
      packed.resize(ZSTD_compressBound(chunk_.size()));
      packed.resize(ZSTD_compress(packed.data(), packed.size(), chunk_.data(), chunk_.size(), 3));
    } else {
      packed = chunk_;
    }
    const uint32_t crc = static_cast<uint32_t>(
        crc32(0L, reinterpret_cast<const Bytef*>(chunk_.data()), static_cast<uInt>(chunk_.size())));
    std::string c;
    PutU64(c, 0), PutU64(c, 0), PutU64(c, chunk_.size()), PutU32(c, crc), Str(c, compression);
    PutU64(c, packed.size());
    c += packed;
    Record(out_, 0x06, c);
    chunk_.clear();
  }
  /// The file: magic, header, the records, data end, footer, magic.
  std::string Finish() const {
    std::string f("\x89MCAP0\r\n", 8);
    std::string h;
    Str(h, "ros2"), Str(h, "forsense3d fuzz");
    Record(f, 0x01, h);
    f += out_;
    Record(f, 0x0F, std::string(4, '\0'));
    Record(f, 0x02, std::string(20, '\0'));
    return f + std::string("\x89MCAP0\r\n", 8);
  }

 private:
  static void Str(std::string& s, const std::string& v) {
    PutU32(s, static_cast<uint32_t>(v.size()));
    s += v;
  }
  static void Record(std::string& to, uint8_t op, const std::string& content) {
    PutU8(to, op);
    PutU64(to, content.size());
    to += content;
  }
  std::string out_, chunk_;
  uint32_t seq_ = 0;
};

/// realsense-ros (ROS 2) in MCAP: per frame a camera info, an accelerometer sample and a 16 x 12
/// depth image, in one chunk compressed with `compression`.
inline std::string RealsenseRosMcap(const std::string& compression, int frames) {
  McapBuilder b;
  b.Schema(1, "sensor_msgs/msg/Image");
  b.Schema(2, "sensor_msgs/msg/CameraInfo");
  b.Schema(3, "sensor_msgs/msg/Imu");
  b.Channel(1, 1, kDepthTopic);
  b.Channel(2, 2, kInfoTopic);
  b.Channel(3, 3, kAccelTopic);
  for (int i = 0; i < frames; ++i) {
    b.Message(2, FrameTimeNs(i), EncodeCameraInfo(CameraInfo(16, 12), RosSerialization::kCdr));
    b.Message(3, FrameTimeNs(i), EncodeImu(RestingImu(), RosSerialization::kCdr));
    b.Message(
        1,
        FrameTimeNs(i),
        EncodeImage(Depth16(16, 12, static_cast<uint16_t>(2000 + i)), RosSerialization::kCdr));
    b.CloseChunk(compression);
  }
  return b.Finish();
}

/// The same recording in a rosbag2 sqlite3 storage file at `path` (replaced).
inline void WriteRealsenseRosDb3(const std::string& path, int frames) {
  std::remove(path.c_str());
  sqlite3* db = nullptr;
  if (sqlite3_open(path.c_str(), &db) != SQLITE_OK) FixtureFailed("cannot create " + path);
  auto exec = [&](const std::string& sql) {
    if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr) != SQLITE_OK)
      FixtureFailed(path + ": " + sqlite3_errmsg(db));
  };
  exec(
      "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
      "serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL)");
  exec(
      "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp "
      "INTEGER NOT NULL, data BLOB NOT NULL)");
  exec(std::string("INSERT INTO topics VALUES(1, '") + kDepthTopic +
       "', 'sensor_msgs/msg/Image', 'cdr', '')");
  exec(std::string("INSERT INTO topics VALUES(2, '") + kInfoTopic +
       "', 'sensor_msgs/msg/CameraInfo', 'cdr', '')");
  exec(std::string("INSERT INTO topics VALUES(3, '") + kAccelTopic +
       "', 'sensor_msgs/msg/Imu', 'cdr', '')");
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(
          db, "INSERT INTO messages(topic_id, timestamp, data) VALUES(?,?,?)", -1, &st, nullptr) !=
      SQLITE_OK)
    FixtureFailed(path + ": " + sqlite3_errmsg(db));
  auto insert = [&](int topic, uint64_t t, const std::vector<uint8_t>& data) {
    sqlite3_bind_int(st, 1, topic);
    sqlite3_bind_int64(st, 2, static_cast<sqlite3_int64>(t));
    sqlite3_bind_blob(st, 3, data.data(), static_cast<int>(data.size()), SQLITE_TRANSIENT);
    if (sqlite3_step(st) != SQLITE_DONE) FixtureFailed(path + ": " + sqlite3_errmsg(db));
    sqlite3_reset(st);
  };
  for (int i = 0; i < frames; ++i) {
    insert(2, FrameTimeNs(i), EncodeCameraInfo(CameraInfo(16, 12), RosSerialization::kCdr));
    insert(3, FrameTimeNs(i) + 1000, EncodeImu(RestingImu(), RosSerialization::kCdr));
    insert(1,
           FrameTimeNs(i),
           EncodeImage(Depth16(16, 12, static_cast<uint16_t>(3000 + i)), RosSerialization::kCdr));
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
}

}  // namespace forsense3d::fuzz
