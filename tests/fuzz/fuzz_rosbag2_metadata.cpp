// A rosbag2 folder's metadata.yaml (relative_file_paths, block or flow style; paths that leave
// the folder): OpenRecording on a folder whose metadata.yaml is the input, beside valid files
// it may list (rec_0.db3, rec_1.db3 and rec_0.mcap, realsense-ros topics, 16 x 12 depth), then
// every frame read (the first kMaxFrames).
#include <cstddef>
#include <cstdint>

#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/recording.hpp"
#include "fuzz_fixtures.hpp"
#include "fuzz_util.hpp"

using namespace forsense3d;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const fuzz::InputHeapBudget heap_budget(size);
  static const std::string dir = [] {
    const std::string d = fuzz::ScratchPath("rosbag2/metadata.yaml");
    const std::string folder = d.substr(0, d.rfind('/'));
    fuzz::WriteRealsenseRosDb3(folder + "/rec_0.db3", 2);
    fuzz::WriteRealsenseRosDb3(folder + "/rec_1.db3", 1);
    fuzz::WriteFile(folder + "/rec_0.mcap", fuzz::RealsenseRosMcap("lz4", 2));
    return folder;
  }();
  fuzz::WriteFile(dir + "/metadata.yaml", data, size);
  fuzz::FuzzOpenRecording(dir, RecordingFormat::kRosbag2);
  return 0;
}
