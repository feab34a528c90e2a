// truth.json: ReadTruth on the input, then the lookups a comparison makes (FindTree of each
// frame's trees) and the writer on what was read (TruthToJson).
#include <cstddef>
#include <cstdint>

#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/truth.hpp"
#include "fuzz_util.hpp"

using namespace forsense3d;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const fuzz::InputHeapBudget heap_budget(size);
  static const std::string path = fuzz::ScratchPath("truth.json");
  fuzz::WriteFile(path, data, size);
  try {
    const CaptureTruth truth = ReadTruth(path);
    for (const FrameTruth& f : truth.frames)
      for (const TreeId& id : f.tree_ids) truth.FindTree(id);
    TruthToJson(truth);
  } catch (const CaptureError&) {
  } catch (const std::exception& e) {
    fuzz::Undocumented(e);
  }
  return 0;
}
