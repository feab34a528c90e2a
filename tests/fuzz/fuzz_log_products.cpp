// The log products file (`measure --products`): ReadBuckingParams on the input, then what the
// measurement does with the products it read: OptimiseBucking and BuckFixedLengths over a fixed
// 8 m taper. Values the reader accepts must be safe to buck with: a crash, a timeout or a huge
// allocation there is a finding in the reader's checks.
#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "forsense3d/io/capture.hpp"
#include "forsense3d/measure/bucking.hpp"
#include "forsense3d/measure/log_products.hpp"
#include "forsense3d/measure/stem_taper.hpp"
#include "fuzz_util.hpp"

using namespace forsense3d;

namespace {

/// A stem from 0.3 m to 8 m, 36 cm tapering to 10 cm, with a gentle sweep.
StemTaper FixedTaper() {
  std::vector<double> heights, diameters;
  std::vector<Eigen::Vector3d> centres;
  for (int i = 0; i <= 77; ++i) {
    const double h = 0.3 + 0.1 * i;
    heights.push_back(h);
    diameters.push_back(0.36 - 0.26 * (h - 0.3) / 7.7);
    centres.emplace_back(0.02 * std::sin(h), h, 0.0);
  }
  return MakeStemTaper(heights, diameters, centres);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const fuzz::InputHeapBudget heap_budget(size);
  static const std::string path = fuzz::ScratchPath("products.json");
  static const StemTaper taper = FixedTaper();
  fuzz::WriteFile(path, data, size);
  try {
    const BuckingParams params = ReadBuckingParams(path);
    OptimiseBucking(taper, params);
    BuckFixedLengths(taper, 2.4, params);
  } catch (const CaptureError&) {
  } catch (const std::invalid_argument&) {
  } catch (const std::exception& e) {
    fuzz::Undocumented(e);
  }
  return 0;
}
