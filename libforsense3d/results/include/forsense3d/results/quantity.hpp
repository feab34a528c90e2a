// What forsense3d measures and with which method: the two stem methods, the quantities in
// output order with their column keys and labels, and NaN for "not measured".
#pragma once

#include <array>
#include <cstddef>
#include <limits>
#include <string>

namespace forsense3d {

/// The two stem methods, in the order tables list them (the baseline first).
enum class Method {
  k2d,  ///< the 2D depth-image method of the ForSense paper
  k3d,  ///< the point-cloud method (Xiang et al. 2025 and its extensions)
};
const char* ToString(Method method);  ///< "3d", "2d"
/// "3d" or "2d"; throws std::invalid_argument otherwise.
Method ParseMethod(const std::string& text);

/// The measured quantities, in output order.
enum class Quantity { kD030, kDbh, kD270, kStraightness, kSagitta, kLean };
/// The quantities trees.csv counts its frames for.
inline constexpr std::array<Quantity, 4> kQuantities = {
    Quantity::kD030, Quantity::kDbh, Quantity::kD270, Quantity::kStraightness};
/// The quantities `compare` scores against truth: those, the maximum sagitta (cm) and the
/// lean (degrees).
inline constexpr std::array<Quantity, 6> kComparedQuantities = {Quantity::kD030,
                                                                Quantity::kDbh,
                                                                Quantity::kD270,
                                                                Quantity::kStraightness,
                                                                Quantity::kSagitta,
                                                                Quantity::kLean};
/// The diameters, one per section height (FrameParams::section_heights_m), in order.
inline constexpr std::array<Quantity, 3> kDiameters = {
    Quantity::kD030, Quantity::kDbh, Quantity::kD270};
inline constexpr size_t kNumHeights = kDiameters.size();
/// "d030_cm", "dbh_cm", "d270_cm", "straightness", "max_sagitta_cm", "lean_deg"
const char* Key(Quantity q);
/// "D0.3", "DBH", "D2.7", "straightness", "sagitta", "lean"
const char* Label(Quantity q);
/// A Key; throws std::invalid_argument otherwise.
Quantity ParseQuantity(const std::string& key);
bool IsDiameter(Quantity q);
/// The section index of a diameter (0, 1, 2).
size_t HeightIndex(Quantity diameter);

inline constexpr double kNotMeasured = std::numeric_limits<double>::quiet_NaN();

}  // namespace forsense3d
