#include "forsense3d/io/ros1_bag.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

#include "../test_util.hpp"
#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/ros1_bag_writer.hpp"
#include "forsense3d/io/ros_messages.hpp"

namespace forsense3d {
namespace {

std::vector<uint8_t> ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), {});
}
void WriteAll(const std::string& path, const std::vector<uint8_t>& b, size_t n) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(n));
}

RosImage Depth(uint32_t w, uint32_t h, uint16_t base) {
  RosImage im;
  im.width = w;
  im.height = h;
  im.encoding = "mono16";
  im.step = 2 * w;
  im.data.resize(static_cast<size_t>(im.step) * h);
  for (uint32_t i = 0; i < w * h; ++i) {
    const uint16_t v = static_cast<uint16_t>(base + i % 97);
    std::memcpy(im.data.data() + 2 * i, &v, 2);
  }
  return im;
}

/// A RealSense-SDK-layout bag: `frames` depth images (64 x 48 mono16, one chunk each with a
/// small threshold), their camera info, the depth units and accelerometer samples.
void WriteSdkBag(const std::string& path, const std::string& compression, int frames) {
  Ros1BagWriterParams p;
  p.compression = ParseBagCompression(compression);
  p.chunk_threshold_bytes = 4096;
  Ros1BagWriter w(path, p);
  const std::string dev = "/device_1/sensor_2/";
  RosCameraInfo info;
  info.width = 64;
  info.height = 48;
  info.k = {50, 0, 32, 0, 50, 24, 0, 0, 1};
  w.WriteFloat32(dev + "option/Depth Units/value", 1000, 0.0001f);
  w.WriteCameraInfo(dev + "Depth_0/info/camera_info", 1000, info);
  for (int i = 0; i < frames; ++i) {
    const uint64_t t = 1000000000ull + static_cast<uint64_t>(i) * 33333333ull;
    RosImu imu;
    imu.header.stamp_ns = t;
    imu.linear_acceleration = Eigen::Vector3d(0.0, -9.8, 0.1 * i);
    w.WriteImu("/device_1/sensor_3/Accel_0/imu/data", t, imu);
    RosImage im = Depth(64, 48, static_cast<uint16_t>(10000 + i));
    im.header.stamp_ns = t;
    w.WriteImage(dev + "Depth_0/image/data", t, im);
  }
  w.Close();
}

size_t CountTopic(const Ros1BagIndex& ix, const std::string& topic) {
  size_t n = 0;
  for (const BagMessage& m : ix.messages) {
    const BagConnection* c = ix.Connection(m.connection);
    n += c && c->topic == topic;
  }
  return n;
}

TEST(Ros1Bag, ReadsEveryCompressionTheRosWriterWrites) {
  // From its index (the default for a closed bag) and chunk by chunk: the same messages.
  testing::TempDir tmp;
  for (const char* comp : {"none", "bz2", "lz4"})
    for (bool use_index : {true, false}) {
      const std::string path = tmp / (std::string("sdk-") + comp + ".bag");
      WriteSdkBag(path, comp, 6);
      Ros1BagParams params;
      params.use_index = use_index;
      const Ros1Bag bag = Ros1Bag::Open(path, params);
      const Ros1BagIndex& ix = bag.index();
      EXPECT_EQ(ix.from_index, use_index);
      EXPECT_FALSE(ix.problem) << comp << ": " << ix.problem->message;
      EXPECT_TRUE(ix.has_index) << comp;
      EXPECT_GE(ix.chunks.size(), 6u) << comp;
      for (const BagChunk& c : ix.chunks) EXPECT_EQ(c.compression, comp);
      ASSERT_EQ(ix.connections.size(), 4u) << comp;
      EXPECT_EQ(CountTopic(ix, "/device_1/sensor_2/Depth_0/image/data"), 6u);
      EXPECT_EQ(CountTopic(ix, "/device_1/sensor_3/Accel_0/imu/data"), 6u);
      EXPECT_EQ(CountTopic(ix, "/device_1/sensor_2/option/Depth Units/value"), 1u);
      int images = 0;
      for (size_t i = 0; i < ix.messages.size(); ++i) {
        const BagConnection* c = ix.Connection(ix.messages[i].connection);
        ASSERT_NE(c, nullptr);
        const std::vector<uint8_t> b = bag.ReadMessage(i);
        if (!use_index) ASSERT_EQ(b.size(), ix.messages[i].size);
        if (c->type == "sensor_msgs/Image") {
          const RosImage im = DecodeImage(b.data(), b.size(), RosSerialization::kRos1);
          EXPECT_EQ(im.encoding, "mono16");
          EXPECT_EQ(im.data, Depth(64, 48, static_cast<uint16_t>(10000 + images)).data) << comp;
          EXPECT_EQ(im.header.stamp_ns, ix.messages[i].time_ns);
          ++images;
        } else if (c->type == "std_msgs/Float32") {
          EXPECT_FLOAT_EQ(DecodeFloat32(b.data(), b.size(), RosSerialization::kRos1), 0.0001f);
        } else if (c->type == "sensor_msgs/CameraInfo") {
          EXPECT_EQ(DecodeCameraInfo(b.data(), b.size(), RosSerialization::kRos1).width, 64u);
        } else {
          EXPECT_EQ(c->type, "sensor_msgs/Imu");
        }
      }
      EXPECT_EQ(images, 6);
    }
}

TEST(Ros1Bag, ABagCutAnywhereListsWhatCameBeforeTheCut) {
  testing::TempDir tmp;
  WriteSdkBag(tmp / "full.bag", "lz4", 5);
  const std::vector<uint8_t> full = ReadAll(tmp / "full.bag");
  const Ros1Bag whole = Ros1Bag::Open(tmp / "full.bag");
  const std::vector<uint64_t> records = whole.index().record_offsets;
  ASSERT_GT(records.size(), 10u);
  size_t last_count = 0;
  // Cut at every record boundary and inside every record.
  std::vector<uint64_t> cuts;
  for (uint64_t r : records) cuts.insert(cuts.end(), {r, r + 3, r + 20});
  for (uint64_t cut : cuts) {
    if (cut >= full.size()) continue;
    WriteAll(tmp / "cut.bag", full, cut);
    Ros1Bag bag = Ros1Bag::Open(tmp / "cut.bag");
    const Ros1BagIndex& ix = bag.index();
    EXPECT_GE(ix.messages.size(), last_count) << cut;
    last_count = ix.messages.size();
    for (size_t i = 0; i < ix.messages.size(); ++i) EXPECT_NO_THROW(bag.ReadMessage(i)) << cut;
    const bool at_boundary = std::find(records.begin(), records.end(), cut) != records.end();
    if (!at_boundary) {
      ASSERT_TRUE(ix.problem) << cut;
      EXPECT_GE(ix.problem->offset, records.front());
      EXPECT_LE(ix.problem->offset, cut);
      EXPECT_NE(ix.problem->message.find("past the end"), std::string::npos) << ix.problem->message;
    } else {
      EXPECT_FALSE(ix.problem) << cut << ": " << ix.problem->message;
    }
  }
  EXPECT_LE(last_count, whole.index().messages.size());
}

TEST(Ros1Bag, AnUnindexedBagIsReadRecordByRecord) {
  // What a recording cut off before its index was written leaves: the bag header's index_pos
  // still 0, the chunks, no index section.
  testing::TempDir tmp;
  WriteSdkBag(tmp / "full.bag", "bz2", 4);
  std::vector<uint8_t> b = ReadAll(tmp / "full.bag");
  const char key[] = "index_pos=";
  const auto at = std::search(b.begin(), b.end(), key, key + sizeof(key) - 1);
  ASSERT_NE(at, b.end());
  uint64_t index_pos;
  std::memcpy(&index_pos, &*(at + sizeof(key) - 1), 8);
  ASSERT_GT(index_pos, 0u);
  ASSERT_LT(index_pos, b.size());
  std::memset(&*(at + sizeof(key) - 1), 0, 8);
  WriteAll(tmp / "unindexed.bag", b, index_pos);
  const Ros1Bag bag = Ros1Bag::Open(tmp / "unindexed.bag");
  EXPECT_FALSE(bag.index().has_index);
  EXPECT_FALSE(bag.index().problem);
  EXPECT_EQ(CountTopic(bag.index(), "/device_1/sensor_2/Depth_0/image/data"), 4u);
  EXPECT_EQ(bag.index().connections.size(), 4u);
}

TEST(Ros1Bag, LengthFieldsAndPayloadsThatLieAreReportedWithTheirOffset) {
  testing::TempDir tmp;
  WriteSdkBag(tmp / "full.bag", "lz4", 4);
  const std::vector<uint8_t> full = ReadAll(tmp / "full.bag");
  const Ros1Bag whole = Ros1Bag::Open(tmp / "full.bag");
  const BagChunk second = whole.index().chunks.at(1);
  // The second chunk's data length says 2 GB.
  {
    std::vector<uint8_t> b = full;
    const uint32_t huge = 0x7fffffffu;
    std::memcpy(b.data() + second.data_offset - 4, &huge, 4);
    WriteAll(tmp / "long.bag", b, b.size());
    const Ros1Bag bag = Ros1Bag::Open(tmp / "long.bag");
    ASSERT_TRUE(bag.index().problem);
    EXPECT_NE(bag.index().problem->message.find("runs past the end of the file"), std::string::npos)
        << bag.index().problem->message;
    EXPECT_LT(bag.index().problem->offset, second.data_offset);
    EXPECT_EQ(bag.index().chunks.size(), 1u);  // the first chunk is still read
  }
  // Its compressed payload is damaged. From the index, the damage shows when a message of that
  // chunk is read; chunk by chunk, when the bag is opened.
  {
    std::vector<uint8_t> b = full;
    for (size_t i = 20; i < 60 && i < second.data_size; ++i) b[second.data_offset + i] ^= 0x5a;
    WriteAll(tmp / "bad.bag", b, b.size());
    const Ros1Bag indexed = Ros1Bag::Open(tmp / "bad.bag");
    EXPECT_FALSE(indexed.index().problem);
    int failed = 0;
    for (size_t i = 0; i < indexed.index().messages.size(); ++i) {
      if (indexed.index().messages[i].chunk != 1) {
        EXPECT_NO_THROW(indexed.ReadMessage(i));
        continue;
      }
      try {
        indexed.ReadMessage(i);
      } catch (const CaptureError& e) {
        ++failed;
        EXPECT_NE(e.problem().find("byte " + std::to_string(second.data_offset)), std::string::npos)
            << e.problem();
        EXPECT_NE(e.problem().find("lz4"), std::string::npos) << e.problem();
      }
    }
    EXPECT_GT(failed, 0);
    Ros1BagParams scan;
    scan.use_index = false;
    const Ros1Bag bag = Ros1Bag::Open(tmp / "bad.bag", scan);
    ASSERT_TRUE(bag.index().problem);
    EXPECT_EQ(bag.index().problem->offset, second.data_offset);
    EXPECT_NE(bag.index().problem->message.find("lz4"), std::string::npos)
        << bag.index().problem->message;
    EXPECT_GE(bag.index().messages.size(), 1u);
  }
  // A record header of 2 MiB (the file long enough to hold it) is damage, not allocated.
  {
    std::vector<uint8_t> b = full;
    b.resize(b.size() + (3u << 20), 0);
    const uint32_t two_mib = 2u << 20;
    std::memcpy(b.data() + 13, &two_mib, 4);  // the bag header record, after the magic
    WriteAll(tmp / "head.bag", b, b.size());
    Ros1BagParams scan;
    scan.use_index = false;
    const Ros1Bag bag = Ros1Bag::Open(tmp / "head.bag", scan);
    ASSERT_TRUE(bag.index().problem);
    EXPECT_NE(bag.index().problem->message.find("over the limit"), std::string::npos)
        << bag.index().problem->message;
    EXPECT_EQ(bag.index().problem->offset, 13u);
  }
  // The bag's decompression budget spent: opened chunk by chunk, the chunks within it are
  // listed and the rest is the bag's problem; from its index, a message past it cannot be read.
  {
    Ros1BagParams p;
    p.use_index = false;
    p.max_total_decompressed_bytes = whole.index().chunks.at(0).size;
    const Ros1Bag bag = Ros1Bag::Open(tmp / "full.bag", p);
    ASSERT_TRUE(bag.index().problem);
    EXPECT_NE(bag.index().problem->message.find("budget"), std::string::npos)
        << bag.index().problem->message;
    EXPECT_EQ(bag.index().chunks.size(), 2u);  // the second listed, not decompressed
    p.use_index = true;
    p.max_total_decompressed_bytes = 1;
    const Ros1Bag indexed = Ros1Bag::Open(tmp / "full.bag", p);
    EXPECT_FALSE(indexed.index().problem);
    EXPECT_THROW(indexed.ReadMessage(0), CaptureError);
  }
  // The message bound: the messages past it are the bag's problem, from its index or its scan.
  for (bool use_index : {true, false}) {
    Ros1BagParams p;
    p.use_index = use_index;
    p.max_messages = 2;
    const Ros1Bag bag = Ros1Bag::Open(tmp / "full.bag", p);
    ASSERT_TRUE(bag.index().problem) << use_index;
    EXPECT_NE(bag.index().problem->message.find("more than 2 messages"), std::string::npos)
        << bag.index().problem->message;
    EXPECT_EQ(bag.index().messages.size(), 2u);
    EXPECT_NO_THROW(bag.ReadMessage(1));
  }
  // A chunk claiming more decompressed bytes than the limit is refused before decoding.
  {
    Ros1BagParams p;
    p.max_chunk_bytes = 2048;
    const Ros1Bag bag = Ros1Bag::Open(tmp / "full.bag", p);
    ASSERT_TRUE(bag.index().problem);
    EXPECT_NE(bag.index().problem->message.find("over the limit"), std::string::npos);
  }
}

TEST(Ros1Bag, NotABagIsACaptureErrorNamingTheFile) {
  testing::TempDir tmp;
  std::ofstream(tmp / "x.bag") << "#ROSBAG V1.2\nold";
  try {
    Ros1Bag::Open(tmp / "x.bag");
    ADD_FAILURE();
  } catch (const CaptureError& e) {
    EXPECT_EQ(e.file(), tmp / "x.bag");
    EXPECT_NE(e.problem().find("not a ROS bag 2.0"), std::string::npos);
  }
  EXPECT_THROW(Ros1Bag::Open(tmp / "missing.bag"), CaptureError);
}

}  // namespace
}  // namespace forsense3d
