// Recording folders as captures: iPhone Stray Scanner folders (the app's docs/format.md) and
// TUM RGB-D folders (depth.txt, depth PNGs at 5000 units per metre).
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

#include "arkit_depth.hpp"
#include "byte_reader.hpp"
#include "forsense3d/io/text.hpp"
#include "image_codec.hpp"
#include "recording_readers.hpp"
#include "time_series.hpp"

namespace forsense3d::detail {
namespace {

namespace fs = std::filesystem;

/// The file's bytes; `*ok` false, and nothing, when it cannot be opened (a file the folder lacks).
std::string Slurp(const std::string& path, bool* ok) {
  std::optional<std::string> bytes = ReadFileIfPresent(path);
  *ok = bytes.has_value();
  return bytes ? std::move(*bytes) : std::string();
}

/// A number, or NaN for an empty field; false when the text is not a number.
bool Number(const std::string& text, double* v) {
  if (Trim(text).empty()) {
    *v = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  const std::optional<double> n = ParseNumber(text);
  if (n) *v = *n;
  return n.has_value();
}

// ---- Stray Scanner --------------------------------------------------------------------------

/// The width and height of the first video track of an MP4 file (its track header, 'tkhd'),
/// read box by box with every size checked; false when there is none.
bool Mp4VideoSize(const std::string& path, int* w, int* h) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::error_code ec;
  const uint64_t size = fs::file_size(path, ec);
  // Boxes: size (u32 BE; 1 = a u64 size follows; 0 = to the end), type (4 chars).
  std::function<bool(uint64_t, uint64_t, int)> walk = [&](uint64_t pos, uint64_t end, int depth) {
    while (pos + 8 <= end) {
      unsigned char hdr[16];
      in.seekg(static_cast<std::streamoff>(pos));
      in.read(reinterpret_cast<char*>(hdr), 8);
      if (in.gcount() != 8) return false;
      uint64_t box =
          (uint64_t(hdr[0]) << 24) | (uint64_t(hdr[1]) << 16) | (uint64_t(hdr[2]) << 8) | hdr[3];
      uint64_t head = 8;
      if (box == 1) {
        in.read(reinterpret_cast<char*>(hdr + 8), 8);
        if (in.gcount() != 8) return false;
        box = 0;
        for (int i = 8; i < 16; ++i) box = (box << 8) | hdr[i];
        head = 16;
      } else if (box == 0) {
        box = end - pos;
      }
      if (box < head || box > end - pos) return false;
      const std::string type(reinterpret_cast<char*>(hdr + 4), 4);
      if ((type == "moov" || type == "trak") && depth < 4) {
        if (walk(pos + head, pos + box, depth + 1)) return true;
      } else if (type == "tkhd" && box >= head + 84) {
        unsigned char t[84];
        in.seekg(static_cast<std::streamoff>(pos + head));
        in.read(reinterpret_cast<char*>(t), 84);
        if (in.gcount() != 84) return false;
        // Version 0: 76 bytes before width and height; version 1: 88 (u64 times).
        const size_t at = t[0] == 1 ? 88 : 76;
        if (head + at + 8 > box) return false;
        unsigned char wh[8];
        in.seekg(static_cast<std::streamoff>(pos + head + at));
        in.read(reinterpret_cast<char*>(wh), 8);
        if (in.gcount() != 8) return false;
        const int ww = (wh[0] << 8) | wh[1], hh = (wh[4] << 8) | wh[5];  // 16.16 fixed point
        if (ww > 0 && hh > 0) {
          *w = ww;
          *h = hh;
          return true;
        }
      }
      pos += box;
    }
    return false;
  };
  return walk(0, size, 0);
}

/// A CoreMotion device-frame vector (x right and y up in portrait, z out of the screen) in this
/// project's camera frame. ARKit's camera x points right with the device in landscape right
/// (its top to the left): device -y; its y, device +x; its z, device +z. So ours is
/// (-y, -x, -z) of the device's.
Eigen::Vector3d CameraFromDevice(const Eigen::Vector3d& d) { return {-d.y(), -d.x(), -d.z()}; }

/// The depth frames of a Stray Scanner folder, by name (depth/*.png or *.npy).
std::map<std::string, std::string> StrayDepthFiles(const fs::path& root) {
  std::map<std::string, std::string> depth_by_name;
  std::error_code ec;
  if (fs::is_directory(root / "depth", ec))
    for (const auto& e : fs::directory_iterator(root / "depth", ec)) {
      const std::string ext = e.path().extension().string();
      if (ext == ".png" || ext == ".npy")
        depth_by_name[e.path().stem().string()] = e.path().string();
    }
  if (depth_by_name.empty())
    throw CaptureError((root / "depth").string(),
                       "no depth frames (depth/*.png or *.npy): a recording in the app's "
                       "\"no depth\" mode has nothing to measure");
  return depth_by_name;
}

/// The colour camera's fx, fy, cx, cy from camera_matrix.csv; NaN where the folder has none.
std::array<double, 4> StrayCameraMatrix(const std::string& path) {
  std::array<double, 4> k = {NAN, NAN, NAN, NAN};
  bool ok = false;
  const std::string text = Slurp(path, &ok);
  if (!ok) return k;
  const auto rows = ParseCsv(text);
  double m[3][3] = {};
  bool good = rows.size() >= 3;
  for (int r = 0; r < 3 && good; ++r) {
    good = rows[r].size() >= 3;
    for (int c = 0; c < 3 && good; ++c)
      good = Number(rows[r][c], &m[r][c]) && std::isfinite(m[r][c]);
  }
  if (!good) throw CaptureError(path, "not a 3 x 3 camera matrix");
  return {m[0][0], m[1][1], m[0][2], m[1][2]};
}

/// One row of odometry.csv: a frame's time, pose and (in newer versions) intrinsics.
struct StrayOdometryRow {
  double t = NAN;
  Eigen::Vector3d p = Eigen::Vector3d::Constant(NAN);
  Eigen::Vector4d q = Eigen::Vector4d::Constant(NAN);  // x y z w
  std::array<double, 4> k = {NAN, NAN, NAN, NAN};      // fx fy cx cy
};

/// A frame name as the depth files give it, from odometry.csv's frame column ("000005", or 5).
std::string StrayFrameName(const std::string& cell, const std::string& path, size_t row) {
  std::string name = Trim(cell);
  double num = 0.0;
  if (Number(name, &num) && std::isfinite(num)) {
    // A frame number is a whole number the depth files can name (at most nine digits): cast
    // to size_t, a negative or huge one would name some other frame.
    if (!(num >= 0.0 && num < 1e9 && num == std::floor(num)))
      throw CaptureError(path,
                         "row " + std::to_string(row) + ": frame \"" + name +
                             "\" is not a frame number (0 to 999999999)");
    name = FrameName(static_cast<size_t>(num));
  }
  return name;
}

/// odometry.csv's rows by frame name; none when the folder has no odometry.csv. Rows that name
/// no depth frame are warned about in `warnings`.
std::map<std::string, StrayOdometryRow> StrayOdometry(
    const std::string& path,
    const std::map<std::string, std::string>& depth_by_name,
    std::vector<std::string>* warnings) {
  std::map<std::string, StrayOdometryRow> odometry;
  bool ok = false;
  const std::string text = Slurp(path, &ok);
  if (!ok) return odometry;
  const auto rows = ParseCsv(text);
  if (rows.empty()) throw CaptureError(path, "empty");
  std::map<std::string, size_t> col;
  for (size_t i = 0; i < rows[0].size(); ++i) col[Trim(rows[0][i])] = i;
  for (const char* need : {"timestamp", "frame", "x", "y", "z", "qx", "qy", "qz", "qw"})
    if (!col.count(need))
      throw CaptureError(path, std::string("its header has no \"") + need + "\" column");
  for (size_t r = 1; r < rows.size(); ++r) {
    const auto& row = rows[r];
    auto get = [&](const char* name, double* v) {
      const auto it = col.find(name);
      if (it == col.end() || it->second >= row.size()) return;
      if (!Number(row[it->second], v))
        throw CaptureError(path,
                           "row " + std::to_string(r + 1) + ": \"" + row[it->second] +
                               "\" in column " + name + " is not a number");
    };
    if (col["frame"] >= row.size())
      throw CaptureError(path, "row " + std::to_string(r + 1) + " is short");
    StrayOdometryRow o;
    get("timestamp", &o.t);
    get("x", &o.p.x()), get("y", &o.p.y()), get("z", &o.p.z());
    get("qx", &o.q[0]), get("qy", &o.q[1]), get("qz", &o.q[2]), get("qw", &o.q[3]);
    get("fx", &o.k[0]), get("fy", &o.k[1]), get("cx", &o.k[2]), get("cy", &o.k[3]);
    odometry[StrayFrameName(row[col["frame"]], path, r + 1)] = o;
  }
  size_t missing = 0;
  std::string first_missing;
  for (const auto& [name, o] : odometry)
    if (!depth_by_name.count(name) && missing++ == 0) first_missing = name;
  if (missing > 0)
    warnings->push_back(path + ": " + std::to_string(missing) + " of " +
                        std::to_string(odometry.size()) +
                        " rows have no depth frame (the first: frame " + first_missing +
                        ", no depth/" + first_missing + ".png); they are left out");
  return odometry;
}

/// The frame's time and, where its odometry row has one, its pose and the gravity ARKit's
/// world gives it; true when it has a pose.
bool AddStrayOdometry(const StrayOdometryRow& o, FrameInfo* f) {
  if (std::isfinite(o.t)) f->timestamp_s = o.t;
  if (!(o.p.allFinite() && o.q.allFinite() && o.q.norm() > 0.5)) return false;
  const Eigen::Quaterniond q(o.q[3], o.q[0], o.q[1], o.q[2]);
  const Eigen::Matrix3d world_from_camera = q.normalized().toRotationMatrix() * ArkitFromCamera();
  CameraPoseInWorld pose;
  pose.rotation = world_from_camera;
  pose.position_m = o.p;
  f->world_from_camera = pose;
  f->gravity_in_camera = ArkitGravityInCamera(world_from_camera);
  return true;
}

/// imu.csv's samples by time: (user acceleration + gravity) x 9.81 in the device frame
/// (CoreMotion's deviceMotion; newer versions the raw accelerometer, the same at rest),
/// pointing down. `*present` says whether the folder has the file.
TimeSeries<double, Eigen::Vector3d> StrayImu(const std::string& path, bool* present) {
  TimeSeries<double, Eigen::Vector3d> imu;
  const std::string text = Slurp(path, present);
  if (!*present) return imu;
  const auto rows = ParseCsv(text);
  for (size_t r = 1; r < rows.size(); ++r) {
    double v[4];
    bool good = rows[r].size() >= 4;
    for (int i = 0; i < 4 && good; ++i) good = Number(rows[r][i], &v[i]) && std::isfinite(v[i]);
    if (good) imu.emplace_back(v[0], Eigen::Vector3d(v[1], v[2], v[3]));
  }
  SortByTime(&imu);
  return imu;
}

/// Gravity for the frames without one (no pose), from the accelerometer's mean within the
/// window of each frame's time, turned into the camera frame by `down_in_camera`; how many
/// took it.
int AddGravityFromImu(const TimeSeries<double, Eigen::Vector3d>& imu,
                      double window_s,
                      std::vector<FrameInfo>* frames,
                      Eigen::Vector3d (*down_in_camera)(const Eigen::Vector3d&)) {
  int from_imu = 0;
  for (FrameInfo& f : *frames) {
    if (f.gravity_in_camera || !f.timestamp_s || imu.empty()) continue;
    const auto [sum, n] =
        SumOverWindow(imu, *f.timestamp_s, window_s, [](const Eigen::Vector3d& a) {
          return std::optional<Eigen::Vector3d>(a);
        });
    if (n == 0 || !(sum.norm() > 0.0)) continue;
    f.gravity_in_camera = down_in_camera(sum).normalized();
    ++from_imu;
  }
  return from_imu;
}

}  // namespace

Capture OpenStrayScannerRecording(const std::string& dir, const RecordingOptions& options) {
  Capture cap;
  cap.root = dir;
  cap.format = RecordingFormat::kStrayScanner;
  const fs::path root(dir);
  std::map<std::string, std::string> depth_by_name = StrayDepthFiles(root);
  // The first depth frame gives the depth size (the LiDAR's 256x192, or the low-res mode's).
  auto source = std::make_shared<ArkitDepthSource>();
  source->min_confidence = options.keep_low_confidence ? 0 : 1;
  source->depth_files = {depth_by_name.begin()->second};
  source->confidence_files = {""};
  const DepthImage first = source->ReadDepth(0);
  const int dw = first.width_px, dh = first.height_px;
  // The colour camera's intrinsics and size, to scale them to the depth map's.
  const std::array<double, 4> k_rgb = StrayCameraMatrix((root / "camera_matrix.csv").string());
  int rgb_w = 0, rgb_h = 0;
  const bool have_video = Mp4VideoSize((root / "rgb.mp4").string(), &rgb_w, &rgb_h);
  if (have_video && (rgb_w > rgb_h) != (dw > dh)) std::swap(rgb_w, rgb_h);  // a rotated track
  // Odometry: per-frame poses and, in newer versions, per-frame intrinsics (which win).
  const std::map<std::string, StrayOdometryRow> odometry =
      StrayOdometry((root / "odometry.csv").string(), depth_by_name, &cap.warnings);
  const StrayOdometryRow* first_row = odometry.empty() ? nullptr : &odometry.begin()->second;
  const bool k_per_frame = first_row && std::isfinite(first_row->k[0]);
  const std::array<double, 4>& k0 = k_per_frame ? first_row->k : k_rgb;
  if (!std::isfinite(k0[0]))
    throw CaptureError(dir,
                       "no intrinsics: neither camera_matrix.csv nor fx, fy, cx, cy in "
                       "odometry.csv");
  if (!have_video)
    cap.warnings.push_back(
        "no rgb.mp4: the colour camera's size, to which its intrinsics refer, "
        "is taken as twice its principal point (about 0.5% uncertain)");
  double s = 1.0;
  cap.info.depth = ArkitDepthIntrinsics(k0, dw, dh, have_video ? rgb_w : 0, dir, &s);
  cap.info.depth_scale_m = 0.001;
  std::vector<std::string> names;
  for (const auto& [name, file] : depth_by_name) names.push_back(name);
  source->depth_files.clear();
  source->confidence_files.clear();
  int with_pose = 0;
  std::error_code ec;
  for (size_t k : PickedFrames(names.size(), options)) {
    FrameInfo f;
    f.name = names[k];
    f.depth_path = depth_by_name[f.name];
    const auto it = odometry.find(f.name);
    if (it != odometry.end()) with_pose += AddStrayOdometry(it->second, &f);
    const fs::path conf = root / "confidence" / (f.name + ".png");
    source->depth_files.push_back(f.depth_path);
    source->confidence_files.push_back(fs::exists(conf, ec) ? conf.string() : "");
    cap.frames.push_back(f);
  }
  cap.source = source;
  cap.streams.push_back("depth: depth/ (" + std::to_string(names.size()) + " frames, " +
                        std::to_string(dw) + "x" + std::to_string(dh) + ", millimetres)");
  cap.streams.push_back(std::string("confidence: ") + (options.keep_low_confidence
                                                           ? "kept as it is (--keep-low-confidence)"
                                                           : "low-confidence pixels (0) dropped"));
  cap.streams.push_back(
      "intrinsics: " +
      std::string(k_per_frame ? "odometry.csv (per frame, the first)" : "camera_matrix.csv") +
      ", scaled by " + std::to_string(s) + " to the depth map" +
      (have_video ? " (rgb.mp4 is " + std::to_string(rgb_w) + "x" + std::to_string(rgb_h) + ")"
                  : ""));
  cap.streams.push_back("poses: odometry.csv (" + std::to_string(with_pose) + " of " +
                        std::to_string(cap.frames.size()) +
                        " frames; gravity from ARKit's world up)");
  // Frames without a pose: gravity from imu.csv.
  bool have_imu = false;
  const TimeSeries<double, Eigen::Vector3d> imu = StrayImu((root / "imu.csv").string(), &have_imu);
  const int from_imu =
      AddGravityFromImu(imu, options.gravity_window_s, &cap.frames, CameraFromDevice);
  const int without = static_cast<int>(cap.frames.size()) - with_pose;
  if (without > 0)
    cap.warnings.push_back(std::to_string(without) +
                           " frames have no pose (nan in odometry.csv: the app's low-res mode); " +
                           std::to_string(from_imu) + " of them take gravity from imu.csv" +
                           (from_imu < without ? ", the others estimate it from the ground" : ""));
  if (have_imu)
    cap.streams.push_back("imu.csv: " + std::to_string(imu.size()) +
                          " samples (gravity for frames without a pose)");
  return cap;
}

// ---- TUM RGB-D -------------------------------------------------------------------------------

namespace {

class FileDepthSource : public FrameSource {
 public:
  std::vector<std::string> files;
  float units_m = 0.0002f;                // TUM: 5000 per metre
  std::vector<std::string> colour_files;  ///< per frame; empty where it has none
  int colour_width_px = 0, colour_height_px = 0;
  DepthImage ReadDepth(size_t i) const override {
    const cv::Mat m = ReadGreyPng(files.at(i), 16);
    DepthImage d(m.cols, m.rows);
    for (int v = 0; v < m.rows; ++v)
      for (int u = 0; u < m.cols; ++u)
        d.at(u, v) = static_cast<float>(m.at<uint16_t>(v, u)) * units_m;
    return d;
  }
  RgbImage ReadRgb(size_t i) const override {
    const std::string& path = i < colour_files.size() ? colour_files[i] : std::string();
    if (path.empty()) return FrameSource::ReadRgb(i);
    return ReadColourFile(path, colour_width_px, colour_height_px);
  }
};

/// "timestamp value..." lines; '#' comments skipped.
std::vector<std::vector<std::string>> SpaceSeparated(const std::string& text) {
  std::vector<std::vector<std::string>> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    line = Trim(line);
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::vector<std::string> f;
    for (std::string w; ls >> w;) f.push_back(w);
    out.push_back(f);
  }
  return out;
}

/// A TUM RGB-D camera's intrinsics (TUM's published calibration of the colour camera, to
/// which the depth images are registered), by the sequence's name: rgbd_dataset_freiburgN_...
struct TumCamera {
  const char* name;
  double fx, fy, cx, cy;
};
constexpr TumCamera kTumCameras[] = {
    {"freiburg1", 517.3, 516.5, 318.6, 255.3},
    {"freiburg2", 520.9, 521.0, 325.1, 249.7},
    {"freiburg3", 535.4, 539.2, 320.1, 247.6},
};
/// TUM's default for a sequence of no named camera (the ROS default for a 640x480 Kinect).
constexpr TumCamera kTumDefaultCamera = {"default", 525.0, 525.0, 319.5, 239.5};

/// The folder's name, also for "dir/" and "dir/.".
std::string FolderName(const fs::path& root) {
  fs::path absolute = fs::absolute(root).lexically_normal();
  if (absolute.filename().empty()) absolute = absolute.parent_path();
  return absolute.filename().string();
}

/// The folder's intrinsics and where they came from: options.depth_intrinsics, else
/// calibration.txt / camera.txt / intrinsics.txt ("fx fy cx cy", the ETH3D / TUM-format
/// convention), else TumPublishedIntrinsics.
std::array<double, 4> TumIntrinsics(const fs::path& root,
                                    int width_px,
                                    int height_px,
                                    const RecordingOptions& options,
                                    std::string* source,
                                    std::string* warning) {
  if (options.depth_intrinsics) {
    *source = "given (--intrinsics)";
    return *options.depth_intrinsics;
  }
  std::array<double, 4> k{};
  for (const char* name : {"calibration.txt", "camera.txt", "intrinsics.txt"}) {
    const std::string path = (root / name).string();
    bool ok = false;
    const auto c = SpaceSeparated(Slurp(path, &ok));
    if (!ok) continue;
    if (c.empty() || c[0].size() < 4) throw CaptureError(path, "expected one line \"fx fy cx cy\"");
    for (size_t i = 0; i < 4; ++i)
      if (!Number(c[0][i], &k[i]) || !std::isfinite(k[i]))
        throw CaptureError(path, "\"" + c[0][i] + "\" is not a number");
    *source = path;
    return k;
  }
  const std::string folder = FolderName(root);
  bool named = false;
  std::string camera;
  const std::optional<std::array<double, 4>> published =
      TumPublishedIntrinsics(folder, width_px, height_px, &named, &camera);
  if (!published)
    throw CaptureError(root.string(),
                       "no intrinsics file (calibration.txt or camera.txt: \"fx fy cx cy\"), and "
                       "the depth images are " +
                           std::to_string(width_px) + "x" + std::to_string(height_px) +
                           ", not TUM's 640x480: give them with --intrinsics fx,fy,cx,cy");
  *source = camera + " (the folder \"" + folder + "\" has no intrinsics file)";
  if (!named)
    *warning =
        "no intrinsics file and no freiburg1, 2 or 3 camera in the folder's name: TUM's default "
        "fx 525 fy 525 cx 319.5 cy 239.5 taken; give the camera's own with --intrinsics "
        "fx,fy,cx,cy";
  return *published;
}

/// accelerometer.txt's samples by time ("timestamp ax ay az", m/s^2), pointing down.
TimeSeries<double, Eigen::Vector3d> TumAccelerometer(const std::string& path, bool* present) {
  TimeSeries<double, Eigen::Vector3d> samples;
  const std::string text = Slurp(path, present);
  if (!*present) return samples;
  for (const auto& l : SpaceSeparated(text)) {
    double v[4];
    bool good = l.size() >= 4;
    for (size_t i = 0; i < 4 && good; ++i) good = Number(l[i], &v[i]) && std::isfinite(v[i]);
    if (good) samples.emplace_back(v[0], Eigen::Vector3d(v[1], v[2], v[3]));
  }
  SortByTime(&samples);
  return samples;
}

/// groundtruth.txt's poses by time (timestamp tx ty tz qx qy qz qw: the colour camera's optical
/// frame in the world); lines that do not parse are left out.
TimeSeries<double, CameraPoseInWorld> TumPoses(const std::string& path) {
  TimeSeries<double, CameraPoseInWorld> poses;
  bool ok = false;
  for (const auto& l : SpaceSeparated(Slurp(path, &ok))) {
    double v[8];
    bool good = l.size() >= 8;
    for (size_t i = 0; i < 8 && good; ++i) good = Number(l[i], &v[i]) && std::isfinite(v[i]);
    if (!good) continue;
    CameraPoseInWorld p;
    p.position_m = Eigen::Vector3d(v[1], v[2], v[3]);
    p.rotation = Eigen::Quaterniond(v[7], v[4], v[5], v[6]).normalized().toRotationMatrix();
    poses.emplace_back(v[0], p);
  }
  SortByTime(&poses);
  return poses;
}

/// Each frame's colour image from rgb.txt ("timestamp filename"; TUM registers its depth to
/// the colour camera, so the colour shares the depth's intrinsics where the sizes match): the
/// nearest in time within options.colour_within_s. Returns the `info` line.
std::string AddTumColour(const fs::path& root,
                         const RecordingOptions& options,
                         Capture& cap,
                         FileDepthSource& source) {
  bool ok = false;
  const std::string rgb_txt = (root / "rgb.txt").string();
  const auto lines = SpaceSeparated(Slurp(rgb_txt, &ok));
  if (!ok) return "colour: none (no rgb.txt)";
  TimeSeries<double, std::string> images;
  for (const auto& l : lines) {
    double t = NAN;
    if (l.size() >= 2 && Number(l[0], &t) && std::isfinite(t) && StaysInsideFolder(l[1]))
      images.emplace_back(t, (root / l[1]).string());
  }
  SortByTime(&images);
  if (images.empty()) return "colour: rgb.txt lists no image";
  uint32_t w = 0, h = 0;
  const std::optional<std::string> first = ReadFileIfPresent(images[0].second);
  if (!first || !EncodedImageSize(*first, &w, &h))
    return "colour: not used (" + images[0].second + " is no PNG or JPEG image)";
  const Intrinsics& d = cap.info.depth;
  if (static_cast<int>(w) != d.width_px || static_cast<int>(h) != d.height_px)
    return "colour: not used (" + std::to_string(w) + "x" + std::to_string(h) +
           ", not registered to the " + std::to_string(d.width_px) + "x" +
           std::to_string(d.height_px) + " depth)";
  cap.info.rgb = d;
  source.colour_width_px = d.width_px;
  source.colour_height_px = d.height_px;
  int with = 0;
  for (FrameInfo& f : cap.frames) {
    const std::optional<size_t> k = NearestWithin(images, *f.timestamp_s, options.colour_within_s);
    source.colour_files.push_back(k ? images[*k].second : std::string());
    if (k) f.rgb_path = images[*k].second, ++with;
  }
  return "colour: rgb.txt (" + std::to_string(images.size()) + " images; " + std::to_string(with) +
         " of " + std::to_string(cap.frames.size()) + " frames have one within " +
         std::to_string(std::lround(1000.0 * options.colour_within_s)) + " ms)";
}

}  // namespace

std::optional<std::array<double, 4>> TumPublishedIntrinsics(
    const std::string& folder_name, int width_px, int height_px, bool* named, std::string* camera) {
  if (width_px != 640 || height_px != 480) return std::nullopt;
  const TumCamera* found = nullptr;
  for (const TumCamera& c : kTumCameras)
    if (folder_name.find(c.name) != std::string::npos) found = &c;
  *named = found != nullptr;
  *camera = found ? std::string("TUM's calibration of the ") + found->name + " camera"
                  : std::string("TUM's default for its 640x480 sequences");
  const TumCamera& c = found ? *found : kTumDefaultCamera;
  return std::array<double, 4>{c.fx, c.fy, c.cx, c.cy};
}

Capture OpenTumRecording(const std::string& dir, const RecordingOptions& options) {
  Capture cap;
  cap.root = dir;
  cap.format = RecordingFormat::kTum;
  const fs::path root(dir);
  bool ok = false;
  const std::string depth_txt = (root / "depth.txt").string();
  const auto lines = SpaceSeparated(Slurp(depth_txt, &ok));
  if (!ok) throw CaptureError(depth_txt, "cannot be read");
  auto source = std::make_shared<FileDepthSource>();
  std::vector<std::pair<double, std::string>> frames;
  for (size_t i = 0; i < lines.size(); ++i) {
    double t = NAN;
    if (lines[i].size() < 2 || !Number(lines[i][0], &t))
      throw CaptureError(depth_txt,
                         "line " + std::to_string(i + 1) + ": expected \"timestamp filename\"");
    if (!StaysInsideFolder(lines[i][1]))
      throw CaptureError(depth_txt,
                         "line " + std::to_string(i + 1) + ": \"" + lines[i][1] +
                             "\" is outside the recording's folder");
    frames.emplace_back(t, (root / lines[i][1]).string());
  }
  if (frames.empty()) throw CaptureError(depth_txt, "lists no depth images");
  // The intrinsics, at the size of the first depth image.
  const cv::Mat first = ReadGreyPng(frames[0].second, 16);
  std::string calib, warning;
  const std::array<double, 4> k =
      TumIntrinsics(root, first.cols, first.rows, options, &calib, &warning);
  cap.info.depth = Intrinsics{first.cols, first.rows, k[0], k[1], k[2], k[3]};
  try {
    cap.info.depth.Check();
  } catch (const std::invalid_argument& e) {
    throw CaptureError(calib, e.what());
  }
  if (!warning.empty()) cap.warnings.push_back(warning);
  cap.info.depth_scale_m = 1.0 / 5000.0;
  // Poses: the nearest within 20 ms of each frame.
  const TimeSeries<double, CameraPoseInWorld> poses = TumPoses((root / "groundtruth.txt").string());
  int with_pose = 0;
  for (size_t i : PickedFrames(frames.size(), options)) {
    FrameInfo f;
    f.name = FrameName(i);
    f.depth_path = frames[i].second;
    f.timestamp_s = frames[i].first;
    const std::optional<size_t> nearest = NearestWithin(poses, frames[i].first, 0.02);  // 20 ms
    if (nearest) f.world_from_camera = poses[*nearest].second, ++with_pose;
    source->files.push_back(f.depth_path);
    cap.frames.push_back(f);
  }
  const std::string colour_line = AddTumColour(root, options, cap, *source);
  cap.source = source;
  // Gravity: the accelerometer's mean within the window of each frame's time.
  bool have_accelerometer = false;
  const TimeSeries<double, Eigen::Vector3d> accelerometer =
      TumAccelerometer((root / "accelerometer.txt").string(), &have_accelerometer);
  const int from_accelerometer = AddGravityFromImu(
      accelerometer, options.gravity_window_s, &cap.frames, TumDownFromAccelerometer);
  cap.streams.push_back("depth: depth.txt (" + std::to_string(frames.size()) +
                        " images, 5000 units per metre)");
  char line[160];
  std::snprintf(line, sizeof(line), "fx %.1f fy %.1f cx %.1f cy %.1f", k[0], k[1], k[2], k[3]);
  cap.streams.push_back("intrinsics: " + std::string(line) + " from " + calib);
  cap.streams.push_back(colour_line);
  cap.streams.push_back(poses.empty()
                            ? std::string("poses: none (no groundtruth.txt)")
                            : "poses: groundtruth.txt (" + std::to_string(with_pose) + " of " +
                                  std::to_string(cap.frames.size()) + " frames within 20 ms)");
  if (!have_accelerometer)
    cap.streams.push_back("gravity: none in the folder (estimated from the ground)");
  else
    cap.streams.push_back("gravity: accelerometer.txt (" + std::to_string(accelerometer.size()) +
                          " samples; " + std::to_string(from_accelerometer) + " of " +
                          std::to_string(cap.frames.size()) + " frames have some within " +
                          std::to_string(std::lround(1000.0 * options.gravity_window_s)) + " ms)");
  return cap;
}

}  // namespace forsense3d::detail
