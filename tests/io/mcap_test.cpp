#include "forsense3d/io/mcap.hpp"

#include <gtest/gtest.h>
#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include <cstring>
#include <fstream>

#include "../test_util.hpp"
#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/recording.hpp"
#include "forsense3d/io/ros_message_encoders.hpp"
#include "forsense3d/io/ros_messages.hpp"

namespace forsense3d {
namespace {

/// A small MCAP writer for the fixtures (records as the spec lays them out).
class TestMcap {
 public:
  void Schema(uint16_t id, const std::string& name) {
    std::string c;
    U16(c, id), Str(c, name), Str(c, "ros2msg"), U32(c, 0);
    Record(out_, 0x03, c);
  }
  void Channel(uint16_t id, uint16_t schema, const std::string& topic) {
    std::string c;
    U16(c, id), U16(c, schema), Str(c, topic), Str(c, "cdr"), U32(c, 0);
    Record(out_, 0x04, c);
  }
  /// A message into the open chunk.
  void Message(uint16_t channel, uint64_t t, const std::vector<uint8_t>& data) {
    std::string c;
    U16(c, channel), U32(c, seq_++), U64(c, t), U64(c, t);
    c.append(reinterpret_cast<const char*>(data.data()), data.size());
    Record(chunk_, 0x05, c);
  }
  void CloseChunk(const std::string& compression) {
    std::string packed;
    if (compression == "lz4") {
      packed.resize(LZ4F_compressFrameBound(chunk_.size(), nullptr));
      packed.resize(
          LZ4F_compressFrame(packed.data(), packed.size(), chunk_.data(), chunk_.size(), nullptr));
    } else if (compression == "zstd") {
      packed.resize(ZSTD_compressBound(chunk_.size()));
      packed.resize(ZSTD_compress(packed.data(), packed.size(), chunk_.data(), chunk_.size(), 3));
    } else {
      packed = chunk_;
    }
    std::string c;
    const uint32_t crc = static_cast<uint32_t>(
        crc32(0L, reinterpret_cast<const Bytef*>(chunk_.data()), static_cast<uInt>(chunk_.size())));
    U64(c, 0), U64(c, 0), U64(c, chunk_.size()), U32(c, crc), Str(c, compression);
    U64(c, packed.size());
    c += packed;
    chunk_offsets_.push_back(out_.size());
    Record(out_, 0x06, c);
    chunk_.clear();
  }
  std::string Finish() {
    std::string f = std::string("\x89MCAP0\r\n", 8);
    std::string h;
    Str(h, "ros2"), Str(h, "forsense3d test");
    Record(f, 0x01, h);
    const size_t base = f.size();
    f += out_;
    Record(f, 0x0F, std::string(4, '\0'));   // data end
    Record(f, 0x02, std::string(20, '\0'));  // footer
    f += std::string("\x89MCAP0\r\n", 8);
    for (size_t& o : chunk_offsets_) o += base;
    return f;
  }
  std::vector<size_t> chunk_offsets_;  ///< in the finished file

 private:
  static void U16(std::string& s, uint16_t v) { s.append(reinterpret_cast<char*>(&v), 2); }
  static void U32(std::string& s, uint32_t v) { s.append(reinterpret_cast<char*>(&v), 4); }
  static void U64(std::string& s, uint64_t v) { s.append(reinterpret_cast<char*>(&v), 8); }
  static void Str(std::string& s, const std::string& v) {
    U32(s, static_cast<uint32_t>(v.size()));
    s += v;
  }
  static void Record(std::string& to, uint8_t op, const std::string& content) {
    to.push_back(static_cast<char>(op));
    U64(to, content.size());
    to += content;
  }
  std::string out_, chunk_;
  uint32_t seq_ = 0;
};

RosImage Depth(uint16_t v) {
  RosImage im;
  im.width = 16;
  im.height = 12;
  im.encoding = "16UC1";
  im.step = 32;
  im.data.resize(32 * 12);
  for (size_t i = 0; i < im.data.size() / 2; ++i) std::memcpy(im.data.data() + 2 * i, &v, 2);
  return im;
}

/// realsense-ros (ROS 2) topics: one chunk per frame.
std::string Recording(const std::string& compression, int frames, TestMcap* w) {
  w->Schema(1, "sensor_msgs/msg/Image");
  w->Schema(2, "sensor_msgs/msg/CameraInfo");
  w->Schema(3, "sensor_msgs/msg/Imu");
  w->Channel(1, 1, "/camera/camera/depth/image_rect_raw");
  w->Channel(2, 2, "/camera/camera/depth/camera_info");
  w->Channel(3, 3, "/camera/camera/accel/sample");
  RosCameraInfo info;
  info.width = 16;
  info.height = 12;
  info.k = {20, 0, 7.5, 0, 20, 5.5, 0, 0, 1};
  for (int i = 0; i < frames; ++i) {
    const uint64_t t = 1000000000ull + 33000000ull * static_cast<uint64_t>(i);
    w->Message(2, t, EncodeCameraInfo(info, RosSerialization::kCdr));
    RosImu imu;
    imu.linear_acceleration = Eigen::Vector3d(9.8, 0, 0);  // rolled onto its side
    w->Message(3, t, EncodeImu(imu, RosSerialization::kCdr));
    w->Message(1, t, EncodeImage(Depth(static_cast<uint16_t>(2000 + i)), RosSerialization::kCdr));
    w->CloseChunk(compression);
  }
  return w->Finish();
}

void Write(const std::string& path, const std::string& bytes, size_t n) {
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(n));
}

TEST(Mcap, ReadsChunksInEveryCompression) {
  testing::TempDir tmp;
  for (const char* comp : {"", "lz4", "zstd"}) {
    TestMcap w;
    const std::string bytes = Recording(comp, 4, &w);
    Write(tmp / "a.mcap", bytes, bytes.size());
    const McapFile f = McapFile::Open(tmp / "a.mcap");
    const McapIndex& ix = f.index();
    EXPECT_FALSE(ix.problem) << comp << ": " << ix.problem->message;
    EXPECT_TRUE(ix.has_footer);
    ASSERT_EQ(ix.channels.size(), 3u);
    EXPECT_EQ(ix.Channel(1)->schema_name, "sensor_msgs/msg/Image");
    ASSERT_EQ(ix.messages.size(), 12u);
    EXPECT_EQ(ix.chunks.size(), 4u);
    const std::vector<uint8_t> m = f.ReadMessage(11);
    const RosImage im = DecodeImage(m.data(), m.size(), RosSerialization::kCdr);
    EXPECT_EQ(im.data, Depth(2003).data) << comp;
    // Through OpenRecording: a capture with gravity from the accelerometer.
    const Capture cap = OpenRecording(tmp / "a.mcap");
    EXPECT_EQ(FormatDescription(cap), "MCAP");
    ASSERT_EQ(cap.frames.size(), 4u);
    EXPECT_FLOAT_EQ(ReadDepthFrame(cap, 2).at(3, 3), 2.002f);
    EXPECT_TRUE(cap.Gravity(0)->isApprox(Eigen::Vector3d(-1, 0, 0)));
  }
}

TEST(Mcap, AFileCutAnywhereListsWhatCameBefore) {
  testing::TempDir tmp;
  TestMcap w;
  const std::string bytes = Recording("lz4", 5, &w);
  size_t last = 0;
  for (size_t cut = 9; cut < bytes.size(); cut += 37) {
    Write(tmp / "cut.mcap", bytes, cut);
    const McapFile f = McapFile::Open(tmp / "cut.mcap");
    EXPECT_TRUE(f.index().problem) << cut;
    EXPECT_GE(f.index().messages.size(), last) << cut;
    last = f.index().messages.size();
    for (size_t i = 0; i < f.index().messages.size(); ++i) EXPECT_NO_THROW(f.ReadMessage(i));
  }
  EXPECT_GE(last, 12u);
  // Cut after a whole chunk, the recording still opens with the frames before it.
  Write(tmp / "cut.mcap", bytes, w.chunk_offsets_[3]);
  const Capture cap = OpenRecording(tmp / "cut.mcap");
  EXPECT_EQ(cap.frames.size(), 3u);
  ASSERT_FALSE(cap.warnings.empty());
  EXPECT_NE(cap.warnings[0].find("no footer"), std::string::npos) << cap.warnings[0];
}

TEST(Mcap, LyingLengthsAndBadPayloadsAreReportedWithTheirOffset) {
  testing::TempDir tmp;
  TestMcap w;
  std::string bytes = Recording("zstd", 3, &w);
  // The second chunk's record length says an exabyte.
  {
    std::string b = bytes;
    const uint64_t huge = 1ull << 60;
    std::memcpy(&b[w.chunk_offsets_[1] + 1], &huge, 8);
    Write(tmp / "long.mcap", b, b.size());
    const McapFile f = McapFile::Open(tmp / "long.mcap");
    ASSERT_TRUE(f.index().problem);
    EXPECT_EQ(f.index().problem->offset, w.chunk_offsets_[1]);
    EXPECT_NE(f.index().problem->message.find("runs past the end of the file"), std::string::npos);
    EXPECT_EQ(f.index().messages.size(), 3u);  // the first chunk's
  }
  // Its uncompressed size over the cap: refused before decoding.
  {
    McapParams p;
    p.max_chunk_bytes = 1024;
    Write(tmp / "a.mcap", bytes, bytes.size());
    const McapFile f = McapFile::Open(tmp / "a.mcap", p);
    ASSERT_TRUE(f.index().problem);
    EXPECT_NE(f.index().problem->message.find("over the limit"), std::string::npos);
  }
  // All its chunks over the recording's decompression budget: the chunks within it are
  // listed, the first past it is the file's problem.
  {
    McapParams p;
    p.max_total_decompressed_bytes = 1;
    Write(tmp / "a.mcap", bytes, bytes.size());
    const McapFile f = McapFile::Open(tmp / "a.mcap", p);
    ASSERT_TRUE(f.index().problem);
    EXPECT_NE(f.index().problem->message.find("budget"), std::string::npos)
        << f.index().problem->message;
    EXPECT_TRUE(f.index().messages.empty());
    EXPECT_GT(McapFile::Open(tmp / "a.mcap").index().messages.size(), 0u);  // the default
  }
  // The message bound: the messages past it are the file's problem.
  {
    McapParams p;
    p.max_messages = 2;
    Write(tmp / "a.mcap", bytes, bytes.size());
    const McapFile f = McapFile::Open(tmp / "a.mcap", p);
    ASSERT_TRUE(f.index().problem);
    EXPECT_NE(f.index().problem->message.find("more than 2 messages"), std::string::npos)
        << f.index().problem->message;
    EXPECT_EQ(f.index().messages.size(), 2u);
  }
  // A damaged zstd payload.
  {
    std::string b = bytes;
    for (size_t i = 70; i < 90; ++i) b[w.chunk_offsets_[2] + i] ^= 0x33;
    Write(tmp / "bad.mcap", b, b.size());
    const McapFile f = McapFile::Open(tmp / "bad.mcap");
    ASSERT_TRUE(f.index().problem);
    EXPECT_NE(f.index().problem->message.find("CRC"), std::string::npos)
        << f.index().problem->message;
    EXPECT_EQ(f.index().messages.size(), 6u);
  }
  std::ofstream(tmp / "x.mcap") << "not mcap at all";
  EXPECT_THROW(McapFile::Open(tmp / "x.mcap"), CaptureError);
}

TEST(Mcap, AnotherTypeOnTheDepthTopicIsSaidAndSkipped) {
  testing::TempDir tmp;
  TestMcap w;
  w.Schema(4, "sensor_msgs/msg/Imu");
  w.Channel(9, 4, "/camera/camera/depth/image_rect_raw");  // before the image channels
  w.Message(9, 999, EncodeImu(RosImu(), RosSerialization::kCdr));
  const std::string bytes = Recording("", 2, &w);
  Write(tmp / "mixed.mcap", bytes, bytes.size());
  const Capture cap = OpenRecording(tmp / "mixed.mcap");
  EXPECT_EQ(cap.frames.size(), 2u);
  bool said = false;
  for (const std::string& m : cap.warnings)
    said |= m.find("also carries sensor_msgs/Imu") != std::string::npos;
  EXPECT_TRUE(said);
  EXPECT_NO_THROW(ReadDepthFrame(cap, 1));
}

TEST(Mcap, Rosbag2FoldersWithMcapStorage) {
  testing::TempDir tmp;
  const std::string dir = tmp / "rec";
  std::filesystem::create_directories(dir);
  TestMcap w;
  const std::string bytes = Recording("lz4", 2, &w);
  Write(dir + "/rec_0.mcap", bytes, bytes.size());
  std::ofstream(dir + "/metadata.yaml") << "rosbag2_bagfile_information:\n"
                                           "  storage_identifier: mcap\n"
                                           "  relative_file_paths:\n    - rec_0.mcap\n";
  EXPECT_EQ(DetectRecordingFormat(dir), RecordingFormat::kRosbag2);
  const Capture cap = OpenRecording(dir);
  EXPECT_EQ(FormatDescription(cap), "rosbag2 (MCAP)");
  EXPECT_EQ(cap.frames.size(), 2u);
}

}  // namespace
}  // namespace forsense3d
