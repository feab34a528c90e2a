// `measure --all-trees --tags FILE`: ApplyTags on the input's text, both forms (one tag per
// line in walking order, or a CSV naming tag, x_m and y_m), over four fixed trees, three of them
// placed. It returns warnings and documents no exception.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "forsense3d/results/results.hpp"
#include "forsense3d/walkby/survey.hpp"
#include "fuzz_util.hpp"

using namespace forsense3d;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const fuzz::InputHeapBudget heap_budget(size);
  std::vector<TreeRow> trees(4);
  for (int i = 0; i < 3; ++i) {
    trees[i].tree_id = std::to_string(i + 1);
    trees[i].position_m = {2.5 * i, 0.1 * i, 0.0};
    trees[i].position_frame = PositionFrame::kWorld;
  }
  trees[3].tree_id = "unplaced";
  try {
    ApplyTags(trees, fuzz::Text(data, size), 1.0);
  } catch (const std::exception& e) {
    fuzz::Undocumented(e);
  }
  return 0;
}
