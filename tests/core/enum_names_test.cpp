#include "forsense3d/core/enum_names.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace forsense3d {
namespace {

enum class Fruit { kApple, kPear, kPlum };
constexpr EnumName<Fruit> kFruitNames[] = {
    {Fruit::kApple, "apple"},
    {Fruit::kPear, "pear"},
    {Fruit::kPlum, "plum"},
};

TEST(EnumNames, EachEnumeratorReadsBackFromItsName) {
  for (const EnumName<Fruit>& e : kFruitNames) {
    EXPECT_STREQ(NameOf(kFruitNames, e.value), e.name);
    EXPECT_EQ(ValueOf(kFruitNames, e.name, "fruit"), e.value);
  }
  EXPECT_EQ(NamesOf(kFruitNames), "apple, pear, plum");
}

TEST(EnumNames, AnUnknownNameIsAnErrorListingTheChoices) {
  try {
    ValueOf(kFruitNames, "quince", "fruit");
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "unknown fruit \"quince\" (one of: apple, pear, plum)");
  }
  EXPECT_THROW(ValueOf(kFruitNames, "", "fruit"), std::invalid_argument);
  EXPECT_THROW(ValueOf(kFruitNames, "Apple", "fruit"), std::invalid_argument);  // exact names
}

TEST(EnumNames, AValueNoEntryNamesReadsAsAQuestionMark) {
  EXPECT_STREQ(NameOf(kFruitNames, static_cast<Fruit>(7)), "?");
}

}  // namespace
}  // namespace forsense3d
