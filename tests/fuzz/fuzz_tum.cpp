// TUM RGB-D folders: the input's first byte picks the file it replaces in an otherwise valid
// folder (fuzz_fixtures.hpp), modulo 7: 0 depth.txt (timestamps and paths, which must stay in
// the folder), 1 calibration.txt ("fx fy cx cy"), 2 groundtruth.txt (poses), 3 the first depth
// PNG, 4 accelerometer.txt, 5 rgb.txt, 6 the colour PNG; the rest is the file. OpenRecording as a
// TUM folder, then every frame read (the first kMaxFrames).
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
const char* const kFile[kFiles] = {"depth.txt",
                                   "calibration.txt",
                                   "groundtruth.txt",
                                   "depth/1.000000.png",
                                   "accelerometer.txt",
                                   "rgb.txt",
                                   "rgb/1.005.png"};

/// One folder per file fuzzed, so that each input changes only its own file.
std::string FolderFor(int k) {
  static const std::vector<std::string> folders = [] {
    std::vector<std::string> out;
    for (int i = 0; i < kFiles; ++i) {
      const std::string dir = fuzz::ScratchPath("tum-" + std::to_string(i) + "/x");
      out.push_back(dir.substr(0, dir.rfind('/')));
      for (const fuzz::FolderFile& f : fuzz::TumFolderFiles())
        fuzz::WriteFile(fuzz::ScratchPath("tum-" + std::to_string(i) + "/" + f.path), f.bytes);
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
  fuzz::FuzzOpenRecording(dir, RecordingFormat::kTum);
  return 0;
}
