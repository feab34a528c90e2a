#include "forsense3d/results/quantity.hpp"

#include <stdexcept>
#include <string>

#include "forsense3d/core/enum_names.hpp"

namespace forsense3d {

constexpr EnumName<Method> kMethodNames[] = {{Method::k3d, "3d"}, {Method::k2d, "2d"}};

const char* ToString(Method method) { return NameOf(kMethodNames, method); }

Method ParseMethod(const std::string& text) { return ValueOf(kMethodNames, text, "method"); }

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

}  // namespace forsense3d
