#include "forsense3d/io/point_cloud.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "forsense3d/core/module.hpp"
#include "forsense3d/io/atomic_write.hpp"
#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/text.hpp"

namespace forsense3d {
namespace {

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string Extension(const std::string& path) {
  return Lower(std::filesystem::path(path).extension().string());
}

template <typename T>
T Get(const std::string& b, size_t at) {
  T v;
  std::memcpy(&v, b.data() + at, sizeof(T));  // LAS is little-endian, as is this machine
  return v;
}
template <typename T>
void Put(std::string& b, size_t at, T v) {
  std::memcpy(b.data() + at, &v, sizeof(T));
}

/// Least record length of each LAS point data format (0-10).
int MinRecordLength(int format) {
  static const int kLen[] = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};
  return format >= 0 && format <= 10 ? kLen[format] : -1;
}

}  // namespace

PointCloudData ReadPly(const std::string& path) {
  // PCL's PLY reader lives in the module "ply" (point_cloud_pcl.cpp), loaded by the first call.
  static const auto read =
      ModuleFunction<void(const std::string&, PointCloudData*)>("ply", "forsense3d_read_ply");
  PointCloudData cloud;
  read(path, &cloud);
  return cloud;
}

void PointCloudData::ComputeBounds() {
  if (points_m.empty()) return;
  min_m = max_m = points_m.front();
  for (const Eigen::Vector3d& p : points_m) {
    min_m = min_m.cwiseMin(p);
    max_m = max_m.cwiseMax(p);
  }
}

bool IsPointCloudPath(const std::string& path) {
  const std::string e = Extension(path);
  return e == ".las" || e == ".laz" || e == ".pcd" || e == ".ply" || e == ".xyz" || e == ".txt" ||
         e == ".pts" || e == ".asc" || e == ".csv";
}

PointCloudData ReadPointCloud(const std::string& path) {
  const std::string e = Extension(path);
  if (e == ".laz")
    throw CaptureError(path,
                       "LAZ (compressed LAS) is not supported: decompress it to .las first "
                       "(for example with laszip or PDAL)");
  if (e == ".las") return ReadLas(path);
  if (e == ".pcd") return ReadPcd(path);
  if (e == ".ply") return ReadPly(path);
  if (e == ".xyz" || e == ".txt" || e == ".pts" || e == ".asc" || e == ".csv") return ReadXyz(path);
  throw CaptureError(path,
                     "unknown point cloud extension \"" + e +
                         "\" (use .las, .pcd, .ply, or .xyz/.txt/.pts/.asc/.csv for ASCII)");
}

PointCloudData ReadLas(const std::string& path) {
  const std::string b = ReadFileWhole(path, kMaxPointCloudFileBytes);
  if (b.size() < 227)
    throw CaptureError(path, "too short for a LAS header (" + std::to_string(b.size()) + " bytes)");
  if (b.compare(0, 4, "LASF") != 0)
    throw CaptureError(path, "not a LAS file (no \"LASF\" signature)");
  const int major = static_cast<uint8_t>(b[24]), minor = static_cast<uint8_t>(b[25]);
  if (major != 1 || minor < 0 || minor > 4)
    throw CaptureError(path,
                       "LAS version " + std::to_string(major) + "." + std::to_string(minor) +
                           " is not supported (1.0-1.4 are)");
  const uint16_t header_size = Get<uint16_t>(b, 94);
  // Nothing past the header is read before the file is known to hold it (a 1.4 header's
  // 64-bit point count lies at byte 247).
  if (header_size < 227 || header_size > b.size())
    throw CaptureError(path,
                       "malformed LAS header (header size " + std::to_string(header_size) +
                           ", the file has " + std::to_string(b.size()) + " bytes)");
  const uint32_t offset = Get<uint32_t>(b, 96);
  const uint8_t format_byte = static_cast<uint8_t>(b[104]);
  if (format_byte & 0xC0)
    throw CaptureError(path,
                       "the points are LAZ-compressed, which is not supported: decompress "
                       "the file first");
  const int format = format_byte & 0x3F;
  const uint16_t record = Get<uint16_t>(b, 105);
  uint64_t count = Get<uint32_t>(b, 107);
  if (minor >= 4 && header_size >= 375) {
    const uint64_t count14 = Get<uint64_t>(b, 247);
    if (count14 > 0) count = count14;
  }
  if (!((format >= 0 && format <= 3) || (format >= 6 && format <= 8)))
    throw CaptureError(
        path,
        "LAS point data format " + std::to_string(format) + " is not supported (0-3 and 6-8 are)");
  if (header_size < 227 || offset < header_size)
    throw CaptureError(path,
                       "malformed LAS header (header size " + std::to_string(header_size) +
                           ", point data offset " + std::to_string(offset) + ")");
  if (record < MinRecordLength(format))
    throw CaptureError(path,
                       "point record length " + std::to_string(record) +
                           " is too short for point format " + std::to_string(format));
  if (offset > b.size() || count > (b.size() - offset) / record)
    throw CaptureError(path,
                       "truncated: the header promises " + std::to_string(count) + " points of " +
                           std::to_string(record) + " bytes from byte " + std::to_string(offset) +
                           ", the file has " + std::to_string(b.size()) + " bytes");
  const double sx = Get<double>(b, 131), sy = Get<double>(b, 139), sz = Get<double>(b, 147);
  const double ox = Get<double>(b, 155), oy = Get<double>(b, 163), oz = Get<double>(b, 171);
  if (!(sx > 0 && sy > 0 && sz > 0) || !std::isfinite(sx + sy + sz) || !std::isfinite(ox + oy + oz))
    throw CaptureError(
        path, "malformed LAS header (scale factors must be positive and finite, offsets finite)");
  PointCloudData out;
  out.points_m.reserve(count);
  for (uint64_t i = 0; i < count; ++i) {
    const size_t at = offset + i * record;
    out.points_m.emplace_back(ox + sx * Get<int32_t>(b, at),
                              oy + sy * Get<int32_t>(b, at + 4),
                              oz + sz * Get<int32_t>(b, at + 8));
  }
  if (out.points_m.empty()) throw CaptureError(path, "holds no points");
  out.format = "LAS " + std::to_string(major) + "." + std::to_string(minor) + ", point format " +
               std::to_string(format);
  out.ComputeBounds();
  return out;
}

void WriteLas(const std::string& path, const std::vector<Eigen::Vector3d>& pts, double scale) {
  if (!(scale > 0.0)) throw std::invalid_argument("WriteLas: scale must be positive");
  if (pts.size() > 0xFFFFFFFFull)
    throw std::invalid_argument("WriteLas: LAS 1.2 holds at most 2^32 - 1 points");
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
  if (!pts.empty()) {
    lo = hi = pts.front();
    for (const auto& p : pts) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  }
  const Eigen::Vector3d off = (0.5 * (lo + hi) / 1000.0).array().round() * 1000.0;
  const size_t header = 227, record = 20;
  std::string b(header + record * pts.size(), '\0');
  std::memcpy(b.data(), "LASF", 4);
  b[24] = 1;
  b[25] = 2;
  std::memcpy(b.data() + 26, "forsense3d", 10);
  std::memcpy(b.data() + 58, "forsense3d WriteLas", 19);
  Put<uint16_t>(b, 94, static_cast<uint16_t>(header));
  Put<uint32_t>(b, 96, static_cast<uint32_t>(header));
  Put<uint32_t>(b, 100, 0);
  b[104] = 0;
  Put<uint16_t>(b, 105, static_cast<uint16_t>(record));
  Put<uint32_t>(b, 107, static_cast<uint32_t>(pts.size()));
  Put<uint32_t>(b, 111, static_cast<uint32_t>(pts.size()));  // all first returns
  for (int i = 0; i < 3; ++i) {
    Put<double>(b, 131 + 8 * i, scale);
    Put<double>(b, 155 + 8 * i, off[i]);
  }
  Put<double>(b, 179, hi.x()), Put<double>(b, 187, lo.x());
  Put<double>(b, 195, hi.y()), Put<double>(b, 203, lo.y());
  Put<double>(b, 211, hi.z()), Put<double>(b, 219, lo.z());
  for (size_t i = 0; i < pts.size(); ++i) {
    const size_t at = header + i * record;
    for (int k = 0; k < 3; ++k) {
      const double v = std::round((pts[i][k] - off[k]) / scale);
      if (std::abs(v) > 2147483647.0)
        throw std::invalid_argument("WriteLas: a coordinate does not fit at this scale");
      Put<int32_t>(b, at + size_t{4} * k, static_cast<int32_t>(v));
    }
    b[at + 14] = 0x09;  // return 1 of 1
  }
  WriteFileAtomic(path, b);
}

PointCloudData ReadXyz(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw CaptureError(path, "cannot be read");
  PointCloudData out;
  std::string line;
  size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    for (char& c : line)
      if (c == ',' || c == ';' || c == '\t' || c == '\r') c = ' ';
    const size_t first = line.find_first_not_of(' ');
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream ls(line);
    double x, y, z;
    if (!(ls >> x >> y >> z)) {
      if (out.points_m.empty() && n == 1) continue;  // a header line
      throw CaptureError(path, "line " + std::to_string(n) + " does not start with three numbers");
    }
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
      throw CaptureError(path, "line " + std::to_string(n) + " has a non-finite coordinate");
    out.points_m.emplace_back(x, y, z);
  }
  if (out.points_m.empty()) throw CaptureError(path, "holds no points");
  out.format = "ASCII x y z";
  out.ComputeBounds();
  return out;
}

}  // namespace forsense3d
