// 3D Scanner App "All Data" exports: the input's first byte picks the file it replaces in an
// otherwise valid export (fuzz_fixtures.hpp), modulo 5: 0 frame_00000.json (intrinsics, pose,
// time, GPS), 1 depth_00000.png, 2 conf_00000.png, 3 frame_00000.jpg (the colour image whose
// header gives the colour size), 4 info.json; the rest is the file. OpenRecording as a 3D
// Scanner App folder, then every frame read (the first kMaxFrames).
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

constexpr int kFiles = 5;
const char* const kFile[kFiles] = {
    "frame_00000.json", "depth_00000.png", "conf_00000.png", "frame_00000.jpg", "info.json"};

/// One folder per file fuzzed, so that each input changes only its own file.
std::string FolderFor(int k) {
  static const std::vector<std::string> folders = [] {
    std::vector<std::string> out;
    for (int i = 0; i < kFiles; ++i) {
      const std::string dir = fuzz::ScratchPath("scanner3d-" + std::to_string(i) + "/x");
      out.push_back(dir.substr(0, dir.rfind('/')));
      for (const fuzz::FolderFile& f : fuzz::Scanner3dFolderFiles())
        fuzz::WriteFile(fuzz::ScratchPath("scanner3d-" + std::to_string(i) + "/" + f.path),
                        f.bytes);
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
  fuzz::FuzzOpenRecording(dir, RecordingFormat::kScanner3d);
  return 0;
}
