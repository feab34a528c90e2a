// PCD (PCL's point cloud format, v0.5-0.7): the header, then ASCII, binary or binary_compressed
// (LZF) points, read here rather than through PCL, whose reader trusts the header's counts and
// crashes on damaged data. Format: pointclouds.org, "The PCD (Point Cloud Data) file format".
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/point_cloud.hpp"
#include "forsense3d/io/text.hpp"

namespace forsense3d {
namespace {

/// One FIELDS entry with its SIZE, TYPE and COUNT.
struct PcdField {
  std::string name;
  uint64_t size_bytes = 0;
  char type = 'F';  ///< 'F' float, 'I' signed, 'U' unsigned
  uint64_t count = 1;
  uint64_t offset_bytes = 0;  ///< within a point (binary), or its first value's index (ASCII)
};

struct PcdHeader {
  std::vector<PcdField> fields;
  uint64_t width = 0, height = 0, points = 0;
  std::string data;           ///< "ascii", "binary" or "binary_compressed"
  uint64_t point_bytes = 0;   ///< the fields' sizes times their counts
  uint64_t point_values = 0;  ///< the fields' counts
  size_t body_offset = 0;     ///< the first byte after the DATA line
};

constexpr uint64_t kMaxCount = 1u << 20;  // values in one field of one point

uint64_t ParseCount(const std::string& path, const std::string& text, const std::string& what) {
  if (text.empty() || text.size() > 19 || text.find_first_not_of("0123456789") != std::string::npos)
    throw CaptureError(path, "its PCD header's " + what + " \"" + text + "\" is not a count");
  return std::stoull(text);
}

std::vector<std::string> Words(std::istringstream& ls) {
  std::vector<std::string> w;
  for (std::string s; ls >> s;) w.push_back(s);
  return w;
}

/// One FIELDS entry from its SIZE, TYPE and COUNT, each checked.
PcdField FieldOf(const std::string& path,
                 const std::string& name,
                 const std::string& size,
                 const std::string& type,
                 const std::string& count) {
  PcdField f;
  f.name = name;
  f.size_bytes = ParseCount(path, size, "SIZE of " + f.name);
  f.count = ParseCount(path, count, "COUNT of " + f.name);
  if (type.size() != 1 || std::string("FIU").find(type[0]) == std::string::npos)
    throw CaptureError(
        path, "its PCD field " + f.name + " has TYPE \"" + type + "\" (F, I or U are PCD's types)");
  f.type = type[0];
  const bool ok_size = f.type == 'F' ? (f.size_bytes == 4 || f.size_bytes == 8)
                                     : (f.size_bytes == 1 || f.size_bytes == 2 ||
                                        f.size_bytes == 4 || f.size_bytes == 8);
  if (!ok_size)
    throw CaptureError(path,
                       "its PCD field " + f.name + " has SIZE " + std::to_string(f.size_bytes) +
                           " for TYPE " + f.type);
  if (f.count == 0 || f.count > kMaxCount)
    throw CaptureError(path,
                       "its PCD field " + f.name + " has COUNT " + std::to_string(f.count) +
                           " (1 to " + std::to_string(kMaxCount) + ")");
  return f;
}

PcdHeader ParseHeader(const std::string& path, const std::string& bytes) {
  PcdHeader h;
  std::vector<std::string> names, sizes, types, counts;
  bool have_width = false, have_height = false, have_points = false;
  size_t at = 0;
  for (int line_no = 1; at < bytes.size(); ++line_no) {
    const size_t end = bytes.find('\n', at);
    std::string line = bytes.substr(at, end == std::string::npos ? std::string::npos : end - at);
    at = end == std::string::npos ? bytes.size() : end + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key.empty() || key[0] == '#') continue;
    if (line_no > 1000) break;
    const std::vector<std::string> w = Words(ls);
    if (key == "VERSION" || key == "VIEWPOINT") {
      // The viewpoint is the sensor's pose; the points are kept in the file's coordinates.
    } else if (key == "FIELDS" || key == "COLUMNS") {
      names = w;
    } else if (key == "SIZE") {
      sizes = w;
    } else if (key == "TYPE") {
      types = w;
    } else if (key == "COUNT") {
      counts = w;
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      if (w.size() != 1)
        throw CaptureError(path,
                           "its PCD header's " + key + " line holds " + std::to_string(w.size()) +
                               " values, not one");
      const uint64_t v = ParseCount(path, w[0], key);
      if (key == "WIDTH") h.width = v, have_width = true;
      if (key == "HEIGHT") h.height = v, have_height = true;
      if (key == "POINTS") h.points = v, have_points = true;
    } else if (key == "DATA") {
      if (w.size() != 1 || (w[0] != "ascii" && w[0] != "binary" && w[0] != "binary_compressed"))
        throw CaptureError(path,
                           "its PCD header's DATA \"" + (w.empty() ? "" : w[0]) +
                               "\" is not ascii, binary or binary_compressed");
      h.data = w[0];
      h.body_offset = at;
      break;
    } else {
      throw CaptureError(path,
                         "not a readable PCD file (line " + std::to_string(line_no) + ", \"" +
                             line.substr(0, 40) + "\", is not a PCD header entry)");
    }
  }
  if (h.data.empty()) throw CaptureError(path, "not a readable PCD file (no DATA line)");
  if (names.empty()) throw CaptureError(path, "not a readable PCD file (no FIELDS in its header)");
  // COUNT may be left out (each field then holds one value), as in PCD v0.6.
  if (counts.empty()) counts.assign(names.size(), "1");
  if (sizes.size() != names.size() || types.size() != names.size() || counts.size() != names.size())
    throw CaptureError(path,
                       "its PCD header gives " + std::to_string(names.size()) + " FIELDS but " +
                           std::to_string(sizes.size()) + " SIZE, " + std::to_string(types.size()) +
                           " TYPE and " + std::to_string(counts.size()) + " COUNT entries");
  for (size_t i = 0; i < names.size(); ++i) {
    PcdField f = FieldOf(path, names[i], sizes[i], types[i], counts[i]);
    f.offset_bytes = h.data == "ascii" ? h.point_values : h.point_bytes;
    h.point_bytes += f.size_bytes * f.count;
    h.point_values += f.count;
    h.fields.push_back(f);
  }
  if (!have_points && have_width) {
    const uint64_t rows = have_height ? h.height : 1;
    if (rows > 0 && h.width > std::numeric_limits<uint64_t>::max() / rows)
      throw CaptureError(path, "its PCD header's WIDTH x HEIGHT overflows");
    h.points = h.width * rows;
  }
  if (!have_width) h.width = h.points, h.height = 1;
  if (!have_height) h.height = 1;
  if (!have_points && !have_width)
    throw CaptureError(path, "its PCD header gives neither POINTS nor WIDTH");
  if (h.height == 0 || h.width > h.points / h.height || h.width * h.height != h.points)
    throw CaptureError(path,
                       "its PCD header's WIDTH x HEIGHT (" + std::to_string(h.width) + " x " +
                           std::to_string(h.height) + ") is not its POINTS (" +
                           std::to_string(h.points) + ")");
  return h;
}

/// The index in `h.fields` of the field called `name`; throws when there is none.
size_t FieldIndex(const std::string& path, const PcdHeader& h, const char* name) {
  for (size_t i = 0; i < h.fields.size(); ++i)
    if (h.fields[i].name == name) return i;
  throw CaptureError(path, std::string("the PCD points have no ") + name + " field");
}

double ValueAt(const uint8_t* p, const PcdField& f) {
  // PCD's binary data is in the writer's byte order: little endian on every platform PCL runs.
  auto get = [p](auto v) {
    std::memcpy(&v, p, sizeof(v));
    return v;
  };
  if (f.type == 'F') return f.size_bytes == 4 ? double(get(float{})) : get(double{});
  if (f.type == 'I') {
    switch (f.size_bytes) {
      case 1:
        return get(int8_t{});
      case 2:
        return get(int16_t{});
      case 4:
        return get(int32_t{});
      default:
        return double(get(int64_t{}));
    }
  }
  switch (f.size_bytes) {
    case 1:
      return get(uint8_t{});
    case 2:
      return get(uint16_t{});
    case 4:
      return get(uint32_t{});
    default:
      return double(get(uint64_t{}));
  }
}

/// LZF (liblzf's format, as PCL writes binary_compressed): a control byte below 32 copies that
/// many plus one literal bytes; above, its top three bits (7: plus the next byte) plus two is a
/// length copied from a distance given by its low five bits and the next byte, plus one.
/// Every length and distance is checked against what is left.
std::vector<uint8_t> DecompressLzf(const std::string& path,
                                   const uint8_t* in,
                                   size_t in_bytes,
                                   size_t out_bytes) {
  std::vector<uint8_t> out(out_bytes);
  size_t i = 0, o = 0;
  auto fail = [&](const std::string& why) {
    throw CaptureError(path,
                       "its binary_compressed PCD data is damaged (" + why + " at byte " +
                           std::to_string(i) + " of " + std::to_string(in_bytes) + ")");
  };
  while (i < in_bytes) {
    const unsigned ctrl = in[i++];
    if (ctrl < 32) {
      const size_t n = ctrl + 1;
      if (n > in_bytes - i) fail("a literal run past the end of the data");
      if (n > out_bytes - o) fail("a literal run past the stated size");
      std::memcpy(out.data() + o, in + i, n);
      i += n;
      o += n;
      continue;
    }
    size_t n = ctrl >> 5;
    if (n == 7) {
      if (i >= in_bytes) fail("a cut back-reference");
      n += in[i++];
    }
    n += 2;
    if (i >= in_bytes) fail("a cut back-reference");
    const size_t distance = ((ctrl & 0x1fu) << 8) + in[i++] + 1;
    if (distance > o) fail("a back-reference before the start");
    if (n > out_bytes - o) fail("a back-reference past the stated size");
    for (size_t k = 0; k < n; ++k, ++o) out[o] = out[o - distance];  // may overlap itself
  }
  if (o != out_bytes)
    fail(std::to_string(o) + " bytes where the header states " + std::to_string(out_bytes));
  return out;
}

}  // namespace

PointCloudData ReadPcd(const std::string& path) {
  const std::string bytes = ReadFileWhole(path, kMaxPointCloudFileBytes);
  const PcdHeader h = ParseHeader(path, bytes);
  const size_t xyz[3] = {
      FieldIndex(path, h, "x"), FieldIndex(path, h, "y"), FieldIndex(path, h, "z")};
  const uint64_t body = bytes.size() - h.body_offset;
  // `slack`: bytes the data may lack (an ASCII file's last newline).
  auto too_many = [&](uint64_t per_point, uint64_t slack = 0) {
    if (per_point == 0) return;
    const uint64_t most = (body + slack) / per_point;
    if (h.points > most)
      throw CaptureError(path,
                         "its PCD header claims " + std::to_string(h.points) + " points, but the " +
                             std::to_string(body) + " bytes after it hold at most " +
                             std::to_string(most));
  };
  PointCloudData out;
  auto keep = [&](double x, double y, double z) {
    if (std::isfinite(x) && std::isfinite(y) && std::isfinite(z))
      out.points_m.emplace_back(x, y, z);
  };
  const auto* body_bytes = reinterpret_cast<const uint8_t*>(bytes.data()) + h.body_offset;
  if (h.data == "ascii") {
    // A character and a separator per value at least (the last newline may be missing).
    too_many(2 * h.point_values, 1);
    std::vector<double> v(h.point_values);
    size_t at = h.body_offset;
    const std::string_view text(bytes);
    for (uint64_t p = 0; p < h.points; ++p) {
      if (at >= bytes.size())
        throw CaptureError(path,
                           "its PCD data ends after " + std::to_string(p) + " of " +
                               std::to_string(h.points) + " points");
      const size_t end = std::min(bytes.find('\n', at), bytes.size());
      const std::string line(text.substr(at, end - at));
      at = end + 1;
      const char* c = line.c_str();
      for (uint64_t k = 0; k < h.point_values; ++k) {
        char* next = nullptr;
        v[k] = std::strtod(c, &next);
        if (next == c)
          throw CaptureError(path,
                             "its PCD point " + std::to_string(p) + " (the line after " +
                                 std::to_string(p) + " points) holds " + std::to_string(k) +
                                 " of its " + std::to_string(h.point_values) + " values");
        c = next;
      }
      keep(v[h.fields[xyz[0]].offset_bytes],
           v[h.fields[xyz[1]].offset_bytes],
           v[h.fields[xyz[2]].offset_bytes]);
    }
  } else if (h.data == "binary") {
    too_many(h.point_bytes);
    for (uint64_t p = 0; p < h.points; ++p) {
      const uint8_t* point = body_bytes + p * h.point_bytes;
      keep(ValueAt(point + h.fields[xyz[0]].offset_bytes, h.fields[xyz[0]]),
           ValueAt(point + h.fields[xyz[1]].offset_bytes, h.fields[xyz[1]]),
           ValueAt(point + h.fields[xyz[2]].offset_bytes, h.fields[xyz[2]]));
    }
  } else {
    // Two sizes, then the LZF data of the fields one after the other (each field's values for
    // every point, then the next field's). LZF's best case packs 264 bytes into 3.
    too_many(std::max<uint64_t>(h.point_bytes / 88, 1));
    if (body < 8)
      throw CaptureError(path, "its binary_compressed PCD data is cut before its sizes");
    uint32_t packed = 0, unpacked = 0;
    std::memcpy(&packed, body_bytes, 4);
    std::memcpy(&unpacked, body_bytes + 4, 4);
    if (packed > body - 8)
      throw CaptureError(path,
                         "its binary_compressed PCD data states " + std::to_string(packed) +
                             " bytes, but " + std::to_string(body - 8) + " follow");
    if (h.points > std::numeric_limits<uint64_t>::max() / std::max<uint64_t>(h.point_bytes, 1) ||
        unpacked != h.points * h.point_bytes)
      throw CaptureError(path,
                         "its binary_compressed PCD data unpacks to " + std::to_string(unpacked) +
                             " bytes, not the " + std::to_string(h.points) + " points x " +
                             std::to_string(h.point_bytes) + " bytes its header gives");
    if (unpacked / 88 > packed)
      throw CaptureError(path,
                         "its binary_compressed PCD data cannot unpack " + std::to_string(packed) +
                             " bytes to " + std::to_string(unpacked));
    const std::vector<uint8_t> soa = DecompressLzf(path, body_bytes + 8, packed, unpacked);
    auto at = [&](int axis, uint64_t p) {
      const PcdField& f = h.fields[xyz[axis]];
      // In the unpacked data a field starts after every point's values of the fields before it.
      return ValueAt(soa.data() + f.offset_bytes * h.points + p * f.size_bytes * f.count, f);
    };
    for (uint64_t p = 0; p < h.points; ++p) keep(at(0, p), at(1, p), at(2, p));
  }
  if (out.points_m.empty()) throw CaptureError(path, "holds no points");
  out.format = "PCD " + h.data;
  out.ComputeBounds();
  return out;
}

}  // namespace forsense3d
