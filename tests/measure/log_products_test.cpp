#include "forsense3d/measure/log_products.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "../test_util.hpp"
#include "forsense3d/io/capture.hpp"

namespace forsense3d {
namespace {

// A file in a folder removed when the test binary ends.
std::string Write(const std::string& name, const std::string& text) {
  static const testing::TempDir dir;
  const std::string path = dir / name;
  std::ofstream(path) << text;
  return path;
}

TEST(ReadBuckingParams, RoundTripsTheDefaults) {
  const BuckingParams d;
  const BuckingParams r = ReadBuckingParams(Write("defaults.json", BuckingParamsToJson(d)));
  EXPECT_EQ(BuckingParamsToJson(r), BuckingParamsToJson(d));
  ASSERT_EQ(r.products.size(), d.products.size());
  EXPECT_EQ(r.products[0].name, "sawlog");
  EXPECT_DOUBLE_EQ(r.products[0].min_length_m, 2.4);
}

TEST(ReadBuckingParams, MissingFieldsTakeTheDefaults) {
  const BuckingParams r = ReadBuckingParams(Write("partial.json",
                                                  R"({"kerf_m": 0.004, "volume_formula": "newton",
          "products": [{"name": "veneer", "min_length_m": 2.6, "value_per_m3": 180}]})"));
  EXPECT_DOUBLE_EQ(r.kerf_m, 0.004);
  EXPECT_DOUBLE_EQ(r.trim_m, 0.1);
  EXPECT_EQ(r.volume.formula, VolumeFormula::kNewton);
  ASSERT_EQ(r.products.size(), 1u);
  EXPECT_EQ(r.products[0].name, "veneer");
  EXPECT_DOUBLE_EQ(r.products[0].max_length_m, 2.6);  // one length when no maximum is given
  EXPECT_DOUBLE_EQ(r.products[0].min_small_end_diameter_cm, 15.0);
}

TEST(ReadBuckingParams, BadFilesSayWhatIsWrong) {
  EXPECT_THROW(ReadBuckingParams(Write("notjson.json", "{")), CaptureError);
  EXPECT_THROW(ReadBuckingParams(Write("array.json", "[]")), CaptureError);
  EXPECT_THROW(ReadBuckingParams(Write("empty.json", R"({"products": []})")), CaptureError);
  try {
    ReadBuckingParams(Write("type.json", R"({"products": [{"min_length_m": "long"}]})"));
    FAIL() << "no throw";
  } catch (const CaptureError& e) {
    EXPECT_NE(e.problem().find("products[0]"), std::string::npos) << e.problem();
    EXPECT_NE(e.problem().find("min_length_m"), std::string::npos);
  }
  EXPECT_THROW(ReadBuckingParams(Write("range.json", R"({"kerf_m": -1})")), std::invalid_argument);
  EXPECT_THROW(ReadBuckingParams(Write("formula.json", R"({"volume_formula": "cubic"})")),
               std::invalid_argument);
  EXPECT_THROW(ReadBuckingParams("/nonexistent/products.json"), CaptureError);
}

}  // namespace
}  // namespace forsense3d
