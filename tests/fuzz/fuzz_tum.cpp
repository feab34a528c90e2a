// TUM RGB-D folders: the input's first byte picks the file it replaces in an otherwise valid
// folder (fuzz_fixtures.hpp), modulo 7: 0 depth.txt (timestamps and paths, which must stay in
// the folder), 1 calibration.txt ("fx fy cx cy"), 2 groundtruth.txt (poses), 3 the first depth
// PNG, 4 accelerometer.txt, 5 rgb.txt, 6 the colour PNG; the rest is the file. OpenRecording as a
// TUM folder, then every frame read (the first kMaxFrames).
#include <cstddef>
#include <cstdint>

#include "fuzz_folder.hpp"

using namespace forsense3d;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return fuzz::FuzzFolderInput(data,
                               size,
                               "tum",
                               {"depth.txt",
                                "calibration.txt",
                                "groundtruth.txt",
                                "depth/1.000000.png",
                                "accelerometer.txt",
                                "rgb.txt",
                                "rgb/1.005.png"},
                               fuzz::TumFolderFiles,
                               RecordingFormat::kTum);
}
