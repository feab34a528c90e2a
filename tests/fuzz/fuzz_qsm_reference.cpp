// `forsense3d synth --from-cloud --reference FILE`: ReadQsmReference on the input (TreeQSM's
// tab-separated cylinders, or rTwig's CSV with a header), the stem's diameters at 0.3, 1.3 and
// 2.7 m above a base at z = 0.
#include <cstddef>
#include <cstdint>

#include "forsense3d/io/capture.hpp"
#include "forsense3d/synth/from_cloud.hpp"
#include "fuzz_util.hpp"

using namespace forsense3d;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const fuzz::InputHeapBudget heap_budget(size);
  static const std::string path = fuzz::ScratchPath("qsm.txt");
  fuzz::WriteFile(path, data, size);
  try {
    synth::ReadQsmReference(path, 0.0);
  } catch (const CaptureError&) {
  } catch (const std::exception& e) {
    fuzz::Undocumented(e);
  }
  return 0;
}
