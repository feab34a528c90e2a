// Stray Scanner folders: the input's first byte picks the file it replaces in an otherwise valid
// folder (fuzz_fixtures.hpp), modulo 7: 0 odometry.csv, 1 camera_matrix.csv, 2 imu.csv, 3 rgb.mp4
// (its track header gives the colour camera's size), 4 depth/000000.npy (in a folder whose
// first frame is a .npy), 5 confidence/000000.png, 6 depth/000000.png; the rest is the file.
// OpenRecording as a Stray Scanner folder, then every frame read (the first kMaxFrames).
#include <cstddef>
#include <cstdint>

#include "fuzz_folder.hpp"

using namespace forsense3d;

namespace {

/// The folder for the .npy (selector 4) has it as frame 000000, in place of the PNG.
bool LeaveOut(size_t k, const std::string& path) { return k == 4 && path == "depth/000000.png"; }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return fuzz::FuzzFolderInput(data,
                               size,
                               "stray",
                               {"odometry.csv",
                                "camera_matrix.csv",
                                "imu.csv",
                                "rgb.mp4",
                                "depth/000000.npy",
                                "confidence/000000.png",
                                "depth/000000.png"},
                               fuzz::StrayFolderFiles,
                               RecordingFormat::kStrayScanner,
                               LeaveOut);
}
