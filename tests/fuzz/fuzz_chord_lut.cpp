// The chord LUT's disk cache (ChordLut::Default's cache_dir): ChordLut::Load of the input against
// small table parameters (FuzzLutParams: 16 x 16 nodes), then lookups across the loaded table's
// range and at the (d~, p~) of real stems, as MeasureChordDiameter makes them. A cache file
// that does not match is a `false`, never an exception.
#include <cstddef>
#include <cstdint>
#include <string>

#include "forsense3d/measure/chord.hpp"
#include "fuzz_fixtures.hpp"
#include "fuzz_util.hpp"

using namespace forsense3d;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const fuzz::InputHeapBudget heap_budget(size);
  static const std::string path = fuzz::ScratchPath("chord-lut.bin");
  fuzz::WriteFile(path, data, size);
  try {
    ChordLut lut;
    if (!ChordLut::Load(path, fuzz::FuzzLutParams(), &lut)) return 0;
    for (int i = 0; i <= 8; ++i)
      for (int j = 0; j <= 8; ++j)
        lut.Query(lut.d_tilde_min() + (lut.d_tilde_max() - lut.d_tilde_min()) * i / 8.0,
                  lut.p_tilde_min() + (lut.p_tilde_max() - lut.p_tilde_min()) * j / 8.0);
    for (const double d_tilde_cm : {5.0, 12.0, 30.0, 80.0})
      for (const double p_tilde_cm : {40.0, 150.0, 400.0}) lut.Query(d_tilde_cm, p_tilde_cm);
  } catch (const std::exception& e) {
    fuzz::Undocumented(e);
  }
  return 0;
}
