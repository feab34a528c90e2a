#include "forsense3d/io/ros1_bag_writer.hpp"

#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <filesystem>

#include "../test_util.hpp"
#include "forsense3d/io/ros1_bag.hpp"

namespace forsense3d {
namespace {

TEST(Ros1BagWriter, DebiansReaderAndOursAgreeOnWhatWasWritten) {
  testing::TempDir tmp;
  for (const char* comp : {"none", "bz2", "lz4"}) {
    const std::string path = tmp / (std::string("w-") + comp + ".bag");
    Ros1BagWriterParams p;
    p.compression = ParseBagCompression(comp);
    p.chunk_threshold_bytes = 2048;
    {
      Ros1BagWriter w(path, p);
      RosImage im;
      im.width = 40;
      im.height = 30;
      im.encoding = "16UC1";
      im.step = 80;
      im.data.assign(2400, 7);
      RosImu imu;
      imu.linear_acceleration = Eigen::Vector3d(0, -9.8, 0);
      for (int i = 0; i < 8; ++i) {
        w.WriteImage("/camera/depth/image_rect_raw", 5000000000ull + i * 100000000ull, im);
        w.WriteImu("/camera/accel/sample", 5000000000ull + i * 100000000ull + 1, imu);
      }
      w.WriteFloat32("/x", 6000000000ull, 1.5f);
      EXPECT_FALSE(std::filesystem::exists(path)) << "before Close";
      w.Close();
    }
    EXPECT_FALSE(std::filesystem::exists(path + ".partial"));
    // Debian's reader: topics, types, times and sizes, in time order.
    rosbag::Bag bag;
    bag.open(path, rosbag::bagmode::Read);
    rosbag::View view(bag);
    std::vector<std::tuple<std::string, std::string, uint64_t, uint32_t>> theirs, ours;
    for (const rosbag::MessageInstance& m : view)
      theirs.emplace_back(m.getTopic(), m.getDataType(), m.getTime().toNSec(), m.size());
    bag.close();
    // Ours chunk by chunk (sizes from the records) and from the index (sizes once read).
    Ros1BagParams scan;
    scan.use_index = false;
    const Ros1Bag mine = Ros1Bag::Open(path, scan);
    for (const BagMessage& m : mine.index().messages) {
      const BagConnection* c = mine.index().Connection(m.connection);
      ASSERT_NE(c, nullptr);
      ours.emplace_back(c->topic, c->type, m.time_ns, m.size);
    }
    const Ros1Bag indexed = Ros1Bag::Open(path);
    EXPECT_TRUE(indexed.index().from_index);
    decltype(ours) from_index;
    for (size_t i = 0; i < indexed.index().messages.size(); ++i) {
      const BagMessage& m = indexed.index().messages[i];
      const BagConnection* c = indexed.index().Connection(m.connection);
      ASSERT_NE(c, nullptr);
      from_index.emplace_back(
          c->topic, c->type, m.time_ns, static_cast<uint32_t>(indexed.ReadMessage(i).size()));
    }
    std::stable_sort(ours.begin(), ours.end(), [](const auto& a, const auto& b) {
      return std::get<2>(a) < std::get<2>(b);
    });
    std::stable_sort(from_index.begin(), from_index.end(), [](const auto& a, const auto& b) {
      return std::get<2>(a) < std::get<2>(b);
    });
    EXPECT_EQ(ours, theirs) << comp;
    EXPECT_EQ(from_index, theirs) << comp;
    EXPECT_EQ(ours.size(), 17u);
  }
}

TEST(Ros1BagWriter, AWriteNeverClosedLeavesNothing) {
  testing::TempDir tmp;
  {
    Ros1BagWriter w(tmp / "a.bag");
    w.WriteFloat32("/x", 1, 1.0f);
  }
  EXPECT_FALSE(std::filesystem::exists(tmp / "a.bag"));
  EXPECT_FALSE(std::filesystem::exists(tmp / "a.bag.partial"));
  EXPECT_THROW(ParseBagCompression("zip"), std::invalid_argument);
  Ros1BagWriterParams bad;
  bad.compression = static_cast<BagCompression>(9);
  EXPECT_THROW(Ros1BagWriter(tmp / "b.bag", bad), std::invalid_argument);
  EXPECT_THROW(Ros1BagWriter(tmp / "no/such/dir/c.bag"), std::runtime_error);
}

}  // namespace
}  // namespace forsense3d
