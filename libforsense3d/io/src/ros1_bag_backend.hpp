// What Ros1BagWriter (io/ros1_bag_writer.hpp) writes through: Debian's rosbag storage library
// in the on-demand module "rosbag" (ros1_bag_writer_rosbag.cpp).
#pragma once

#include <cstdint>
#include <string>

#include "forsense3d/io/ros_messages.hpp"

namespace forsense3d::detail {

class Ros1BagBackend {
 public:
  virtual ~Ros1BagBackend() = default;  ///< without Close, the partial bag is removed
  virtual void WriteImage(const std::string& topic, uint64_t time_ns, const RosImage& image) = 0;
  virtual void WriteCameraInfo(const std::string& topic,
                               uint64_t time_ns,
                               const RosCameraInfo& info) = 0;
  virtual void WriteImu(const std::string& topic, uint64_t time_ns, const RosImu& imu) = 0;
  virtual void WritePose(const std::string& topic, uint64_t time_ns, const RosPose& pose) = 0;
  virtual void WriteFloat32(const std::string& topic, uint64_t time_ns, float value) = 0;
  virtual void WriteKeyValue(const std::string& topic, uint64_t time_ns, const RosKeyValue& kv) = 0;
  virtual void WriteTransform(const std::string& topic,
                              uint64_t time_ns,
                              const RosTransform& t) = 0;
  virtual void Close() = 0;
};

}  // namespace forsense3d::detail
