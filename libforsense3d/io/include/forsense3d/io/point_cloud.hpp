// Point clouds on disk (real tree scans): LAS 1.2-1.4 (uncompressed point formats 0-3 and 6-8,
// read and written here), PCD (its own reader), PLY (through PCL) and ASCII XYZ. LAZ is not
// supported.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace forsense3d {

struct PointCloudData {
  std::vector<Eigen::Vector3d> points_m;  ///< in the file's coordinates (metres)
  std::string format;                     ///< e.g. "LAS 1.2, point format 3"
  Eigen::Vector3d min_m = Eigen::Vector3d::Zero(), max_m = Eigen::Vector3d::Zero();
  void ComputeBounds();
};

/// The largest LAS or PCD file the readers take (they read the file whole): 16 GiB.
inline constexpr uint64_t kMaxPointCloudFileBytes = uint64_t{16} << 30;

/// By extension: .las, .pcd, .ply, and .xyz / .txt / .pts / .asc / .csv as ASCII. Throws
/// CaptureError (io/capture.hpp) naming the file: unreadable, truncated, malformed, empty,
/// LAZ (compressed LAS), or an unknown extension.
PointCloudData ReadPointCloud(const std::string& path);

/// LAS 1.2-1.4, point data formats 0-3 and 6-8 (extra bytes per record are skipped).
PointCloudData ReadLas(const std::string& path);
/// Writes LAS 1.2, point format 0, with coordinates rounded to `scale_m` (atomically).
void WriteLas(const std::string& path,
              const std::vector<Eigen::Vector3d>& points_m,
              double scale_m = 0.001);
/// ASCII: the first three numbers of each line are x y z (spaces, tabs or commas between);
/// empty lines, lines starting with '#' and a first line that is not numeric (a header) are
/// skipped; any other line that does not start with three numbers is an error.
PointCloudData ReadXyz(const std::string& path);
/// PCD v0.5-0.7 (its own reader, not PCL's): ASCII, binary or binary_compressed (LZF) data;
/// the x, y and z fields (F, I or U of any PCD size); COUNT may be left out (one value each),
/// WIDTH or POINTS alone gives the count. The header's counts are checked against the bytes
/// that follow before anything is allocated.
PointCloudData ReadPcd(const std::string& path);
/// PLY through PCL (x, y, z vertex properties), its header checked before PCL reads it.
PointCloudData ReadPly(const std::string& path);

/// Whether `path` names a point cloud ReadPointCloud reads (by extension; .laz included, so
/// that the reader can say it is not supported).
bool IsPointCloudPath(const std::string& path);

}  // namespace forsense3d
