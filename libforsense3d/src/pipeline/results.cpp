#include "forsense3d/pipeline/results.hpp"

#include <stdexcept>
#include <string>

namespace forsense3d {

const char* ToString(Method method) { return method == Method::k2d ? "2d" : "3d"; }

Method ParseMethod(const std::string& text) {
  if (text == "3d") return Method::k3d;
  if (text == "2d") return Method::k2d;
  throw std::invalid_argument("unknown method \"" + text + "\" (3d or 2d)");
}

const char* ToString(TreeQuality quality) {
  switch (quality) {
    case TreeQuality::kGood:
      return "good";
    case TreeQuality::kFewFrames:
      return "few_frames";
    case TreeQuality::kNoOkFrames:
      return "no_ok_frames";
  }
  return "no_ok_frames";
}

TreeQuality ParseTreeQuality(const std::string& text) {
  for (TreeQuality q : {TreeQuality::kGood, TreeQuality::kFewFrames, TreeQuality::kNoOkFrames})
    if (text == ToString(q)) return q;
  throw std::invalid_argument("unknown tree quality \"" + text + "\"");
}

TreeQuality QualityOf(int num_ok_frames) {
  return num_ok_frames == 0  ? TreeQuality::kNoOkFrames
         : num_ok_frames < 3 ? TreeQuality::kFewFrames
                             : TreeQuality::kGood;
}

const char* Key(Quantity q) {
  switch (q) {
    case Quantity::kD030:
      return "d030_cm";
    case Quantity::kDbh:
      return "dbh_cm";
    case Quantity::kD270:
      return "d270_cm";
    case Quantity::kStraightness:
      return "straightness";
    case Quantity::kSagitta:
      return "max_sagitta_cm";
    case Quantity::kLean:
      return "lean_deg";
  }
  return "straightness";
}

const char* Label(Quantity q) {
  switch (q) {
    case Quantity::kD030:
      return "D0.3";
    case Quantity::kDbh:
      return "DBH";
    case Quantity::kD270:
      return "D2.7";
    case Quantity::kStraightness:
      return "straightness";
    case Quantity::kSagitta:
      return "sagitta";
    case Quantity::kLean:
      return "lean";
  }
  return "straightness";
}

Quantity ParseQuantity(const std::string& key) {
  for (Quantity q : kComparedQuantities)
    if (key == Key(q)) return q;
  throw std::invalid_argument("unknown quantity \"" + key + "\"");
}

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
