// PCD and PLY through PCL (kept in its own file: PCL's io headers are heavy).
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/point_cloud.hpp"

namespace forsense3d {
namespace {

/// PCL's readers can crash on a malformed header, so the header is checked here first.
void CheckHeader(const std::string& path, bool ply) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CaptureError(path, "cannot be read");
  std::string line;
  std::set<std::string> keys, vertex_props;
  bool in_vertex = false;
  for (int n = 0; n < 200 && std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (ply) {
      if (n == 0 && key != "ply") break;
      if (key == "element") {
        std::string name;
        ls >> name;
        in_vertex = name == "vertex";
      } else if (key == "property" && in_vertex) {
        std::string type, name;
        ls >> type >> name;
        vertex_props.insert(name);
      }
      keys.insert(key);
      if (key == "end_header") break;
    } else {
      if (key.empty() || key[0] == '#') continue;
      keys.insert(key);
      if (key == "FIELDS")
        for (std::string f; ls >> f;) vertex_props.insert(f);
      if (key == "DATA") break;
    }
  }
  const char* what = ply ? "PLY" : "PCD";
  const std::vector<std::string> need =
      ply ? std::vector<std::string>{"ply", "format", "element", "end_header"}
          : std::vector<std::string>{"FIELDS", "SIZE", "TYPE", "WIDTH", "HEIGHT", "POINTS", "DATA"};
  for (const std::string& k : need)
    if (!keys.count(k))
      throw CaptureError(
          path, std::string("not a readable ") + what + " file (no \"" + k + "\" in its header)");
  for (const char* f : {"x", "y", "z"})
    if (!vertex_props.count(f))
      throw CaptureError(path, std::string("the ") + what + " points have no " + f + " field");
}

}  // namespace

PointCloudData ReadPcdOrPly(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw CaptureError(path, "cannot be read");
  pcl::PointCloud<pcl::PointXYZ> cloud;
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const bool ply = ext == ".ply";
  CheckHeader(path, ply);
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  const int rc = ply ? pcl::io::loadPLYFile(path, cloud) : pcl::io::loadPCDFile(path, cloud);
  if (rc < 0)
    throw CaptureError(path, std::string("not a readable ") + (ply ? "PLY" : "PCD") + " file");
  PointCloudData out;
  for (const pcl::PointXYZ& p : cloud.points)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))
      out.points_m.emplace_back(p.x, p.y, p.z);
  if (out.points_m.empty()) throw CaptureError(path, "holds no points");
  out.format = ply ? "PLY" : "PCD";
  out.ComputeBounds();
  return out;
}

}  // namespace forsense3d
