#include "forsense3d/measure/status.hpp"

#include <stdexcept>

namespace forsense3d {

const char* ToString(MeasureStatus status) {
  switch (status) {
    case MeasureStatus::kNotRun:
      return "not_run";
    case MeasureStatus::kOk:
      return "ok";
    case MeasureStatus::kNoData:
      return "no_data";
    case MeasureStatus::kTooClose:
      return "too_close";
    case MeasureStatus::kNoTrunk:
      return "no_trunk";
    case MeasureStatus::kNoGround:
      return "no_ground";
    case MeasureStatus::kNoOrientation:
      return "no_orientation";
    case MeasureStatus::kHeightOutOfView:
      return "height_out_of_view";
    case MeasureStatus::kStemCutByEdge:
      return "stem_cut_by_edge";
    case MeasureStatus::kTooFewPoints:
      return "too_few_points";
    case MeasureStatus::kOutOfLut:
      return "out_of_lut";
    case MeasureStatus::kLowArcCoverage:
      return "low_arc_coverage";
    case MeasureStatus::kFitDisagreement:
      return "fit_disagreement";
    case MeasureStatus::kOccluded:
      return "occluded";
    case MeasureStatus::kTooNarrow:
      return "too_narrow";
    case MeasureStatus::kUnreadableFrame:
      return "unreadable_frame";
    case MeasureStatus::kError:
      return "error";
  }
  return "unknown";
}

MeasureStatus ParseMeasureStatus(const std::string& name) {
  for (int i = 0; i <= static_cast<int>(MeasureStatus::kError); ++i) {
    const auto s = static_cast<MeasureStatus>(i);
    if (name == ToString(s)) return s;
  }
  throw std::invalid_argument("unknown status \"" + name + "\"");
}

}  // namespace forsense3d
