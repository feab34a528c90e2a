// Why a measurement is, or is not, usable.
#pragma once

#include <string>

namespace forsense3d {

enum class MeasureStatus {
  kNotRun,  ///< the stage did not run (an earlier stage failed)
  kOk,
  kNoData,           ///< the frame has (almost) no valid depth
  kTooClose,         ///< the middle of the view has no depth: the sensor is inside its range
  kNoTrunk,          ///< no trunk region found from the trunk seed
  kNoGround,         ///< no ground region or no level ground plane
  kNoOrientation,    ///< too few trunk centre points in the 1.0-1.8 m stripes
  kHeightOutOfView,  ///< the measuring height is not in the frame (or not on the trunk mask)
  kStemCutByEdge,    ///< the trunk touches the image border at this height
  kTooFewPoints,     ///< too few arc points at this height
  kOutOfLut,         ///< (d~, p~) lies outside the lookup table's domain
  kLowArcCoverage,   ///< the arc spans too small an angle for a trustworthy circle
  kFitDisagreement,  ///< chord+LUT and the circle fit differ by more than the tolerance
  kOccluded,         ///< something nearer hides the stem's edge on every line at this height
  kTooNarrow,        ///< the stem is only a few pixels wide at this height: no width to measure
  kUnreadableFrame,  ///< the frame's file could not be read (the capture's other frames are)
  kError,            ///< measuring the frame failed unexpectedly (the message in the detail)
};

/// snake_case name used in CSV and JSON output ("ok", "no_trunk", ...).
const char* ToString(MeasureStatus status);
/// The status of a ToString name; throws std::invalid_argument for any other text.
MeasureStatus ParseMeasureStatus(const std::string& name);

}  // namespace forsense3d
