#include "forsense3d/io/ros1_bag_writer.hpp"

#include <stdexcept>

#include "forsense3d/core/enum_names.hpp"
#include "forsense3d/core/module.hpp"
#include "ros1_bag_backend.hpp"

namespace forsense3d {

constexpr EnumName<BagCompression> kBagCompressionNames[] = {
    {BagCompression::kNone, "none"},
    {BagCompression::kBz2, "bz2"},
    {BagCompression::kLz4, "lz4"},
};

const char* ToString(BagCompression compression) {
  return NameOf(kBagCompressionNames, compression);
}

BagCompression ParseBagCompression(const std::string& name) {
  return ValueOf(kBagCompressionNames, name, "bag compression");
}

void Ros1BagWriterParams::Check() const {
  if (ToString(compression)[0] == '?')
    throw std::invalid_argument("Ros1BagWriterParams: compression must be none, bz2 or lz4");
  if (chunk_threshold_bytes < 1024)
    throw std::invalid_argument("Ros1BagWriterParams: chunk_threshold_bytes must be >= 1024");
}

struct Ros1BagWriter::Impl {
  std::unique_ptr<detail::Ros1BagBackend> bag;
};

Ros1BagWriter::Ros1BagWriter(const std::string& path, const Ros1BagWriterParams& params)
    : impl_(std::make_unique<Impl>()) {
  params.Check();
  // Debian's rosbag storage library lives in the module "rosbag" (ros1_bag_writer_rosbag.cpp).
  static const auto open =
      ModuleFunction<detail::Ros1BagBackend*(const std::string&, const Ros1BagWriterParams&)>(
          "rosbag", "forsense3d_open_ros1_bag");
  impl_->bag.reset(open(path, params));
}

Ros1BagWriter::~Ros1BagWriter() = default;

void Ros1BagWriter::WriteImage(const std::string& topic, uint64_t time_ns, const RosImage& im) {
  impl_->bag->WriteImage(topic, time_ns, im);
}
void Ros1BagWriter::WriteCameraInfo(const std::string& topic,
                                    uint64_t time_ns,
                                    const RosCameraInfo& c) {
  impl_->bag->WriteCameraInfo(topic, time_ns, c);
}
void Ros1BagWriter::WriteImu(const std::string& topic, uint64_t time_ns, const RosImu& imu) {
  impl_->bag->WriteImu(topic, time_ns, imu);
}
void Ros1BagWriter::WritePose(const std::string& topic, uint64_t time_ns, const RosPose& pose) {
  impl_->bag->WritePose(topic, time_ns, pose);
}
void Ros1BagWriter::WriteFloat32(const std::string& topic, uint64_t time_ns, float value) {
  impl_->bag->WriteFloat32(topic, time_ns, value);
}
void Ros1BagWriter::WriteKeyValue(const std::string& topic,
                                  uint64_t time_ns,
                                  const RosKeyValue& kv) {
  impl_->bag->WriteKeyValue(topic, time_ns, kv);
}
void Ros1BagWriter::WriteTransform(const std::string& topic,
                                   uint64_t time_ns,
                                   const RosTransform& t) {
  impl_->bag->WriteTransform(topic, time_ns, t);
}
void Ros1BagWriter::Close() { impl_->bag->Close(); }

}  // namespace forsense3d
