// `measure`'s CSV outputs read back (`compare`, the database's merge of earlier runs): the
// input's first byte picks the reader, modulo 4: 0 ReadFramesCsv (frames.csv), 1 ReadTreesCsv
// (trees.csv), 2 ReadProfilesCsv (profiles.csv), 3 ReadLogsCsv (logs.csv); the rest is the
// file. The rows read are written back with the matching writer.
#include <cstddef>
#include <cstdint>
#include <string>

#include "forsense3d/io/capture.hpp"
#include "forsense3d/results/results_io.hpp"
#include "fuzz_util.hpp"

using namespace forsense3d;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const fuzz::InputHeapBudget heap_budget(size);
  if (size < 1) return 0;
  static const std::string path = fuzz::ScratchPath("results.csv");
  fuzz::WriteFile(path, data + 1, size - 1);
  try {
    switch (data[0] % 4) {
      case 0:
        FramesCsv(ReadFramesCsv(path));
        break;
      case 1:
        TreesCsv(ReadTreesCsv(path));
        break;
      case 2:
        ProfilesCsv(ReadProfilesCsv(path));
        break;
      default:
        LogsCsv(ReadLogsCsv(path));
        break;
    }
  } catch (const CaptureError&) {
  } catch (const std::exception& e) {
    fuzz::Undocumented(e);
  }
  return 0;
}
