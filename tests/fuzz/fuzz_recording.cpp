// A recording file as `measure` opens it: OpenRecording on the input, its format sniffed from
// its first bytes (a ROS 1 bag, a rosbag2 .db3, an MCAP file), the capture built from its topics
// (the RealSense SDK or realsense-ros layout, camera info, depth units, accelerometer, colour,
// poses), then every frame read (the first kMaxFrames). The readers' default limits apply.
#include <cstddef>
#include <cstdint>

#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/recording.hpp"
#include "fuzz_util.hpp"

using namespace forsense3d;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const fuzz::InputHeapBudget heap_budget(size);
  static const std::string path = fuzz::ScratchPath("input.recording");
  fuzz::RemoveSqliteSidecars(path);
  fuzz::WriteFile(path, data, size);
  fuzz::FuzzOpenRecording(path);
  return 0;
}
