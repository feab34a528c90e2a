// Point clouds, LAS: ReadPointCloud on the input saved as input.las, which goes to ReadLas
// (LAS 1.0-1.4, point formats 0-3 and 6-8, a 1.4 header's 64-bit point count; LAZ refused) and
// computes the points' bounds.
#include <cstddef>
#include <cstdint>

#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const forsense3d::fuzz::InputHeapBudget heap_budget(size);
  return forsense3d::fuzz::FuzzPointCloud(data, size, "las");
}
