// The survey's trees as a GeoPackage point layer (Debian's GDAL), for QGIS and other GIS tools.
#pragma once

#include <string>
#include <vector>

#include "forsense3d/results/results.hpp"

namespace forsense3d {

/// Writes `path` (replaced atomically) holding one point layer "trees" in WGS 84 (EPSG:4326):
/// every point-cloud tree with a latitude and longitude, with its id, tag, row, diameters at
/// 0.3 m, DBH and 2.7 m (per-frame and outline), straightness, lean, frames and quality.
/// Returns the number of trees written. Throws std::runtime_error naming the file on failure.
int WriteTreesGeoPackage(const std::string& path, const std::vector<TreeRow>& trees);

}  // namespace forsense3d
