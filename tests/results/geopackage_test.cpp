#include "forsense3d/results/geopackage.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "../test_util.hpp"

namespace forsense3d {
namespace {

TEST(GeoPackage, TreesWithLatitudeAndLongitudeAreListedByOgrinfo) {
  const testing::TempDir tmp;
  const std::filesystem::path dir = tmp.str();
  std::vector<TreeRow> trees(3);
  for (int k = 0; k < 3; ++k) {
    trees[k].tree_id = std::to_string(k + 1);
    trees[k].diameter_cm[1].value = 20.0 + k;
    trees[k].latitude_deg = -37.5 + 1e-5 * k;
    trees[k].longitude_deg = 145.0;
    trees[k].tag = "T-" + std::to_string(k + 1);
  }
  trees[2].latitude_deg = NAN;  // not geo-referenced: left out
  const std::string path = (dir / "trees.gpkg").string();
  EXPECT_EQ(WriteTreesGeoPackage(path, trees), 2);
  EXPECT_EQ(WriteTreesGeoPackage(path, trees), 2);  // replaced, not appended
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(e.path().filename(), "trees.gpkg");  // no temporary file left
  if (std::system("command -v ogrinfo > /dev/null 2>&1") != 0) GTEST_SKIP() << "no ogrinfo";
  const std::string listing = (dir / "listing.txt").string();
  ASSERT_EQ(std::system(("ogrinfo -al " + path + " > " + listing).c_str()), 0);
  const std::string text = testing::Slurp(listing);
  EXPECT_NE(text.find("Feature Count: 2"), std::string::npos) << text;
  EXPECT_NE(text.find("tag (String) = T-2"), std::string::npos) << text;
  EXPECT_NE(text.find("POINT (145.0 -37.49999)"), std::string::npos) << text;
  EXPECT_NE(text.find("WGS 84"), std::string::npos);
}

TEST(GeoPackage, AnUnwritablePlaceIsNamed) {
  try {
    WriteTreesGeoPackage("/proc/no-such-dir/trees.gpkg", {});
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/proc/no-such-dir/trees.gpkg"), std::string::npos);
  }
}

}  // namespace
}  // namespace forsense3d
