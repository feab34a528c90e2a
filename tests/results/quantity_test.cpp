#include "forsense3d/results/quantity.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

namespace forsense3d {
namespace {

TEST(Quantity, KeysLabelsAndHeights) {
  for (Quantity q : kQuantities) EXPECT_EQ(ParseQuantity(Key(q)), q);
  EXPECT_STREQ(Key(Quantity::kDbh), "dbh_cm");
  EXPECT_STREQ(Label(Quantity::kD030), "D0.3");
  EXPECT_EQ(HeightIndex(Quantity::kD270), 2u);
  EXPECT_FALSE(IsDiameter(Quantity::kStraightness));
  EXPECT_THROW(HeightIndex(Quantity::kStraightness), std::invalid_argument);
  EXPECT_THROW(ParseQuantity("dbh"), std::invalid_argument);
}

TEST(Method, NamesAndTableOrder) {
  EXPECT_EQ(ParseMethod("2d"), Method::k2d);
  EXPECT_STREQ(ToString(Method::k3d), "3d");
  EXPECT_LT(Method::k2d, Method::k3d);  // the baseline first in every table
  EXPECT_THROW(ParseMethod("all"), std::invalid_argument);
}

TEST(Quantity, EveryComparedQuantityHasOneKeyAndLabel) {
  std::set<std::string> keys, labels;
  for (Quantity q : kComparedQuantities) {
    keys.insert(Key(q));
    labels.insert(Label(q));
    EXPECT_EQ(IsDiameter(q), q == Quantity::kD030 || q == Quantity::kDbh || q == Quantity::kD270);
  }
  EXPECT_EQ(keys.size(), kComparedQuantities.size());
  EXPECT_EQ(labels.size(), kComparedQuantities.size());
  for (size_t i = 0; i < kNumHeights; ++i) EXPECT_EQ(HeightIndex(kDiameters[i]), i);
  EXPECT_TRUE(std::isnan(kNotMeasured));
}

}  // namespace
}  // namespace forsense3d
