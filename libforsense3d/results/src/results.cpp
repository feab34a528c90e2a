#include "forsense3d/results/results.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "forsense3d/core/enum_names.hpp"

namespace forsense3d {

constexpr EnumName<Method> kMethodNames[] = {{Method::k3d, "3d"}, {Method::k2d, "2d"}};

const char* ToString(Method method) { return NameOf(kMethodNames, method); }

Method ParseMethod(const std::string& text) { return ValueOf(kMethodNames, text, "method"); }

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

constexpr EnumName<Quantity> kQuantityKeys[] = {
    {Quantity::kD030, "d030_cm"},
    {Quantity::kDbh, "dbh_cm"},
    {Quantity::kD270, "d270_cm"},
    {Quantity::kStraightness, "straightness"},
    {Quantity::kSagitta, "max_sagitta_cm"},
    {Quantity::kLean, "lean_deg"},
};
constexpr EnumName<Quantity> kQuantityLabels[] = {
    {Quantity::kD030, "D0.3"},
    {Quantity::kDbh, "DBH"},
    {Quantity::kD270, "D2.7"},
    {Quantity::kStraightness, "straightness"},
    {Quantity::kSagitta, "sagitta"},
    {Quantity::kLean, "lean"},
};

const char* Key(Quantity q) { return NameOf(kQuantityKeys, q); }

const char* Label(Quantity q) { return NameOf(kQuantityLabels, q); }

Quantity ParseQuantity(const std::string& key) { return ValueOf(kQuantityKeys, key, "quantity"); }

bool IsDiameter(Quantity q) {
  return q == Quantity::kD030 || q == Quantity::kDbh || q == Quantity::kD270;
}

size_t HeightIndex(Quantity diameter) {
  switch (diameter) {
    case Quantity::kD030:
      return 0;
    case Quantity::kDbh:
      return 1;
    case Quantity::kD270:
      return 2;
    default:
      break;
  }
  throw std::invalid_argument(std::string("HeightIndex: ") + Key(diameter) + " has no height");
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
