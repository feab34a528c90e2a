// A capture's colour image: the input is rgb/000000.png of a capture folder with one valid depth
// frame and no colour intrinsics, so that ReadRgbFrame decodes it whatever its size. The reader
// hands the bytes to OpenCV's imdecode, which sniffs the format (PNG, JPEG and the others it
// was built with) whatever the file's extension.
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
    fuzz::WriteFixtureCapture(d, 1, /*rgb=*/false);
    fuzz::ScratchPath("capture/rgb/000000.png");
    return d;
  }();
  fuzz::WriteFile(dir + "/rgb/000000.png", data, size);
  try {
    const Capture capture = OpenCapture(dir);
    ReadRgbFrame(capture, 0);
  } catch (const CaptureError&) {
  } catch (const std::exception& e) {
    fuzz::Undocumented(e);
  }
  return 0;
}
