// ROS 1 serialisation: fields in order, little-endian, no padding; strings and dynamic arrays
// a u32 count first. CDR (OMG XCDR1 as ROS 2 writes it): a 4-byte encapsulation header (0x00,
// 0x01 little endian or 0x00 big endian, two option bytes), then each primitive aligned to its
// size counted from the byte after the header; strings a u32 length that counts a closing NUL.
#include "forsense3d/io/ros_messages.hpp"

#include <cmath>
#include <cstring>

#include "byte_reader.hpp"

namespace forsense3d {
namespace {

using detail::ByteError;
using detail::ByteReader;

template <typename T>
T Swapped(T v) {
  uint8_t b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  std::memcpy(&v, b, sizeof(T));
  return v;
}

class MsgReader {
 public:
  MsgReader(const uint8_t* data, size_t size, RosSerialization s)
      : r_(data, size, 0, s == RosSerialization::kCdr ? 4 : 0), cdr_(s == RosSerialization::kCdr) {
    if (cdr_) {
      const uint8_t* h = r_.Bytes(4, "CDR encapsulation header");
      if (h[0] != 0 || h[1] > 1)
        throw ByteError(0,
                        "not a plain CDR payload (encapsulation " + std::to_string(h[0]) + "," +
                            std::to_string(h[1]) + ")");
      big_ = h[1] == 0;
    }
  }
  template <typename T>
  T Prim(const char* what) {
    if (cdr_) r_.Align(sizeof(T));
    const T v = r_.Le<T>(what);
    return big_ ? Swapped(v) : v;
  }
  uint32_t Count(const char* what, size_t min_each) {
    if (cdr_) r_.Align(4);
    if (!big_) return r_.Count(what, min_each);
    const uint64_t at = r_.offset();
    const uint32_t n = Swapped(r_.U32(what));
    if (min_each > 0 && n > r_.left() / min_each)
      throw ByteError(at,
                      std::string(what) + ": " + std::to_string(n) + " elements, only " +
                          std::to_string(r_.left()) + " bytes left");
    return n;
  }
  std::string String(const char* what) {
    const uint32_t n = Count(what, 1);
    const uint8_t* p = r_.Bytes(n, what);
    size_t len = n;
    if (cdr_ && len > 0 && p[len - 1] == 0) --len;  // CDR counts the closing NUL
    return std::string(reinterpret_cast<const char*>(p), len);
  }
  RosHeader Header() {
    RosHeader h;
    if (!cdr_) Prim<uint32_t>("header.seq");
    const int64_t sec =
        cdr_ ? Prim<int32_t>("header.stamp.sec") : Prim<uint32_t>("header.stamp.sec");
    const uint32_t nsec = Prim<uint32_t>("header.stamp.nsec");
    h.stamp_ns = sec < 0 ? 0 : static_cast<uint64_t>(sec) * 1000000000ull + nsec;
    h.frame_id = String("header.frame_id");
    return h;
  }
  std::vector<uint8_t> ByteArray(const char* what) {
    const uint32_t n = Count(what, 1);
    const uint8_t* p = r_.Bytes(n, what);
    return std::vector<uint8_t>(p, p + n);
  }
  template <size_t N>
  void Doubles(std::array<double, N>* out, const char* what) {
    for (double& v : *out) v = Prim<double>(what);
  }
  std::vector<double> DoubleSeq(const char* what) {
    const uint32_t n = Count(what, 8);
    std::vector<double> v(n);
    for (double& x : v) x = Prim<double>(what);
    return v;
  }
  Eigen::Vector3d Vector3(const char* what) {
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) v[i] = Prim<double>(what);
    return v;
  }
  /// geometry_msgs/Quaternion: x, y, z, w.
  Eigen::Vector4d Quaternion(const char* what) {
    Eigen::Vector4d q;
    for (int i = 0; i < 4; ++i) q[i] = Prim<double>(what);
    return q;
  }

 private:
  ByteReader r_;
  bool cdr_ = false, big_ = false;
};

template <typename F>
auto Decode(const char* type, F f) -> decltype(f()) {
  try {
    return f();
  } catch (const ByteError& e) {
    throw MessageError(std::string(type) + ": byte " + std::to_string(e.offset()) + ": " +
                       e.what());
  }
}

}  // namespace

Intrinsics RosCameraInfo::ToIntrinsics() const {
  Intrinsics out;
  out.width_px = static_cast<int>(width);
  out.height_px = static_cast<int>(height);
  out.fx_px = k[0];
  out.fy_px = k[4];
  out.cx_px = k[2];
  out.cy_px = k[5];
  try {
    out.Check();
  } catch (const std::invalid_argument& e) {
    throw MessageError(std::string("sensor_msgs/CameraInfo: no usable camera matrix K (") +
                       e.what() + ")");
  }
  return out;
}

RosImage DecodeImage(const uint8_t* data, size_t size, RosSerialization s) {
  return Decode("sensor_msgs/Image", [&] {
    MsgReader r(data, size, s);
    RosImage im;
    im.header = r.Header();
    im.height = r.Prim<uint32_t>("height");
    im.width = r.Prim<uint32_t>("width");
    im.encoding = r.String("encoding");
    im.big_endian = r.Prim<uint8_t>("is_bigendian") != 0;
    im.step = r.Prim<uint32_t>("step");
    im.data = r.ByteArray("data");
    return im;
  });
}

RosCameraInfo DecodeCameraInfo(const uint8_t* data, size_t size, RosSerialization s) {
  return Decode("sensor_msgs/CameraInfo", [&] {
    MsgReader r(data, size, s);
    RosCameraInfo c;
    c.header = r.Header();
    c.height = r.Prim<uint32_t>("height");
    c.width = r.Prim<uint32_t>("width");
    c.distortion_model = r.String("distortion_model");
    c.d = r.DoubleSeq("D");
    r.Doubles(&c.k, "K");
    std::array<double, 9> rect{};
    std::array<double, 12> proj{};
    r.Doubles(&rect, "R");
    r.Doubles(&proj, "P");
    // binning and the region of interest follow; nothing here uses them
    return c;
  });
}

RosImu DecodeImu(const uint8_t* data, size_t size, RosSerialization s) {
  return Decode("sensor_msgs/Imu", [&] {
    MsgReader r(data, size, s);
    RosImu imu;
    imu.header = r.Header();
    std::array<double, 4> orientation{};
    std::array<double, 9> cov{};
    r.Doubles(&orientation, "orientation");
    r.Doubles(&cov, "orientation_covariance");
    r.Vector3("angular_velocity");
    r.Doubles(&cov, "angular_velocity_covariance");
    imu.linear_acceleration = r.Vector3("linear_acceleration");
    return imu;
  });
}

RosPose DecodePoseStamped(const uint8_t* data, size_t size, RosSerialization s) {
  return Decode("geometry_msgs/PoseStamped", [&] {
    MsgReader r(data, size, s);
    RosPose p;
    p.header = r.Header();
    p.position_m = r.Vector3("pose.position");
    p.orientation_xyzw = r.Quaternion("pose.orientation");
    return p;
  });
}

RosPose DecodeOdometry(const uint8_t* data, size_t size, RosSerialization s) {
  return Decode("nav_msgs/Odometry", [&] {
    MsgReader r(data, size, s);
    RosPose p;
    p.header = r.Header();
    p.child_frame_id = r.String("child_frame_id");
    p.position_m = r.Vector3("pose.pose.position");
    p.orientation_xyzw = r.Quaternion("pose.pose.orientation");
    return p;  // the covariances and the twist that follow are not needed
  });
}

float DecodeFloat32(const uint8_t* data, size_t size, RosSerialization s) {
  return Decode("std_msgs/Float32", [&] {
    MsgReader r(data, size, s);
    return r.Prim<float>("data");
  });
}

RosKeyValue DecodeKeyValue(const uint8_t* data, size_t size, RosSerialization s) {
  return Decode("diagnostic_msgs/KeyValue", [&] {
    MsgReader r(data, size, s);
    RosKeyValue kv;
    kv.key = r.String("key");
    kv.value = r.String("value");
    return kv;
  });
}

RosTransform DecodeTransform(const uint8_t* data, size_t size, RosSerialization s) {
  return Decode("geometry_msgs/Transform", [&] {
    MsgReader r(data, size, s);
    RosTransform t;
    t.translation_m = r.Vector3("translation");
    t.rotation_xyzw = r.Quaternion("rotation");
    return t;
  });
}

DepthImage DepthFromImage(const RosImage& im, double units_m) {
  const bool u16 = im.encoding == "16UC1" || im.encoding == "mono16";
  const bool f32 = im.encoding == "32FC1";
  if (!u16 && !f32)
    throw MessageError("depth image in encoding \"" + im.encoding +
                       "\" (16UC1, mono16 or 32FC1 expected)");
  if (im.width == 0 || im.height == 0 || im.width > 16384 || im.height > 16384)
    throw MessageError("depth image of " + std::to_string(im.width) + " x " +
                       std::to_string(im.height) + " pixels");
  const size_t bpp = u16 ? 2 : 4;
  if (im.step < im.width * bpp || static_cast<uint64_t>(im.step) * im.height > im.data.size())
    throw MessageError("depth image of " + std::to_string(im.width) + " x " +
                       std::to_string(im.height) + " pixels with step " + std::to_string(im.step) +
                       " holds " + std::to_string(im.data.size()) + " bytes");
  if (u16 && !(units_m > 0.0 && std::isfinite(units_m)))
    throw MessageError("depth units of " + std::to_string(units_m) + " m");
  DepthImage d(static_cast<int>(im.width), static_cast<int>(im.height));
  const float units_f = static_cast<float>(units_m);
  if (u16 && !im.big_endian) {  // the usual case, in a loop that vectorises
    for (uint32_t v = 0; v < im.height; ++v) {
      const uint8_t* row = im.data.data() + static_cast<size_t>(v) * im.step;
      float* out = d.depth_m.data() + static_cast<size_t>(v) * im.width;
      for (uint32_t u = 0; u < im.width; ++u) {
        uint16_t q;
        std::memcpy(&q, row + size_t{2} * u, 2);
        out[u] = static_cast<float>(q) * units_f;
      }
    }
    return d;
  }
  for (uint32_t v = 0; v < im.height; ++v) {
    const uint8_t* row = im.data.data() + static_cast<size_t>(v) * im.step;
    for (uint32_t u = 0; u < im.width; ++u) {
      float z;
      if (u16) {
        uint16_t q;
        std::memcpy(&q, row + size_t{2} * u, 2);
        if (im.big_endian) q = Swapped(q);
        z = static_cast<float>(q) * units_f;  // as a capture's PNG is read
      } else {
        std::memcpy(&z, row + size_t{4} * u, 4);
        if (im.big_endian) z = Swapped(z);
        if (!std::isfinite(z) || z < 0.0f) z = 0.0f;
      }
      d.at(static_cast<int>(u), static_cast<int>(v)) = z;
    }
  }
  return d;
}

RgbImage RgbFromImage(const RosImage& im) {
  int channels = 0;
  bool bgr = false;
  if (im.encoding == "rgb8")
    channels = 3;
  else if (im.encoding == "bgr8")
    channels = 3, bgr = true;
  else if (im.encoding == "rgba8")
    channels = 4;
  else if (im.encoding == "bgra8")
    channels = 4, bgr = true;
  else
    throw MessageError("colour image in encoding \"" + im.encoding +
                       "\" (rgb8, bgr8, rgba8 or bgra8 expected)");
  if (im.width == 0 || im.height == 0 || im.width > 16384 || im.height > 16384 ||
      im.step < im.width * static_cast<uint32_t>(channels) ||
      static_cast<uint64_t>(im.step) * im.height > im.data.size())
    throw MessageError("colour image of " + std::to_string(im.width) + " x " +
                       std::to_string(im.height) + " pixels holds " +
                       std::to_string(im.data.size()) + " bytes");
  RgbImage out(static_cast<int>(im.width), static_cast<int>(im.height));
  for (uint32_t v = 0; v < im.height; ++v)
    for (uint32_t u = 0; u < im.width; ++u) {
      const uint8_t* p = im.data.data() + static_cast<size_t>(v) * im.step + size_t{u} * channels;
      uint8_t* q = out.at(static_cast<int>(u), static_cast<int>(v));
      q[0] = bgr ? p[2] : p[0];
      q[1] = p[1];
      q[2] = bgr ? p[0] : p[2];
    }
  return out;
}

}  // namespace forsense3d
