#include "forsense3d/measure/stem_profile.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "forsense3d/measure/section.hpp"

namespace forsense3d {

void StemProfileParams::Check() const {
  if (!(step_m >= 0.01))
    throw std::invalid_argument("StemProfileParams: step_m must be at least 0.01 m");
  if (!(start_m >= 0.0 && max_height_m > start_m))
    throw std::invalid_argument("StemProfileParams: need 0 <= start_m < max_height_m");
  arc.Check();
}

namespace {

/// The highest height of a trunk run's centre pixel: the top of the stem the frame shows.
double TopOfTheMask(const SectionInput& in) {
  const ScanGrid grid{in.scan_axis, in.cloud->width_px, in.cloud->height_px};
  double top = -std::numeric_limits<double>::infinity();
  for (const ScanRun& run : *in.runs) {
    const float h = (*in.heights_m)[grid.Index(run.line, run.centre())];
    if (std::isfinite(h)) top = std::max(top, static_cast<double>(h));
  }
  return top;
}

}  // namespace

StemProfile MeasureStemProfile(const SectionInput& in, const StemProfileParams& p) {
  p.Check();
  in.Check();
  StemProfile out;
  const double top = std::min(p.max_height_m, TopOfTheMask(in));
  const int n =
      top >= p.start_m ? static_cast<int>(std::floor((top - p.start_m) / p.step_m + 1e-9)) + 1 : 0;
  for (int i = 0; i < n; ++i) {
    ProfileSection s;
    s.height_m = p.start_m + i * p.step_m;
    const SectionArc arc = GatherSectionArc(in, s.height_m, p.arc);
    s.num_scanlines = static_cast<int>(arc.lines.size());
    const ArcCentre c = ChordCentreOfArc(arc, in.intrinsics, in.scan_axis, p.model);
    s.status = c.status;
    if (s.status == MeasureStatus::kOk) {
      s.diameter_m = c.chord.diameter_m;
      s.centre_in_camera = c.centre_in_camera;
      s.centre_in_stem = arc.section_from_camera * c.centre_in_camera;
      out.top_height_m = s.height_m;
      ++out.num_ok;
    }
    out.sections.push_back(s);
  }
  return out;
}

}  // namespace forsense3d
