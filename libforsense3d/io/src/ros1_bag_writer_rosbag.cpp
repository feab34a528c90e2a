// The ROS 1 bag writer through Debian's rosbag storage library: the on-demand module "rosbag"
// (core/module.hpp), so that only a run that writes a bag loads it. The only file that includes
// the ROS headers (boost, pluginlib).
#include <diagnostic_msgs/KeyValue.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Transform.h>
#include <rosbag/bag.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <std_msgs/Float32.h>

#include <filesystem>
#include <stdexcept>

#include "forsense3d/core/module.hpp"
#include "forsense3d/io/ros1_bag_writer.hpp"
#include "ros1_bag_backend.hpp"

namespace forsense3d {
namespace {

ros::Time RosTime(uint64_t ns) {
  return ros::Time(static_cast<uint32_t>(ns / 1000000000ull),
                   static_cast<uint32_t>(ns % 1000000000ull));
}

std_msgs::Header Header(const RosHeader& h) {
  std_msgs::Header out;
  out.stamp = RosTime(h.stamp_ns);
  out.frame_id = h.frame_id;
  return out;
}

}  // namespace

struct RosbagWriter final : detail::Ros1BagBackend {
  RosbagWriter(const std::string& path, const Ros1BagWriterParams& params);
  ~RosbagWriter() override;
  void WriteImage(const std::string& topic, uint64_t time_ns, const RosImage& image) override;
  void WriteCameraInfo(const std::string& topic,
                       uint64_t time_ns,
                       const RosCameraInfo& info) override;
  void WriteImu(const std::string& topic, uint64_t time_ns, const RosImu& imu) override;
  void WritePose(const std::string& topic, uint64_t time_ns, const RosPose& pose) override;
  void WriteFloat32(const std::string& topic, uint64_t time_ns, float value) override;
  void WriteKeyValue(const std::string& topic, uint64_t time_ns, const RosKeyValue& kv) override;
  void WriteTransform(const std::string& topic, uint64_t time_ns, const RosTransform& t) override;
  void Close() override;

  std::string path, partial;
  rosbag::Bag bag;
  bool closed = false;
  template <typename M>
  void Write(const std::string& topic, uint64_t time_ns, const M& m) {
    try {
      bag.write(topic, RosTime(time_ns), m);
    } catch (const std::exception& e) {
      throw std::runtime_error(path + ": cannot be written: " + e.what());
    }
  }
};

RosbagWriter::RosbagWriter(const std::string& path_in, const Ros1BagWriterParams& params) {
  path = path_in;
  partial = path + ".partial";
  try {
    bag.open(partial, rosbag::bagmode::Write);
    bag.setCompression(params.compression == BagCompression::kLz4 ? rosbag::compression::LZ4
                       : params.compression == BagCompression::kBz2
                           ? rosbag::compression::BZ2
                           : rosbag::compression::Uncompressed);
    bag.setChunkThreshold(params.chunk_threshold_bytes);
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": cannot be written: " + e.what());
  }
}

RosbagWriter::~RosbagWriter() {
  if (!closed) {
    try {
      bag.close();
    } catch (...) {
    }
    std::error_code ec;
    std::filesystem::remove(partial, ec);
  }
}

void RosbagWriter::WriteImage(const std::string& topic, uint64_t time_ns, const RosImage& im) {
  sensor_msgs::Image m;
  m.header = Header(im.header);
  m.height = im.height;
  m.width = im.width;
  m.encoding = im.encoding;
  m.is_bigendian = im.big_endian;
  m.step = im.step;
  m.data = im.data;
  Write(topic, time_ns, m);
}

void RosbagWriter::WriteCameraInfo(const std::string& topic,
                                   uint64_t time_ns,
                                   const RosCameraInfo& c) {
  sensor_msgs::CameraInfo m;
  m.header = Header(c.header);
  m.height = c.height;
  m.width = c.width;
  m.distortion_model = c.distortion_model;
  m.D = c.d;
  for (size_t i = 0; i < 9; ++i) m.K[i] = c.k[i];
  m.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  m.P = {c.k[0], 0, c.k[2], 0, 0, c.k[4], c.k[5], 0, 0, 0, 1, 0};
  Write(topic, time_ns, m);
}

void RosbagWriter::WriteImu(const std::string& topic, uint64_t time_ns, const RosImu& imu) {
  sensor_msgs::Imu m;
  m.header = Header(imu.header);
  m.orientation.w = 1.0;
  m.orientation_covariance[0] = -1.0;  // orientation unknown
  m.linear_acceleration.x = imu.linear_acceleration.x();
  m.linear_acceleration.y = imu.linear_acceleration.y();
  m.linear_acceleration.z = imu.linear_acceleration.z();
  Write(topic, time_ns, m);
}

void RosbagWriter::WritePose(const std::string& topic, uint64_t time_ns, const RosPose& pose) {
  geometry_msgs::PoseStamped m;
  m.header = Header(pose.header);
  m.pose.position.x = pose.position_m.x();
  m.pose.position.y = pose.position_m.y();
  m.pose.position.z = pose.position_m.z();
  m.pose.orientation.x = pose.orientation_xyzw[0];
  m.pose.orientation.y = pose.orientation_xyzw[1];
  m.pose.orientation.z = pose.orientation_xyzw[2];
  m.pose.orientation.w = pose.orientation_xyzw[3];
  Write(topic, time_ns, m);
}

void RosbagWriter::WriteFloat32(const std::string& topic, uint64_t time_ns, float value) {
  std_msgs::Float32 m;
  m.data = value;
  Write(topic, time_ns, m);
}

void RosbagWriter::WriteKeyValue(const std::string& topic,
                                 uint64_t time_ns,
                                 const RosKeyValue& kv) {
  diagnostic_msgs::KeyValue m;
  m.key = kv.key;
  m.value = kv.value;
  Write(topic, time_ns, m);
}

void RosbagWriter::WriteTransform(const std::string& topic,
                                  uint64_t time_ns,
                                  const RosTransform& t) {
  geometry_msgs::Transform m;
  m.translation.x = t.translation_m.x();
  m.translation.y = t.translation_m.y();
  m.translation.z = t.translation_m.z();
  m.rotation.x = t.rotation_xyzw[0];
  m.rotation.y = t.rotation_xyzw[1];
  m.rotation.z = t.rotation_xyzw[2];
  m.rotation.w = t.rotation_xyzw[3];
  Write(topic, time_ns, m);
}

void RosbagWriter::Close() {
  if (closed) return;
  try {
    bag.close();
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": cannot be written: " + e.what());
  }
  closed = true;
  std::error_code ec;
  std::filesystem::rename(partial, path, ec);
  if (ec) throw std::runtime_error(path + ": cannot be moved into place: " + ec.message());
}

}  // namespace forsense3d

FORSENSE3D_MODULE_BUILD_ENTRY

/// A writer of the bag `path` (ros1_bag_backend.hpp); throws std::runtime_error naming it.
extern "C" __attribute__((visibility("default"))) forsense3d::detail::Ros1BagBackend*
forsense3d_open_ros1_bag(const std::string& path, const forsense3d::Ros1BagWriterParams& params) {
  return new forsense3d::RosbagWriter(path, params);
}
