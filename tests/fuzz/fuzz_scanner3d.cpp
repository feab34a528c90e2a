// 3D Scanner App "All Data" exports: the input's first byte picks the file it replaces in an
// otherwise valid export (fuzz_fixtures.hpp), modulo 5: 0 frame_00000.json (intrinsics, pose,
// time, GPS), 1 depth_00000.png, 2 conf_00000.png, 3 frame_00000.jpg (the colour image whose
// header gives the colour size), 4 info.json; the rest is the file. OpenRecording as a 3D
// Scanner App folder, then every frame read (the first kMaxFrames).
#include <cstddef>
#include <cstdint>

#include "fuzz_folder.hpp"

using namespace forsense3d;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return fuzz::FuzzFolderInput(
      data,
      size,
      "scanner3d",
      {"frame_00000.json", "depth_00000.png", "conf_00000.png", "frame_00000.jpg", "info.json"},
      fuzz::Scanner3dFolderFiles,
      RecordingFormat::kScanner3d);
}
