// An earlier `measure` output's results.json read back: ReadMeasurementResults on the input
// (frames and trees as JSON, enum names, tree ids as numbers or text), then the rows written
// back as frames.csv and trees.csv.
#include <cstddef>
#include <cstdint>
#include <string>

#include "forsense3d/io/capture.hpp"
#include "forsense3d/results/results_io.hpp"
#include "fuzz_util.hpp"

using namespace forsense3d;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const fuzz::InputHeapBudget heap_budget(size);
  static const std::string path = fuzz::ScratchPath("results.json");
  fuzz::WriteFile(path, data, size);
  try {
    std::string capture_path;
    const CaptureMeasurement m = ReadMeasurementResults(path, &capture_path);
    FramesCsv(m.frames);
    TreesCsv(m.trees);
  } catch (const CaptureError&) {
  } catch (const std::exception& e) {
    fuzz::Undocumented(e);
  }
  return 0;
}
