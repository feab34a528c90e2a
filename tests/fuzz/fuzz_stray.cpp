// Stray Scanner folders: the input's first byte picks the file it replaces in an otherwise valid
// folder (fuzz_fixtures.hpp), modulo 7: 0 odometry.csv, 1 camera_matrix.csv, 2 imu.csv, 3 rgb.mp4
// (its track header gives the colour camera's size), 4 depth/000000.npy (in a folder whose
// first frame is a .npy), 5 confidence/000000.png, 6 depth/000000.png; the rest is the file.
// OpenRecording as a Stray Scanner folder, then every frame read (the first kMaxFrames).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/recording.hpp"
#include "fuzz_fixtures.hpp"
#include "fuzz_util.hpp"

using namespace forsense3d;

namespace {

constexpr int kFiles = 7;
const char* const kFile[kFiles] = {"odometry.csv",
                                   "camera_matrix.csv",
                                   "imu.csv",
                                   "rgb.mp4",
                                   "depth/000000.npy",
                                   "confidence/000000.png",
                                   "depth/000000.png"};

/// One folder per file fuzzed, so that each input changes only its own file.
std::string FolderFor(int k) {
  static const std::vector<std::string> folders = [] {
    std::vector<std::string> out;
    for (int i = 0; i < kFiles; ++i) {
      const std::string dir = fuzz::ScratchPath("stray-" + std::to_string(i) + "/x");
      out.push_back(dir.substr(0, dir.rfind('/')));
      for (const fuzz::FolderFile& f : fuzz::StrayFolderFiles()) {
        if (i == 4 && f.path == "depth/000000.png") continue;  // the .npy is frame 000000
        fuzz::WriteFile(fuzz::ScratchPath("stray-" + std::to_string(i) + "/" + f.path), f.bytes);
      }
    }
    return out;
  }();
  return folders[static_cast<size_t>(k)];
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const fuzz::InputHeapBudget heap_budget(size);
  if (size < 1) return 0;
  const int k = data[0] % kFiles;
  const std::string dir = FolderFor(k);
  fuzz::WriteFile(dir + "/" + kFile[k], data + 1, size - 1);
  fuzz::FuzzOpenRecording(dir, RecordingFormat::kStrayScanner);
  return 0;
}
