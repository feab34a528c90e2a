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

size_t TypeBytes(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32")
    return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

/// Parses a count from a header, or throws naming it.
uint64_t HeaderCount(const std::string& path, const std::string& text, const char* what) {
  size_t used = 0;
  unsigned long long v = 0;
  try {
    v = std::stoull(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size())
    throw CaptureError(path,
                       std::string("its header's ") + what + " \"" + text + "\" is not a count");
  return v;
}

/// PCL's readers can crash on a malformed header and allocate what its counts claim before
/// reading, so the header is checked here first: its fields, and that the counts fit in the
/// bytes the file holds after it.
void CheckHeader(const std::string& path, bool ply) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CaptureError(path, "cannot be read");
  std::error_code ec;
  const uint64_t file_size = std::filesystem::file_size(path, ec);
  std::string line;
  std::set<std::string> keys, vertex_props;
  bool in_vertex = false;
  std::string ply_format, pcd_data;
  // PLY: each element's count and its smallest row (binary: the properties' sizes, a list's
  // count; ASCII: a character and a separator per property).
  struct Element {
    std::string name;
    uint64_t count = 0;
    uint64_t min_binary = 0, properties = 0;
  };
  std::vector<Element> elements;
  uint64_t pcd_points = 0, pcd_fields = 0, pcd_types = 0, pcd_width = 0, pcd_height = 0;
  std::vector<uint64_t> pcd_sizes, pcd_counts;
  bool header_done = false;
  for (int n = 0; n < 200 && std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (ply) {
      if (n == 0 && key != "ply") break;
      if (key == "format") ls >> ply_format;
      if (key == "element") {
        std::string name, count;
        ls >> name >> count;
        in_vertex = name == "vertex";
        elements.push_back({name, HeaderCount(path, count, "element count"), 0, 0});
      } else if (key == "property" && !elements.empty()) {
        std::string type, name;
        ls >> type;
        if (type == "list") {
          std::string count_type, item_type;
          ls >> count_type >> item_type >> name;
          elements.back().min_binary += TypeBytes(count_type);
        } else {
          ls >> name;
          elements.back().min_binary += TypeBytes(type);
        }
        ++elements.back().properties;
        if (in_vertex) vertex_props.insert(name);
      }
      keys.insert(key);
      if (key == "end_header") {
        header_done = true;
        break;
      }
    } else {
      if (key.empty() || key[0] == '#') continue;
      keys.insert(key);
      if (key == "FIELDS")
        for (std::string f; ls >> f;) vertex_props.insert(f), ++pcd_fields;
      if (key == "SIZE" || key == "COUNT") {
        std::vector<uint64_t>& v = key == "SIZE" ? pcd_sizes : pcd_counts;
        for (std::string f; ls >> f;) v.push_back(HeaderCount(path, f, key.c_str()));
      }
      if (key == "TYPE")
        for (std::string f; ls >> f;) ++pcd_types;
      if (key == "POINTS" || key == "WIDTH" || key == "HEIGHT") {
        std::string count;
        ls >> count;
        (key == "POINTS"  ? pcd_points
         : key == "WIDTH" ? pcd_width
                          : pcd_height) = HeaderCount(path, count, key.c_str());
      }
      if (key == "DATA") {
        ls >> pcd_data;
        header_done = true;
        break;
      }
    }
  }
  const char* what = ply ? "PLY" : "PCD";
  const std::vector<std::string> need =
      ply ? std::vector<std::string>{"ply", "format", "element", "end_header"}
          : std::vector<std::string>{
                "FIELDS", "SIZE", "TYPE", "COUNT", "WIDTH", "HEIGHT", "POINTS", "DATA"};
  for (const std::string& k : need)
    if (!keys.count(k))
      throw CaptureError(
          path, std::string("not a readable ") + what + " file (no \"" + k + "\" in its header)");
  for (const char* f : {"x", "y", "z"})
    if (!vertex_props.count(f))
      throw CaptureError(path, std::string("the ") + what + " points have no " + f + " field");
  if (!header_done) throw CaptureError(path, std::string("its ") + what + " header does not end");
  const std::streamoff at = in.tellg();
  const uint64_t header_bytes = at > 0 ? static_cast<uint64_t>(at) : file_size;
  const uint64_t body = file_size > header_bytes ? file_size - header_bytes : 0;
  // The smallest body the header's counts need (overflow-safe: each term is checked alone).
  auto too_many = [&](uint64_t count, uint64_t per_row, const std::string& name) {
    if (per_row > 0 && count > body / per_row)
      throw CaptureError(path,
                         std::string("its ") + what + " header claims " + std::to_string(count) +
                             " " + name + ", but the " + std::to_string(body) +
                             " bytes after it hold at most " + std::to_string(body / per_row));
  };
  if (ply) {
    const bool ascii = ply_format == "ascii";
    for (const Element& e : elements)
      too_many(e.count,
               ascii ? 2 * std::max<uint64_t>(e.properties, 1) : e.min_binary,
               e.name == "vertex" ? "vertices" : e.name + " elements");
    return;
  }
  // PCL trusts these to agree (a header without COUNT, or with fewer sizes than fields, makes
  // its reader index an empty cloud).
  if (pcd_sizes.size() != pcd_fields || pcd_types != pcd_fields || pcd_counts.size() != pcd_fields)
    throw CaptureError(path,
                       "its PCD header gives " + std::to_string(pcd_fields) + " FIELDS but " +
                           std::to_string(pcd_sizes.size()) + " SIZE, " +
                           std::to_string(pcd_types) + " TYPE and " +
                           std::to_string(pcd_counts.size()) + " COUNT entries");
  if (pcd_height == 0 || pcd_width > pcd_points / pcd_height ||
      pcd_width * pcd_height != pcd_points)
    throw CaptureError(path,
                       "its PCD header's WIDTH x HEIGHT (" + std::to_string(pcd_width) + " x " +
                           std::to_string(pcd_height) + ") is not its POINTS (" +
                           std::to_string(pcd_points) + ")");
  uint64_t point_bytes = 0;  // each field's size times its count (both capped, no overflow)
  for (size_t i = 0; i < pcd_sizes.size(); ++i)
    point_bytes += std::min<uint64_t>(pcd_sizes[i], 1u << 20) *
                   (i < pcd_counts.size() ? std::min<uint64_t>(pcd_counts[i], 1u << 20) : 1);
  if (pcd_data == "binary")
    too_many(pcd_points, point_bytes, "points");
  else if (pcd_data == "binary_compressed")  // LZF packs at most about 100 bytes into one
    too_many(pcd_points, std::max<uint64_t>(point_bytes / 100, 1), "points");
  else
    too_many(pcd_points, 2 * std::max<uint64_t>(pcd_fields, 1), "points");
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
