#include "arkit_depth.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <opencv2/core.hpp>
#include <sstream>
#include <stdexcept>

#include "byte_reader.hpp"
#include "forsense3d/io/text.hpp"
#include "image_codec.hpp"

namespace forsense3d::detail {

namespace fs = std::filesystem;

DepthImage ReadNpyDepth(const std::string& file) {
  const std::string bytes = ReadFileWhole(file);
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

DepthImage ArkitDepthSource::ReadDepth(size_t i) const {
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

RgbImage ArkitDepthSource::ReadRgb(size_t i) const {
  const std::string& path = i < colour_files.size() ? colour_files[i] : std::string();
  if (path.empty()) return FrameSource::ReadRgb(i);
  return ReadColourFile(path, colour_width_px, colour_height_px);
}

Intrinsics ArkitDepthIntrinsics(const std::array<double, 4>& k,
                                int dw,
                                int dh,
                                int rgb_w,
                                const std::string& dir,
                                double* scale) {
  const double s =
      rgb_w > 0 ? static_cast<double>(dw) / rgb_w : static_cast<double>(dw) / (2.0 * k[2]);
  const Intrinsics depth{
      dw, dh, s * k[0], s * k[1], s * (k[2] + 0.5) - 0.5, s * (k[3] + 0.5) - 0.5};
  try {
    depth.Check();
  } catch (const std::invalid_argument& e) {
    throw CaptureError(dir, std::string("the intrinsics scaled to the depth map: ") + e.what());
  }
  *scale = s;
  return depth;
}

void ArkitDepthPngs(const DepthImage& d, cv::Mat* millimetres, cv::Mat* confidence) {
  *millimetres = cv::Mat(d.height_px, d.width_px, CV_16UC1);
  *confidence = cv::Mat(d.height_px, d.width_px, CV_8UC1);
  for (int v = 0; v < d.height_px; ++v)
    for (int u = 0; u < d.width_px; ++u) {
      const double q = std::round(d.at(u, v) * 1000.0);
      const bool ok = std::isfinite(q) && q >= 1.0 && q <= 65535.0;
      millimetres->at<uint16_t>(v, u) = ok ? static_cast<uint16_t>(q) : 0;
      confidence->at<uint8_t>(v, u) = ok ? 2 : 0;
    }
}

ArkitColourCamera ArkitColourCameraFor(const CaptureInfo& info) {
  const Intrinsics& k = info.depth;
  double m = k.width_px == 256 ? 7.5 : 4.0;
  if (info.rgb && info.rgb->width_px > 0) m = static_cast<double>(info.rgb->width_px) / k.width_px;
  ArkitColourCamera c;
  c.width_px = static_cast<int>(std::lround(k.width_px * m));
  c.height_px = static_cast<int>(std::lround(k.height_px * m));
  m = static_cast<double>(c.width_px) / k.width_px;  // exactly what the reader takes
  c.k = {k.fx_px * m, k.fy_px * m, (k.cx_px + 0.5) * m - 0.5, (k.cy_px + 0.5) * m - 0.5};
  c.fits = info.rgb && info.rgb->width_px == c.width_px && info.rgb->height_px == c.height_px;
  return c;
}

Eigen::Matrix3d ArkitFromWorld(const Capture& cap) {
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < cap.frames.size(); ++i)
    if (cap.frames[i].world_from_camera)
      if (const auto g = cap.Gravity(i))
        up -= cap.frames[i].world_from_camera->rotation * g->normalized();
  if (!(up.norm() > 0.0)) return Eigen::Matrix3d::Identity();
  return Eigen::Quaterniond::FromTwoVectors(up.normalized(), Eigen::Vector3d::UnitY())
      .toRotationMatrix();
}

}  // namespace forsense3d::detail
