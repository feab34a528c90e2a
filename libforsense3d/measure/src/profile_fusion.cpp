#include "forsense3d/measure/profile_fusion.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <map>
#include <stdexcept>

#include "forsense3d/core/robust_stats.hpp"

namespace forsense3d {

void ProfileFusionParams::Check() const {
  if (!(min_centre_se_m > 0.0))
    throw std::invalid_argument("ProfileFusionParams: min_centre_se_m must be > 0");
  if (!(default_centre_se_m > 0.0))
    throw std::invalid_argument("ProfileFusionParams: default_centre_se_m must be > 0");
  if (!(axial_se_m > 0.0))
    throw std::invalid_argument("ProfileFusionParams: axial_se_m must be > 0");
}

StemProfile FusedProfile::AsStemProfile() const {
  StemProfile p;
  for (const FusedSection& f : sections) {
    ProfileSection s;
    s.height_m = f.height_m;
    if (f.num_views > 0) {
      s.status = MeasureStatus::kOk;
      s.diameter_m = f.diameter_m;
      s.centre_in_stem = f.centre_in_world;
      s.centre_in_camera = f.centre_in_world;
      s.centre_se_across_m = s.centre_se_towards_m = f.centre_se_m;
      p.top_height_m = f.height_m;
      ++p.num_ok;
    } else {
      s.status = MeasureStatus::kHeightOutOfView;
    }
    p.sections.push_back(s);
  }
  return p;
}

FusedProfile FuseProfiles(const std::vector<ProfileView>& views, const ProfileFusionParams& p) {
  p.Check();
  struct Acc {
    Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
    Eigen::Vector3d weighted = Eigen::Vector3d::Zero();
    std::vector<double> diameters;
    int n = 0;
  };
  std::map<long, Acc> by_height;  // keyed by height in mm
  for (const ProfileView& v : views) {
    if (!v.profile) throw std::invalid_argument("FuseProfiles: a view without a profile");
    // Stem frame -> world: the world_from_camera rotation after camera_from_stem.
    const Eigen::Matrix3d world_from_stem =
        v.world_from_camera.rotation * v.stem_from_camera.transpose();
    for (const ProfileSection& s : v.profile->sections) {
      Acc& a = by_height[std::lround(1000.0 * s.height_m)];
      if (s.status != MeasureStatus::kOk) continue;
      auto se = [&](double x) {
        return std::max(std::isfinite(x) ? x : p.default_centre_se_m, p.min_centre_se_m);
      };
      const double sx = se(s.centre_se_across_m), sz = se(s.centre_se_towards_m);
      // Information in the stem frame: across (x) and along the sight line (z) as the errors
      // say, and along the axis (y) as well as the views' heights agree.
      const Eigen::Vector3d info_stem(
          1.0 / (sx * sx), 1.0 / (p.axial_se_m * p.axial_se_m), 1.0 / (sz * sz));
      const Eigen::Matrix3d info =
          world_from_stem * info_stem.asDiagonal() * world_from_stem.transpose();
      const Eigen::Vector3d c =
          v.world_from_camera.rotation * s.centre_in_camera + v.world_from_camera.position_m;
      a.info += info;
      a.weighted += info * c;
      a.diameters.push_back(s.diameter_m);
      ++a.n;
    }
  }
  FusedProfile out;
  for (auto& [mm, a] : by_height) {
    FusedSection f;
    f.height_m = static_cast<double>(mm) / 1000.0;
    f.num_views = a.n;
    if (a.n > 0) {
      const Eigen::Matrix3d cov = a.info.inverse();
      f.centre_in_world = cov * a.weighted;
      f.diameter_m = MedianOfFinite(a.diameters);
      // The loosest direction of the centre, leaving out the axial one.
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(a.info);
      f.centre_se_m = 1.0 / std::sqrt(eig.eigenvalues()[1]);
    }
    out.sections.push_back(f);
  }
  return out;
}

}  // namespace forsense3d
