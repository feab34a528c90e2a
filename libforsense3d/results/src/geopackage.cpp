#include "forsense3d/results/geopackage.hpp"

#include "forsense3d/core/module.hpp"

namespace forsense3d {

int WriteTreesGeoPackage(const std::string& path, const std::vector<TreeRow>& trees) {
  // GDAL lives in the module "gpkg" (geopackage_gdal.cpp), loaded by the first call.
  static const auto write = ModuleFunction<int(const std::string&, const std::vector<TreeRow>&)>(
      "gpkg", "forsense3d_write_trees_geopackage");
  return write(path, trees);
}

}  // namespace forsense3d
