#include "forsense3d/measure/stem_profile.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "forsense3d/measure/section.hpp"
#include "forsense3d/measure/stem_form.hpp"

namespace forsense3d {

void StemProfileParams::Check() const {
  if (!(step_m >= 0.01))
    throw std::invalid_argument("StemProfileParams: step_m must be at least 0.01 m");
  if (!(start_m >= 0.0 && max_height_m > start_m))
    throw std::invalid_argument("StemProfileParams: need 0 <= start_m < max_height_m");
  if (!(error_half_window_m > 0.0))
    throw std::invalid_argument("StemProfileParams: error_half_window_m must be > 0");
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

/// Each ok section's centre standard errors from the scatter of its neighbours' centres about
/// their local quadratic (the same smoothing the form uses).
void AddCentreErrors(StemProfile& prof, double half_window_m) {
  std::vector<double> hs;
  std::vector<Eigen::Vector3d> cs;
  std::vector<size_t> idx;
  for (size_t i = 0; i < prof.sections.size(); ++i)
    if (prof.sections[i].status == MeasureStatus::kOk) {
      hs.push_back(prof.sections[i].height_m);
      cs.push_back(prof.sections[i].centre_in_stem);
      idx.push_back(i);
    }
  const std::vector<Eigen::Vector3d> smooth = SmoothCentreLine(hs, cs, half_window_m);
  for (size_t k = 0; k < hs.size(); ++k) {
    double sxx = 0.0, szz = 0.0;
    int n = 0;
    for (size_t j = 0; j < hs.size(); ++j) {
      if (std::abs(hs[j] - hs[k]) > half_window_m + 1e-9) continue;
      const Eigen::Vector3d r = cs[j] - smooth[j];
      sxx += r.x() * r.x();
      szz += r.z() * r.z();
      ++n;
    }
    if (n < 6) continue;
    ProfileSection& s = prof.sections[idx[k]];
    s.centre_se_across_m = std::sqrt(sxx / (n - 3));
    s.centre_se_towards_m = std::sqrt(szz / (n - 3));
  }
}

}  // namespace

StemProfile MeasureStemProfile(const SectionInput& in, const StemProfileParams& p) {
  p.Check();
  in.Check();
  StemProfile out;
  SectionArcParams arc_params = p.arc;
  arc_params.edge_candidates = false;  // the chord centres read no tangents
  const double top = std::min(p.max_height_m, TopOfTheMask(in));
  const int n =
      top >= p.start_m ? static_cast<int>(std::floor((top - p.start_m) / p.step_m + 1e-9)) + 1 : 0;
  for (int i = 0; i < n; ++i) {
    ProfileSection s;
    s.height_m = p.start_m + i * p.step_m;
    const SectionArc arc = GatherSectionArc(in, s.height_m, arc_params);
    s.num_scanlines = static_cast<int>(arc.lines.size());
    const ArcCentre c = ChordCentreOfArc(
        arc, in.intrinsics, in.scan_axis, ChordLut::Default(p.model, p.lut_cache_dir));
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
  AddCentreErrors(out, p.error_half_window_m);
  return out;
}

}  // namespace forsense3d
