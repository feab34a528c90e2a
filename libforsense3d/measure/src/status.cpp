#include "forsense3d/measure/status.hpp"

#include <stdexcept>

#include "forsense3d/core/enum_names.hpp"

namespace forsense3d {

constexpr EnumName<MeasureStatus> kMeasureStatusNames[] = {
    {MeasureStatus::kNotRun, "not_run"},
    {MeasureStatus::kOk, "ok"},
    {MeasureStatus::kNoData, "no_data"},
    {MeasureStatus::kTooClose, "too_close"},
    {MeasureStatus::kNoTrunk, "no_trunk"},
    {MeasureStatus::kNoGround, "no_ground"},
    {MeasureStatus::kNoOrientation, "no_orientation"},
    {MeasureStatus::kHeightOutOfView, "height_out_of_view"},
    {MeasureStatus::kStemCutByEdge, "stem_cut_by_edge"},
    {MeasureStatus::kTooFewPoints, "too_few_points"},
    {MeasureStatus::kOutOfLut, "out_of_lut"},
    {MeasureStatus::kLowArcCoverage, "low_arc_coverage"},
    {MeasureStatus::kFitDisagreement, "fit_disagreement"},
    {MeasureStatus::kOccluded, "occluded"},
    {MeasureStatus::kTooNarrow, "too_narrow"},
    {MeasureStatus::kUnreadableFrame, "unreadable_frame"},
    {MeasureStatus::kError, "error"},
};

const char* ToString(MeasureStatus status) { return NameOf(kMeasureStatusNames, status); }

MeasureStatus ParseMeasureStatus(const std::string& name) {
  return ValueOf(kMeasureStatusNames, name, "status");
}

}  // namespace forsense3d
