// The files and tables `forsense3d compare` writes from a Comparison.
#pragma once

#include <string>

#include "forsense3d/eval/compare.hpp"

namespace forsense3d {

/// accuracy.csv: one line per AccuracyRow.
std::string AccuracyCsv(const Comparison& c);
/// matched.csv: one line per matched frame- and tree-level value (for plots).
std::string MatchedCsv(const Comparison& c);
/// The tables as Markdown: overall per method and height (frame and tree level), MAE per tilt
/// bin and per distance bin side by side for the methods, straightness, repeatability.
std::string FormatComparisonTables(const Comparison& c);

}  // namespace forsense3d
