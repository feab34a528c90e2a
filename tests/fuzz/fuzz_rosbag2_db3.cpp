// A rosbag2 .db3 (SQLite) file: OpenRecording on the input as a lone .db3, read as untrusted
// (defensive mode, limits, a work budget; topics and messages tables, CDR messages), the capture
// built from its topics, then every frame read (the first kMaxFrames).
#include <cstddef>
#include <cstdint>

#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/recording.hpp"
#include "fuzz_util.hpp"

using namespace forsense3d;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const fuzz::InputHeapBudget heap_budget(size);
  static const std::string path = fuzz::ScratchPath("input.db3");
  fuzz::RemoveSqliteSidecars(path);
  fuzz::WriteFile(path, data, size);
  fuzz::FuzzOpenRecording(path, RecordingFormat::kRosbag2);
  return 0;
}
