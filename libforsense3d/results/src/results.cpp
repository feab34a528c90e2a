#include "forsense3d/results/results.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "forsense3d/core/enum_names.hpp"

namespace forsense3d {

constexpr EnumName<TreeQuality> kTreeQualityNames[] = {
    {TreeQuality::kGood, "good"},
    {TreeQuality::kFewFrames, "few_frames"},
    {TreeQuality::kNoOkFrames, "no_ok_frames"},
};

const char* ToString(TreeQuality quality) { return NameOf(kTreeQualityNames, quality); }

TreeQuality ParseTreeQuality(const std::string& text) {
  return ValueOf(kTreeQualityNames, text, "tree quality");
}

constexpr EnumName<PositionFrame> kPositionFrameNames[] = {
    {PositionFrame::kWorld, "world"},
    {PositionFrame::kOdometry, "odometry"},
    {PositionFrame::kCamera, "camera"},
};

const char* ToString(PositionFrame frame) { return NameOf(kPositionFrameNames, frame); }

PositionFrame ParsePositionFrame(const std::string& name) {
  return ValueOf(kPositionFrameNames, name, "position frame");
}

constexpr EnumName<LogPlan> kLogPlanNames[] = {{LogPlan::kFrame, "frame"},
                                               {LogPlan::kTree, "tree"}};

const char* ToString(LogPlan plan) { return NameOf(kLogPlanNames, plan); }

LogPlan ParseLogPlan(const std::string& name) { return ValueOf(kLogPlanNames, name, "log plan"); }

bool TreeRow::HasPosition() const {
  return method == Method::k3d && std::isfinite(position_m[0]) && std::isfinite(position_m[1]) &&
         std::isfinite(position_m[2]);
}

TreeQuality QualityOf(int num_ok_frames) {
  return num_ok_frames == 0  ? TreeQuality::kNoOkFrames
         : num_ok_frames < 3 ? TreeQuality::kFewFrames
                             : TreeQuality::kGood;
}

double FrameRow::Value(Quantity q) const {
  if (IsDiameter(q)) return diameter_cm[HeightIndex(q)];
  if (q == Quantity::kSagitta) return max_sagitta_cm;
  if (q == Quantity::kLean) return lean_deg;
  return straightness;
}

const Aggregate& TreeRow::Get(Quantity q) const {
  if (IsDiameter(q)) return diameter_cm[HeightIndex(q)];
  if (q == Quantity::kSagitta) return max_sagitta_cm;
  if (q == Quantity::kLean) return lean_deg;
  return straightness;
}

}  // namespace forsense3d
