// PLY through PCL: the on-demand module "ply" (core/module.hpp), so that only a run that reads
// a PLY file loads PCL's io library and the VTK libraries it needs. PCD has its own reader
// (pcd.cpp).
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/ply_io.h>

#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

#include "forsense3d/core/module.hpp"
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

/// PCL's PLY reader can crash on a malformed header and allocates what its counts claim before
/// reading, so the header is checked here first: its fields, and that the counts fit in the
/// bytes the file holds after it.
void CheckPlyHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CaptureError(path, "cannot be read");
  std::error_code ec;
  const uint64_t file_size = std::filesystem::file_size(path, ec);
  std::string line;
  std::set<std::string> keys, vertex_props;
  bool in_vertex = false;
  std::string ply_format;
  // PLY: each element's count and its smallest row (binary: the properties' sizes, a list's
  // count; ASCII: a character and a separator per property).
  struct Element {
    std::string name;
    uint64_t count = 0;
    uint64_t min_binary = 0, properties = 0;
  };
  std::vector<Element> elements;
  bool header_done = false;
  for (int n = 0; n < 200 && std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    {
      if (n == 0 && key != "ply") break;
      // PCL's parser reads an unknown keyword into the element before it.
      static const std::set<std::string> kKeywords{
          "ply", "format", "comment", "obj_info", "element", "property", "end_header"};
      if (!key.empty() && !kKeywords.count(key))
        throw CaptureError(path,
                           "its PLY header's line " + std::to_string(n + 1) + " begins with \"" +
                               key + "\", not a PLY keyword");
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
          // PCL's reader aborts the process on most lists in a vertex (an assertion).
          if (in_vertex)
            throw CaptureError(path,
                               "its PLY vertices carry a list (\"" + name +
                                   "\"), which this reader does not take");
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
    }
  }
  const char* what = "PLY";
  const std::vector<std::string> need{"ply", "format", "element", "end_header"};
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
  // PCL's conversion indexes the first point of an empty cloud.
  for (const Element& e : elements)
    if (e.name == "vertex" && e.count == 0)
      throw CaptureError(path, "holds no points (0 vertices)");
  const bool ascii = ply_format == "ascii";
  for (const Element& e : elements)
    too_many(e.count,
             ascii ? 2 * std::max<uint64_t>(e.properties, 1) : e.min_binary,
             e.name == "vertex" ? "vertices" : e.name + " elements");
}

}  // namespace

FORSENSE3D_MODULE_BUILD_ENTRY

/// ReadPly (point_cloud.hpp), called through the module's entry.
extern "C" __attribute__((visibility("default"))) void forsense3d_read_ply(const std::string& path,
                                                                           PointCloudData* out) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw CaptureError(path, "cannot be read");
  CheckPlyHeader(path);
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  // Read as PCL's untyped cloud (its bytes and fields) and the coordinates taken from it here:
  // a typed cloud's Eigen-aligned points, allocated inside Debian's libpcl_io and freed here,
  // would pair two allocators where this file is built with AddressSanitizer.
  pcl::PCLPointCloud2 blob;
  if (pcl::io::loadPLYFile(path, blob) < 0) throw CaptureError(path, "not a readable PLY file");
  const pcl::PCLPointField* xyz[3] = {nullptr, nullptr, nullptr};
  for (const pcl::PCLPointField& f : blob.fields)
    for (int a = 0; a < 3; ++a)
      if (f.name == std::string(1, static_cast<char>('x' + a)) &&
          (f.datatype == pcl::PCLPointField::FLOAT32 || f.datatype == pcl::PCLPointField::FLOAT64))
        xyz[a] = &f;
  if (!xyz[0] || !xyz[1] || !xyz[2])
    throw CaptureError(path, "its vertices have no float or double x, y and z");
  const size_t n = static_cast<size_t>(blob.width) * blob.height;
  const size_t step = blob.point_step;
  for (const pcl::PCLPointField* f : xyz)
    if (f->offset + (f->datatype == pcl::PCLPointField::FLOAT64 ? 8u : 4u) > step)
      throw CaptureError(path, "not a readable PLY file (a coordinate beyond its point)");
  if (n > 0 && blob.data.size() / n < step)
    throw CaptureError(path, "not a readable PLY file (fewer bytes than points)");
  auto coordinate = [&](size_t i, const pcl::PCLPointField* f) {
    const uint8_t* at = blob.data.data() + i * step + f->offset;
    if (f->datatype == pcl::PCLPointField::FLOAT64) {
      double d = 0.0;
      std::memcpy(&d, at, sizeof d);
      return static_cast<float>(d);
    }
    float v = 0.0f;
    std::memcpy(&v, at, sizeof v);
    return v;
  };
  PointCloudData& cloud_out = *out;
  cloud_out = PointCloudData();
  cloud_out.points_m.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f p(coordinate(i, xyz[0]), coordinate(i, xyz[1]), coordinate(i, xyz[2]));
    if (p.allFinite()) cloud_out.points_m.emplace_back(p.x(), p.y(), p.z());
  }
  if (cloud_out.points_m.empty()) throw CaptureError(path, "holds no points");
  cloud_out.format = "PLY";
  cloud_out.ComputeBounds();
}

}  // namespace forsense3d
