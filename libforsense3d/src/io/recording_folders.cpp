// Recording folders as captures: iPhone Stray Scanner folders (the app's docs/format.md) and
// TUM RGB-D folders (depth.txt, depth PNGs at 5000 units per metre).
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>

#include "byte_reader.hpp"
#include "csv.hpp"
#include "io/image_codec.hpp"
#include "recording_readers.hpp"

namespace forsense3d::detail {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const std::string& path, bool* ok) {
  std::ifstream in(path, std::ios::binary);
  *ok = static_cast<bool>(in);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r\n"), b = s.find_last_not_of(" \t\r\n");
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

/// A number, or NaN for "nan" and empty fields; false when the text is not a number.
bool Number(const std::string& text, double* v) {
  const std::string t = Trim(text);
  if (t.empty() || t == "nan" || t == "NaN") {
    *v = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  char* end = nullptr;
  *v = std::strtod(t.c_str(), &end);
  return end && *end == '\0';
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

/// A .npy array of uint16 (millimetres) or float32/float64 (metres), 2-D, C order.
DepthImage ReadNpyDepth(const std::string& file) {
  bool ok = false;
  const std::string bytes = Slurp(file, &ok);
  if (!ok) throw CaptureError(file, "cannot be read");
  try {
    ByteReader r(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
    const uint8_t* magic = r.Bytes(6, "magic");
    if (std::memcmp(magic, "\x93NUMPY", 6) != 0) throw ByteError(0, "not a .npy file");
    const uint8_t major = r.U8("version");
    r.U8("version");
    const uint32_t header_len = major == 1 ? r.U16("header length") : r.U32("header length");
    const uint8_t* hp = r.Bytes(header_len, "header");
    const std::string header(reinterpret_cast<const char*>(hp), header_len);
    auto field = [&](const char* key) {
      const size_t k = header.find(std::string("'") + key + "'");
      if (k == std::string::npos) throw ByteError(8, std::string("header without ") + key);
      return header.substr(header.find(':', k) + 1);
    };
    const std::string descr = Trim(field("descr"));
    if (Trim(field("fortran_order")).rfind("True", 0) == 0)
      throw ByteError(8, "Fortran-ordered arrays are not read");
    const std::string shape = field("shape");
    const size_t open = shape.find('('), close = shape.find(')');
    int dims[2] = {0, 0}, nd = 0;
    std::stringstream ss(shape.substr(open + 1, close - open - 1));
    for (std::string d; std::getline(ss, d, ',') && nd < 3;)
      if (!Trim(d).empty()) {
        if (nd < 2) dims[nd] = std::atoi(Trim(d).c_str());
        ++nd;
      }
    if (nd != 2 || dims[0] <= 0 || dims[1] <= 0 || dims[0] > 16384 || dims[1] > 16384)
      throw ByteError(8, "not a 2-D array of a depth image's size");
    const size_t n = static_cast<size_t>(dims[0]) * dims[1];
    DepthImage d(dims[1], dims[0]);
    if (descr.find("<u2") != std::string::npos) {
      const uint8_t* p = r.Bytes(2 * n, "uint16 data");
      for (size_t i = 0; i < n; ++i) {
        uint16_t q;
        std::memcpy(&q, p + 2 * i, 2);
        d.depth_m[i] = static_cast<float>(q) * 0.001f;
      }
    } else if (descr.find("<f4") != std::string::npos || descr.find("<f8") != std::string::npos) {
      const bool f8 = descr.find("<f8") != std::string::npos;
      const uint8_t* p = r.Bytes((f8 ? 8 : 4) * n, "float data");
      for (size_t i = 0; i < n; ++i) {
        double z;
        if (f8) {
          std::memcpy(&z, p + 8 * i, 8);
        } else {
          float f;
          std::memcpy(&f, p + 4 * i, 4);
          z = f;
        }
        d.depth_m[i] = std::isfinite(z) && z > 0.0 ? static_cast<float>(z) : 0.0f;
      }
    } else {
      throw ByteError(8,
                      "element type " + descr + " (uint16 millimetres or float metres expected)");
    }
    return d;
  } catch (const ByteError& e) {
    throw CaptureError(file, "byte " + std::to_string(e.offset()) + ": " + e.what());
  }
}

class StraySource : public FrameSource {
 public:
  std::vector<std::string> depth_files, confidence_files;  ///< per frame ("" for none)
  int min_confidence = 1;                                  ///< keep pixels at or above this
  DepthImage ReadDepth(size_t i) const override {
    const std::string& file = depth_files.at(i);
    DepthImage d;
    if (fs::path(file).extension() == ".npy") {
      d = ReadNpyDepth(file);
    } else {
      const cv::Mat m = ReadGreyPng(file, 16);
      d = DepthImage(m.cols, m.rows);
      for (int v = 0; v < m.rows; ++v)
        for (int u = 0; u < m.cols; ++u)
          d.at(u, v) = static_cast<float>(m.at<uint16_t>(v, u)) * 0.001f;  // millimetres
    }
    const std::string& conf = confidence_files.at(i);
    if (!conf.empty() && min_confidence > 0) {
      const cv::Mat c = ReadGreyPng(conf, 8);
      if (c.cols != d.width_px || c.rows != d.height_px)
        throw CaptureError(conf,
                           "confidence map of " + std::to_string(c.cols) + "x" +
                               std::to_string(c.rows) + " for a depth map of " +
                               std::to_string(d.width_px) + "x" + std::to_string(d.height_px));
      for (int v = 0; v < c.rows; ++v)
        for (int u = 0; u < c.cols; ++u)
          if (c.at<uint8_t>(v, u) < min_confidence) d.at(u, v) = 0.0f;
    }
    return d;
  }
};

/// A CoreMotion device-frame vector (x right and y up in portrait, z out of the screen) in this
/// project's camera frame. ARKit's camera x points right with the device in landscape right
/// (its top to the left): device -y; its y, device +x; its z, device +z. So ours is
/// (-y, -x, -z) of the device's.
Eigen::Vector3d CameraFromDevice(const Eigen::Vector3d& d) { return {-d.y(), -d.x(), -d.z()}; }

}  // namespace

Capture OpenStrayScannerRecording(const std::string& dir, const RecordingOptions& options) {
  Capture cap;
  cap.root = dir;
  cap.format = "Stray Scanner folder";
  const fs::path root(dir);
  // The depth frames, by name.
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
  // The first depth frame gives the depth size (the LiDAR's 256x192, or the low-res mode's).
  auto source = std::make_shared<StraySource>();
  source->min_confidence = options.keep_low_confidence ? 0 : 1;
  int dw = 0, dh = 0;
  {
    source->depth_files = {depth_by_name.begin()->second};
    source->confidence_files = {""};
    const DepthImage first = source->ReadDepth(0);
    dw = first.width_px;
    dh = first.height_px;
  }
  // The colour camera's intrinsics and size, to scale them to the depth map's.
  bool ok = false;
  double k_rgb[4] = {NAN, NAN, NAN, NAN};  // fx fy cx cy
  const std::string cm_path = (root / "camera_matrix.csv").string();
  const std::string cm = Slurp(cm_path, &ok);
  if (ok) {
    const auto rows = ParseCsv(cm);
    double m[3][3] = {};
    bool good = rows.size() >= 3;
    for (int r = 0; r < 3 && good; ++r) {
      good = rows[r].size() >= 3;
      for (int c = 0; c < 3 && good; ++c)
        good = Number(rows[r][c], &m[r][c]) && std::isfinite(m[r][c]);
    }
    if (!good) throw CaptureError(cm_path, "not a 3 x 3 camera matrix");
    k_rgb[0] = m[0][0], k_rgb[1] = m[1][1], k_rgb[2] = m[0][2], k_rgb[3] = m[1][2];
  }
  int rgb_w = 0, rgb_h = 0;
  const bool have_video = Mp4VideoSize((root / "rgb.mp4").string(), &rgb_w, &rgb_h);
  if (have_video && (rgb_w > rgb_h) != (dw > dh)) std::swap(rgb_w, rgb_h);  // a rotated track
  // Odometry: per-frame poses and, in newer versions, per-frame intrinsics (which win).
  struct Row {
    double t = NAN;
    Eigen::Vector3d p = Eigen::Vector3d::Constant(NAN);
    Eigen::Vector4d q = Eigen::Vector4d::Constant(NAN);  // x y z w
    double k[4] = {NAN, NAN, NAN, NAN};
  };
  std::map<std::string, Row> odometry;
  const std::string od_path = (root / "odometry.csv").string();
  const std::string od = Slurp(od_path, &ok);
  if (ok) {
    const auto rows = ParseCsv(od);
    if (rows.empty()) throw CaptureError(od_path, "empty");
    std::map<std::string, size_t> col;
    for (size_t i = 0; i < rows[0].size(); ++i) col[Trim(rows[0][i])] = i;
    for (const char* need : {"timestamp", "frame", "x", "y", "z", "qx", "qy", "qz", "qw"})
      if (!col.count(need))
        throw CaptureError(od_path, std::string("its header has no \"") + need + "\" column");
    for (size_t r = 1; r < rows.size(); ++r) {
      const auto& row = rows[r];
      auto get = [&](const char* name, double* v) {
        const auto it = col.find(name);
        if (it == col.end() || it->second >= row.size()) return false;
        if (!Number(row[it->second], v))
          throw CaptureError(od_path,
                             "row " + std::to_string(r + 1) + ": \"" + row[it->second] +
                                 "\" in column " + name + " is not a number");
        return true;
      };
      if (col["frame"] >= row.size())
        throw CaptureError(od_path, "row " + std::to_string(r + 1) + " is short");
      Row o;
      get("timestamp", &o.t);
      get("x", &o.p.x()), get("y", &o.p.y()), get("z", &o.p.z());
      get("qx", &o.q[0]), get("qy", &o.q[1]), get("qz", &o.q[2]), get("qw", &o.q[3]);
      get("fx", &o.k[0]), get("fy", &o.k[1]), get("cx", &o.k[2]), get("cy", &o.k[3]);
      // Frame numbers as the depth files name them ("000005", or 5).
      std::string name = Trim(row[col["frame"]]);
      double num = 0.0;
      if (Number(name, &num) && std::isfinite(num)) {
        // A frame number is a whole number the depth files can name (at most nine digits):
        // cast to size_t, a negative or huge one would name some other frame.
        if (!(num >= 0.0 && num < 1e9 && num == std::floor(num)))
          throw CaptureError(od_path,
                             "row " + std::to_string(r + 1) + ": frame \"" + name +
                                 "\" is not a frame number (0 to 999999999)");
        name = FrameName(static_cast<size_t>(num));
      }
      odometry[name] = o;
    }
    size_t missing = 0;
    std::string first_missing;
    for (const auto& [name, o] : odometry)
      if (!depth_by_name.count(name) && missing++ == 0) first_missing = name;
    if (missing > 0)
      cap.warnings.push_back(od_path + ": " + std::to_string(missing) + " of " +
                             std::to_string(odometry.size()) +
                             " rows have no depth frame (the first: frame " + first_missing +
                             ", no depth/" + first_missing + ".png); they are left out");
  }
  // The scale from the colour camera to the depth map.
  auto scale_of = [&](const double k[4]) {
    if (rgb_w > 0) return static_cast<double>(dw) / rgb_w;
    return static_cast<double>(dw) / (2.0 * k[2]);  // estimated from the principal point
  };
  const Row* first_row = odometry.empty() ? nullptr : &odometry.begin()->second;
  const double* k0 = first_row && std::isfinite(first_row->k[0]) ? first_row->k : k_rgb;
  if (!std::isfinite(k0[0]))
    throw CaptureError(dir,
                       "no intrinsics: neither camera_matrix.csv nor fx, fy, cx, cy in "
                       "odometry.csv");
  if (!have_video)
    cap.warnings.push_back(
        "no rgb.mp4: the colour camera's size, to which its intrinsics refer, "
        "is taken as twice its principal point (about 0.5% uncertain)");
  const double s = scale_of(k0);
  // Pixel centres: u_depth + 0.5 = s (u_rgb + 0.5).
  cap.info.depth =
      Intrinsics{dw, dh, s * k0[0], s * k0[1], s * (k0[2] + 0.5) - 0.5, s * (k0[3] + 0.5) - 0.5};
  try {
    cap.info.depth.Check();
  } catch (const std::invalid_argument& e) {
    throw CaptureError(dir, std::string("the intrinsics scaled to the depth map: ") + e.what());
  }
  cap.info.depth_scale_m = 0.001;
  std::vector<std::string> names;
  for (const auto& [name, file] : depth_by_name) names.push_back(name);
  source->depth_files.clear();
  source->confidence_files.clear();
  int with_pose = 0;
  for (size_t k : PickedFrames(names.size(), options)) {
    const std::string& name = names[k];
    FrameInfo f;
    f.name = name;
    f.depth_path = depth_by_name[name];
    const auto it = odometry.find(name);
    if (it != odometry.end()) {
      const Row& o = it->second;
      if (std::isfinite(o.t)) f.timestamp_s = o.t;
      if (o.p.allFinite() && o.q.allFinite() && o.q.norm() > 0.5) {
        const Eigen::Quaterniond q(o.q[3], o.q[0], o.q[1], o.q[2]);
        const Eigen::Matrix3d world_from_camera =
            q.normalized().toRotationMatrix() * ArkitFromCamera();
        CameraPoseInWorld pose;
        pose.rotation = world_from_camera;
        pose.position_m = o.p;
        f.world_from_camera = pose;
        // ARKit's world has y up: gravity is its -y, seen from the camera.
        f.gravity_in_camera = world_from_camera.transpose() * Eigen::Vector3d(0.0, -1.0, 0.0);
        ++with_pose;
      }
    }
    const fs::path conf = root / "confidence" / (name + ".png");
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
      std::string(first_row && std::isfinite(first_row->k[0])
                      ? "odometry.csv (per frame, the first)"
                      : "camera_matrix.csv") +
      ", scaled by " + std::to_string(s) + " to the depth map" +
      (have_video ? " (rgb.mp4 is " + std::to_string(rgb_w) + "x" + std::to_string(rgb_h) + ")"
                  : ""));
  cap.streams.push_back("poses: odometry.csv (" + std::to_string(with_pose) + " of " +
                        std::to_string(cap.frames.size()) +
                        " frames; gravity from ARKit's world up)");
  // Frames without a pose: gravity from imu.csv, whose samples are (user acceleration + gravity)
  // x 9.81 in the device frame (CoreMotion's deviceMotion; newer versions the raw
  // accelerometer, the same at rest): pointing down. Averaged within the window of the frame.
  std::vector<std::pair<double, Eigen::Vector3d>> imu;
  const std::string imu_path = (root / "imu.csv").string();
  const std::string imu_text = Slurp(imu_path, &ok);
  if (ok) {
    const auto rows = ParseCsv(imu_text);
    for (size_t r = 1; r < rows.size(); ++r) {
      double v[4];
      bool good = rows[r].size() >= 4;
      for (int i = 0; i < 4 && good; ++i) good = Number(rows[r][i], &v[i]) && std::isfinite(v[i]);
      if (good) imu.emplace_back(v[0], Eigen::Vector3d(v[1], v[2], v[3]));
    }
    std::sort(
        imu.begin(), imu.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  }
  int from_imu = 0;
  for (FrameInfo& f : cap.frames) {
    if (f.gravity_in_camera || !f.timestamp_s || imu.empty()) continue;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    for (auto it = std::lower_bound(imu.begin(),
                                    imu.end(),
                                    *f.timestamp_s - options.gravity_window_s,
                                    [](const auto&a, double t) { return a.first < t; });
         it != imu.end() && it->first <= *f.timestamp_s + options.gravity_window_s;
         ++it)
      sum += it->second, ++n;
    if (n == 0 || !(sum.norm() > 0.0)) continue;
    f.gravity_in_camera = CameraFromDevice(sum).normalized();
    ++from_imu;
  }
  const int without = static_cast<int>(cap.frames.size()) - with_pose;
  if (without > 0)
    cap.warnings.push_back(std::to_string(without) +
                           " frames have no pose (nan in odometry.csv: the app's low-res mode); " +
                           std::to_string(from_imu) + " of them take gravity from imu.csv" +
                           (from_imu < without ? ", the others estimate it from the ground" : ""));
  if (ok)
    cap.streams.push_back("imu.csv: " + std::to_string(imu.size()) +
                          " samples (gravity for frames without a pose)");
  return cap;
}

// ---- TUM RGB-D -------------------------------------------------------------------------------

namespace {

class FileDepthSource : public FrameSource {
 public:
  std::vector<std::string> files;
  float units_m = 0.0002f;  // TUM: 5000 per metre
  DepthImage ReadDepth(size_t i) const override {
    const cv::Mat m = ReadGreyPng(files.at(i), 16);
    DepthImage d(m.cols, m.rows);
    for (int v = 0; v < m.rows; ++v)
      for (int u = 0; u < m.cols; ++u)
        d.at(u, v) = static_cast<float>(m.at<uint16_t>(v, u)) * units_m;
    return d;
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

}  // namespace

Capture OpenTumRecording(const std::string& dir, const RecordingOptions& options) {
  Capture cap;
  cap.root = dir;
  cap.format = "TUM RGB-D folder";
  const fs::path root(dir);
  bool ok = false;
  const std::string depth_txt = (root / "depth.txt").string();
  const auto lines = SpaceSeparated(Slurp(depth_txt, &ok));
  if (!ok) throw CaptureError(depth_txt, "cannot be read");
  // Intrinsics: calibration.txt or camera.txt, "fx fy cx cy" (the ETH3D / TUM-format
  // convention); the depth size from the first depth image.
  double k[4] = {NAN, NAN, NAN, NAN};
  std::string calib;
  for (const char* name : {"calibration.txt", "camera.txt", "intrinsics.txt"}) {
    const std::string path = (root / name).string();
    const auto c = SpaceSeparated(Slurp(path, &ok));
    if (!ok) continue;
    calib = path;
    if (c.empty() || c[0].size() < 4) throw CaptureError(path, "expected one line \"fx fy cx cy\"");
    for (int i = 0; i < 4; ++i)
      if (!Number(c[0][i], &k[i]) || !std::isfinite(k[i]))
        throw CaptureError(path, "\"" + c[0][i] + "\" is not a number");
    break;
  }
  if (calib.empty())
    throw CaptureError(dir, "no intrinsics file (calibration.txt or camera.txt: \"fx fy cx cy\")");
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
  const cv::Mat first = ReadGreyPng(frames[0].second, 16);
  cap.info.depth = Intrinsics{first.cols, first.rows, k[0], k[1], k[2], k[3]};
  try {
    cap.info.depth.Check();
  } catch (const std::invalid_argument& e) {
    throw CaptureError(calib, e.what());
  }
  cap.info.depth_scale_m = 1.0 / 5000.0;
  // Poses: groundtruth.txt (timestamp tx ty tz qx qy qz qw, the camera's optical frame in the
  // world), the nearest within 20 ms of each frame.
  std::vector<std::pair<double, CameraPoseInWorld>> poses;
  const std::string gt = (root / "groundtruth.txt").string();
  for (const auto& l : SpaceSeparated(Slurp(gt, &ok))) {
    double v[8];
    bool good = l.size() >= 8;
    for (int i = 0; i < 8 && good; ++i) good = Number(l[i], &v[i]) && std::isfinite(v[i]);
    if (!good) continue;
    CameraPoseInWorld p;
    p.position_m = Eigen::Vector3d(v[1], v[2], v[3]);
    p.rotation = Eigen::Quaterniond(v[7], v[4], v[5], v[6]).normalized().toRotationMatrix();
    poses.emplace_back(v[0], p);
  }
  std::sort(
      poses.begin(), poses.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  int with_pose = 0;
  for (size_t i : PickedFrames(frames.size(), options)) {
    FrameInfo f;
    f.name = FrameName(i);
    f.depth_path = frames[i].second;
    f.timestamp_s = frames[i].first;
    auto it =
        std::lower_bound(poses.begin(), poses.end(), frames[i].first, [](const auto& a, double t) {
          return a.first < t;
        });
    const CameraPoseInWorld* best = nullptr;
    double gap = 0.02;
    for (auto c : {it, it == poses.begin() ? it : it - 1})
      if (c != poses.end() && std::abs(c->first - frames[i].first) <= gap)
        gap = std::abs(c->first - frames[i].first), best = &c->second;
    if (best) f.world_from_camera = *best, ++with_pose;
    source->files.push_back(f.depth_path);
    cap.frames.push_back(f);
  }
  cap.source = source;
  cap.streams.push_back("depth: depth.txt (" + std::to_string(frames.size()) +
                        " images, 5000 units per metre)");
  cap.streams.push_back("intrinsics: " + calib);
  cap.streams.push_back(poses.empty()
                            ? std::string("poses: none (no groundtruth.txt)")
                            : "poses: groundtruth.txt (" + std::to_string(with_pose) + " of " +
                                  std::to_string(cap.frames.size()) + " frames within 20 ms)");
  cap.streams.push_back("gravity: none in the folder (estimated from the ground)");
  return cap;
}

}  // namespace forsense3d::detail
