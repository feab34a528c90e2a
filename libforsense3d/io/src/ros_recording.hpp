// What every ROS recording (ROS 1 bag, rosbag2 sqlite, MCAP) offers the capture builder: its
// topics, its messages' times, and their bytes on demand (private to io/).
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "forsense3d/io/recording.hpp"
#include "forsense3d/io/ros_messages.hpp"

namespace forsense3d::detail {

class RosMessageStore {
 public:
  struct Topic {
    std::string name;
    std::string type;  ///< ROS 1 spelling: sensor_msgs/Image (ROS 2's /msg/ taken out)
  };
  struct Message {
    size_t topic = 0;  ///< index into topics
    uint64_t time_ns = 0;
  };
  virtual ~RosMessageStore() = default;
  /// The serialised bytes of message i. Throws CaptureError naming the file and the record.
  virtual std::vector<uint8_t> Read(size_t i) const = 0;
  /// Where message i lies, for errors: "bag message 12, chunk at byte 4096".
  virtual std::string Where(size_t i) const = 0;

  std::string path;
  RecordingFormat format = RecordingFormat::kRos1Bag;  ///< for Capture::format
  Rosbag2Storage storage = Rosbag2Storage::kNone;
  RosSerialization serialization = RosSerialization::kRos1;
  std::vector<Topic> topics;
  std::vector<Message> messages;  ///< in time order within each topic
  std::vector<std::string> warnings;

  /// The index in topics of the topic `name` of `type`, added where it is new: the connections
  /// or channels of one topic share it.
  size_t TopicIndex(const std::string& name, const std::string& type) {
    for (size_t k = 0; k < topics.size(); ++k)
      if (topics[k].name == name && topics[k].type == type) return k;
    topics.push_back({name, type});
    return topics.size() - 1;
  }

 protected:
  /// Puts messages in time order, equal times keeping their order (a split recording's files
  /// follow each other), and `refs` (one per message: where each lies) with them.
  template <class Ref>
  void SortMessagesByTime(std::vector<Ref>* refs) {
    std::vector<size_t> order(messages.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      return messages[a].time_ns < messages[b].time_ns;
    });
    std::vector<Message> m;
    std::vector<Ref> r;
    for (size_t i : order) m.push_back(messages[i]), r.push_back((*refs)[i]);
    messages = std::move(m);
    *refs = std::move(r);
  }
};

/// "sensor_msgs/msg/Image" -> "sensor_msgs/Image".
std::string Ros1TypeName(const std::string& type);

/// The capture in a ROS recording: the RealSense SDK / Viewer layout or realsense-ros
/// (ROS 1 or ROS 2 names), detected from the topics present.
Capture CaptureFromRosMessages(std::shared_ptr<const RosMessageStore> store,
                               const RecordingOptions& options);

}  // namespace forsense3d::detail
