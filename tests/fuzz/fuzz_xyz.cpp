// Point clouds, ASCII: ReadPointCloud on the input saved as input.xyz, which goes to ReadXyz
// (x y z per line, spaces, tabs, commas or semicolons between; a header line and comments
// skipped) and computes the points' bounds.
#include <cstddef>
#include <cstdint>

#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const forsense3d::fuzz::InputHeapBudget heap_budget(size);
  return forsense3d::fuzz::FuzzPointCloud(data, size, "xyz");
}
