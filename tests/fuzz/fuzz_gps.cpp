// `measure --all-trees --gps FILE`: ParseGpsTrack on the input's text (a CSV naming timestamp_s,
// latitude_deg and longitude_deg), then FitGeoReferenceToGps of the fixes to a fixed camera
// path (20 m along x over 10 s, z up), as the command does.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "forsense3d/walkby/survey.hpp"
#include "fuzz_util.hpp"

using namespace forsense3d;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const fuzz::InputHeapBudget heap_budget(size);
  static const std::vector<std::pair<double, Eigen::Vector3d>> camera_track = [] {
    std::vector<std::pair<double, Eigen::Vector3d>> t;
    for (int i = 0; i <= 100; ++i) t.emplace_back(0.1 * i, Eigen::Vector3d(0.2 * i, 0.01 * i, 1.4));
    return t;
  }();
  try {
    const std::vector<GpsFix> track = ParseGpsTrack(fuzz::Text(data, size));
    std::string why;
    FitGeoReferenceToGps(track, camera_track, Eigen::Vector3d::UnitZ(), &why);
  } catch (const std::invalid_argument&) {
  } catch (const std::exception& e) {
    fuzz::Undocumented(e);
  }
  return 0;
}
