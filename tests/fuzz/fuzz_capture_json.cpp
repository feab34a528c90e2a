// capture.json: OpenCapture on a capture folder whose capture.json is the input (its depth and
// colour PNGs and frames.csv fixed and valid, 32 x 24), then every frame read as `measure`
// reads it (ReadDepthFrame, ReadRgbFrame, the gravity).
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
    fuzz::WriteFixtureCapture(d, 1, /*rgb=*/true);
    return d;
  }();
  fuzz::WriteFile(dir + "/capture.json", data, size);
  fuzz::FuzzOpenCapture(dir);
  return 0;
}
