#include "forsense3d/walkby/odometry.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "forsense3d/core/enum_names.hpp"
#include "forsense3d/core/module.hpp"
#include "forsense3d/core/robust_stats.hpp"
#include "pose_chain.hpp"

namespace forsense3d {

void OdometryParams::Check() const {
  auto bad = [](const char* f) { throw std::invalid_argument(std::string("OdometryParams.") + f); };
  if (downsample < 1) bad("downsample must be at least 1");
  if (!(min_depth_m > 0.0) || !(max_depth_m > min_depth_m))
    bad("min_depth_m/max_depth_m must satisfy 0 < min < max");
  if (!(max_depth_diff_m > 0.0)) bad("max_depth_diff_m must be positive");
  if (!(points_fraction > 0.0 && points_fraction <= 1.0)) bad("points_fraction must be in (0, 1]");
  if (!(max_step_translation_m > 0.0)) bad("max_step_translation_m must be positive");
  if (!(max_step_rotation_deg > 0.0)) bad("max_step_rotation_deg must be positive");
  if (!(gravity_gain >= 0.0 && gravity_gain <= 1.0)) bad("gravity_gain must be in [0, 1]");
  if (!(keyframe_distance_m > 0.0)) bad("keyframe_distance_m must be positive");
  if (!(keyframe_turn_deg > 0.0)) bad("keyframe_turn_deg must be positive");
  if (!(min_constraint >= 0.0 && min_constraint < 1.0)) bad("min_constraint must be in [0, 1)");
  if (chunk_frames < 2) bad("chunk_frames must be at least 2");
  if (icp_iterations.empty() || icp_iterations.size() > 6)
    bad("icp_iterations must name 1 to 6 pyramid levels");
  for (const int n : icp_iterations)
    if (n < 1 || n > 100) bad("icp_iterations must be 1 to 100 per level");
}

constexpr EnumName<OdometryStep> kOdometryStepNames[] = {
    {OdometryStep::kFirst, "first"},
    {OdometryStep::kIcp, "icp"},
    {OdometryStep::kKept, "kept"},
    {OdometryStep::kUnreadable, "unreadable"},
};

const char* ToString(OdometryStep step) { return NameOf(kOdometryStepNames, step); }

namespace {

constexpr double kPi = 3.14159265358979323846;
using detail::Compose;

}  // namespace

// The ICP lives in the module "odometry" (odometry_icp.cpp: OpenCV's rgbd library), loaded by
// the first call.
std::optional<CameraPoseInWorld> EstimateOdometryStep(const DepthImage& from,
                                                      const DepthImage& to,
                                                      const Intrinsics& depth_intrinsics,
                                                      const OdometryParams& params,
                                                      const CameraPoseInWorld& guess,
                                                      double* rms_m) {
  static const auto step = ModuleFunction<void(const DepthImage&,
                                               const DepthImage&,
                                               const Intrinsics&,
                                               const OdometryParams&,
                                               const CameraPoseInWorld&,
                                               double*,
                                               std::optional<CameraPoseInWorld>*)>(
      "odometry", "forsense3d_estimate_odometry_step");
  std::optional<CameraPoseInWorld> out;
  step(from, to, depth_intrinsics, params, guess, rms_m, &out);
  return out;
}

OdometryResult EstimateCameraPoses(const Capture& capture,
                                   const OdometryParams& params,
                                   int threads,
                                   const std::function<void(int, int)>& progress) {
  static const auto estimate =
      ModuleFunction<void(const Capture&,
                          const OdometryParams&,
                          int,
                          const std::function<void(int, int)>&,
                          OdometryResult*)>("odometry", "forsense3d_estimate_camera_poses");
  OdometryResult out;
  estimate(capture, params, threads, progress, &out);
  return out;
}

OdometryDrift MeasureOdometryDrift(const std::vector<std::optional<CameraPoseInWorld>>& estimated,
                                   const std::vector<std::optional<CameraPoseInWorld>>& truth,
                                   const Eigen::Vector3d& up_in_truth,
                                   double segment_m) {
  OdometryDrift d;
  d.segment_m = segment_m;
  const size_t n = std::min(estimated.size(), truth.size());
  std::optional<CameraPoseInWorld> align;  // truth_from_estimate
  const CameraPoseInWorld* last_truth = nullptr;
  for (size_t i = 0; i < n; ++i) {
    if (!estimated[i] || !truth[i]) continue;
    if (!align) {
      align = CameraPoseInWorld{};
      align->rotation = truth[i]->rotation * estimated[i]->rotation.transpose();
      align->position_m = truth[i]->position_m - align->rotation * estimated[i]->position_m;
    }
    if (last_truth) d.path_length_m += (truth[i]->position_m - last_truth->position_m).norm();
    last_truth = &*truth[i];
    const CameraPoseInWorld e = Compose(*align, *estimated[i]);
    d.end_error_m = (e.position_m - truth[i]->position_m).norm();
    d.max_error_m = std::max(d.max_error_m, d.end_error_m);
    // The heading: the optical axis turned into the horizontal plane.
    const Eigen::Vector3d up = up_in_truth.normalized();
    Eigen::Vector3d a = e.rotation.col(2), b = truth[i]->rotation.col(2);
    a -= up * up.dot(a);
    b -= up * up.dot(b);
    if (a.norm() > 1e-9 && b.norm() > 1e-9)
      d.end_heading_error_deg = std::atan2(a.cross(b).dot(up), a.dot(b)) * 180.0 / kPi;
  }
  // Relative errors over segment_m of path.
  std::vector<size_t> both;
  std::vector<double> along;  // the truth's path length up to each of `both`
  for (size_t i = 0; i < n; ++i) {
    if (!estimated[i] || !truth[i]) continue;
    along.push_back(both.empty()
                        ? 0.0
                        : along.back() +
                              (truth[i]->position_m - truth[both.back()]->position_m).norm());
    both.push_back(i);
  }
  std::vector<double> errors;
  size_t b = 0;
  for (size_t a = 0; a < both.size(); ++a) {
    while (b < both.size() && along[b] - along[a] < segment_m) ++b;
    if (b == both.size()) break;
    const CameraPoseInWorld& ea = *estimated[both[a]];
    const CameraPoseInWorld& ta = *truth[both[a]];
    const Eigen::Vector3d moved_est =
        ea.rotation.transpose() * (estimated[both[b]]->position_m - ea.position_m);
    const Eigen::Vector3d moved_true =
        ta.rotation.transpose() * (truth[both[b]]->position_m - ta.position_m);
    errors.push_back((moved_est - moved_true).norm() / (along[b] - along[a]));
  }
  d.num_segments = static_cast<int>(errors.size());
  if (!errors.empty()) d.segment_error_percent = 100.0 * UpperMedian(std::move(errors));
  return d;
}

}  // namespace forsense3d
