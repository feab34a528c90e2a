// A capture's frames.csv (timestamps, per-frame gravity, camera poses): OpenCapture on a capture
// folder of three valid frames (000000 to 000002) whose frames.csv is the input, then every
// frame read with its gravity.
#include <cstddef>
#include <cstdint>

#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/capture_folder.hpp"
#include "fuzz_fixtures.hpp"
#include "fuzz_util.hpp"

using namespace forsense3d;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const fuzz::InputHeapBudget heap_budget(size);
  static const std::string dir = [] {
    const std::string d = fuzz::ScratchPath("capture");
    fuzz::WriteFixtureCapture(d, 3, /*rgb=*/false);
    return d;
  }();
  fuzz::WriteFile(dir + "/frames.csv", data, size);
  fuzz::FuzzOpenCapture(dir);
  return 0;
}
