// The GeoPackage writer through GDAL: the on-demand module "gpkg" (core/module.hpp), so that
// only a run that writes a GeoPackage loads GDAL and the libraries of its formats.
#include <gdal/gdal.h>
#include <gdal/ogr_api.h>
#include <gdal/ogr_srs_api.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "forsense3d/core/module.hpp"
#include "forsense3d/results/geopackage.hpp"

namespace forsense3d {

namespace {

struct Field {
  const char* name;
  OGRFieldType type;
};

std::runtime_error Failure(const std::string& path, const std::string& what) {
  return std::runtime_error(path + ": " + what + " (" + CPLGetLastErrorMsg() + ")");
}

/// GDAL's messages kept from stderr while one writer runs (they reach the caller in the
/// exception instead).
struct QuietGdal {
  QuietGdal() { CPLPushErrorHandler(CPLQuietErrorHandler); }
  ~QuietGdal() { CPLPopErrorHandler(); }
};

}  // namespace

FORSENSE3D_MODULE_BUILD_ENTRY

/// WriteTreesGeoPackage (geopackage.hpp), called through the module's entry.
extern "C" __attribute__((visibility("default"))) int forsense3d_write_trees_geopackage(
    const std::string& path, const std::vector<TreeRow>& trees) {
  GDALAllRegister();
  const QuietGdal quiet;
  CPLErrorReset();
  GDALDriverH driver = GDALGetDriverByName("GPKG");
  if (!driver) throw std::runtime_error(path + ": GDAL has no GeoPackage driver");
  // Written beside the target, then renamed over it: a reader never sees half a file.
  const std::string tmp = path + "." + std::to_string(::getpid()) + ".tmp.gpkg";
  std::filesystem::remove(tmp);
  GDALDatasetH ds = GDALCreate(driver, tmp.c_str(), 0, 0, 0, GDT_Unknown, nullptr);
  if (!ds) throw Failure(path, "cannot be created");
  OGRSpatialReferenceH srs = OSRNewSpatialReference(nullptr);
  OSRImportFromEPSG(srs, 4326);
  OSRSetAxisMappingStrategy(srs, OAMS_TRADITIONAL_GIS_ORDER);  // x = longitude
  OGRLayerH layer = GDALDatasetCreateLayer(ds, "trees", srs, wkbPoint, nullptr);
  OSRDestroySpatialReference(srs);
  auto fail = [&](const std::string& what) {
    GDALClose(ds);
    std::filesystem::remove(tmp);
    return Failure(path, what);
  };
  if (!layer) throw fail("cannot create the trees layer");
  static const Field kFields[] = {{"tree_id", OFTString},
                                  {"tag", OFTString},
                                  {"row", OFTInteger},
                                  {"d030_cm", OFTReal},
                                  {"dbh_cm", OFTReal},
                                  {"d270_cm", OFTReal},
                                  {"outline_dbh_cm", OFTReal},
                                  {"straightness_3d", OFTReal},
                                  {"lean_deg", OFTReal},
                                  {"n_frames", OFTInteger},
                                  {"quality", OFTString},
                                  {"x_m", OFTReal},
                                  {"y_m", OFTReal}};
  for (const Field& f : kFields) {
    OGRFieldDefnH defn = OGR_Fld_Create(f.name, f.type);
    const OGRErr err = OGR_L_CreateField(layer, defn, TRUE);
    OGR_Fld_Destroy(defn);
    if (err != OGRERR_NONE) throw fail(std::string("cannot add the field ") + f.name);
  }
  int written = 0;
  if (OGR_L_StartTransaction(layer) != OGRERR_NONE) throw fail("cannot start a transaction");
  for (const TreeRow& t : trees) {
    if (t.method != Method::k3d || !std::isfinite(t.latitude_deg) ||
        !std::isfinite(t.longitude_deg))
      continue;
    OGRFeatureH feature = OGR_F_Create(OGR_L_GetLayerDefn(layer));
    auto real = [&](const char* name, double v) {
      if (std::isfinite(v)) OGR_F_SetFieldDouble(feature, OGR_F_GetFieldIndex(feature, name), v);
    };
    OGR_F_SetFieldString(feature, OGR_F_GetFieldIndex(feature, "tree_id"), t.tree_id.c_str());
    if (!t.tag.empty())
      OGR_F_SetFieldString(feature, OGR_F_GetFieldIndex(feature, "tag"), t.tag.c_str());
    if (t.planted_row > 0)
      OGR_F_SetFieldInteger(feature, OGR_F_GetFieldIndex(feature, "row"), t.planted_row);
    real("d030_cm", t.diameter_cm[0].value);
    real("dbh_cm", t.diameter_cm[1].value);
    real("d270_cm", t.diameter_cm[2].value);
    real("outline_dbh_cm", t.outline_cm[1]);
    real("straightness_3d", t.straightness.value);
    real("lean_deg", t.lean_deg.value);
    real("x_m", t.position_m[0]);
    real("y_m", t.position_m[1]);
    OGR_F_SetFieldInteger(feature, OGR_F_GetFieldIndex(feature, "n_frames"), t.n_frames);
    OGR_F_SetFieldString(feature, OGR_F_GetFieldIndex(feature, "quality"), ToString(t.quality));
    OGRGeometryH point = OGR_G_CreateGeometry(wkbPoint);
    OGR_G_SetPoint_2D(point, 0, t.longitude_deg, t.latitude_deg);
    OGR_F_SetGeometryDirectly(feature, point);
    const OGRErr err = OGR_L_CreateFeature(layer, feature);
    OGR_F_Destroy(feature);
    if (err != OGRERR_NONE) throw fail("cannot write tree " + t.tree_id);
    ++written;
  }
  if (OGR_L_CommitTransaction(layer) != OGRERR_NONE) throw fail("cannot commit the trees");
  GDALFlushCache(ds);
  GDALClose(ds);
  if (CPLGetLastErrorType() >= CE_Failure) {
    std::filesystem::remove(tmp);
    throw Failure(path, "cannot be written");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp);
    throw std::runtime_error(path + ": cannot be written (" + ec.message() + ")");
  }
  return written;
}

}  // namespace forsense3d
