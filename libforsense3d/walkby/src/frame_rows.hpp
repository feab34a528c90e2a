// The rows of one frame and of one tree (private to the walk-by layer): a frame's point-cloud
// and 2D rows, its profile and log rows, the values a tree aggregates, and a tree's fused
// profile, plan and outline from its frames.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "forsense3d/measure/profile_fusion.hpp"
#include "forsense3d/measure/section_outline.hpp"
#include "forsense3d/walkby/measure_capture.hpp"

namespace forsense3d::detail {

/// The point-cloud method's row of one frame.
FrameRow RowOf3d(const std::string& name, const FrameMeasurement& m);

/// The 2D method's row of one frame.
FrameRow RowOf2d(const std::string& name, const Method2dResult& m, bool gravity_given);

/// Per-frame values of one method, gathered for its tree row.
struct MethodValues {
  explicit MethodValues(Method m) : method(m) {}
  Method method = Method::k3d;
  int frames = 0, ok = 0;
  std::array<std::vector<double>, kNumHeights> diameters;
  std::vector<double> lean, straightness, sagitta, sweep, sinuosity, span_volume, harvestable;
  std::string height_reference;  ///< of the ok frames; "mixed" when they differ
  std::vector<double> protocol_heights;
  std::vector<std::vector<double>> protocol;  ///< per protocol height

  /// A frame that saw the tree but gives it no value.
  void AddSeen() { ++frames; }
  void Add(const FrameRow& r) {
    ++frames;
    if (protocol_heights.empty() && !r.protocol_heights_m.empty()) {
      protocol_heights = r.protocol_heights_m;
      protocol.resize(protocol_heights.size());
    }
    for (size_t k = 0; k < protocol.size() && k < r.protocol_diameter_cm.size(); ++k)
      if (r.ProtocolHeightOk(k)) protocol[k].push_back(r.protocol_diameter_cm[k]);
    if (!r.ok()) {
      // A frame that is not ok never enters a tree's value, except a height it measured where
      // only its breast height was out of view.
      for (size_t h = 0; h < kNumHeights; ++h)
        if (r.HeightOk(h)) diameters[h].push_back(r.diameter_cm[h]);
      return;
    }
    ++ok;
    const std::string ref = r.height_reference ? ToString(*r.height_reference) : "";
    height_reference = ok == 1 || ref == height_reference ? ref : "mixed";
    for (size_t h = 0; h < kNumHeights; ++h) diameters[h].push_back(r.diameter_cm[h]);
    lean.push_back(r.lean_deg);
    straightness.push_back(r.straightness);
    sagitta.push_back(r.max_sagitta_cm);
    sweep.push_back(r.sweep_cm_per_m);
    sinuosity.push_back(r.sinuosity);
    span_volume.push_back(r.span_volume_m3);
    harvestable.push_back(r.harvestable_m3);
  }
  TreeRow Tree(AggregateRule diameter_rule, AggregateRule straightness_rule, double k) const {
    TreeRow t;
    t.method = method;
    t.n_frames = frames;
    t.n_frames_ok = ok;
    for (size_t h = 0; h < kNumHeights; ++h)
      t.diameter_cm[h] = AggregateIqr(diameters[h], diameter_rule, k);
    t.lean_deg = AggregateIqr(lean, diameter_rule, k);
    t.straightness = AggregateIqr(straightness, straightness_rule, k);
    t.max_sagitta_cm = AggregateIqr(sagitta, diameter_rule, k);
    if (method == Method::k3d) {
      t.sweep_cm_per_m = AggregateIqr(sweep, diameter_rule, k);
      t.sinuosity = AggregateIqr(sinuosity, diameter_rule, k);
      t.span_volume_m3 = AggregateIqr(span_volume, diameter_rule, k);
      t.harvestable_m3 = AggregateIqr(harvestable, diameter_rule, k);
    }
    t.diameter_rule = diameter_rule;
    t.straightness_rule = straightness_rule;
    t.quality = QualityOf(ok);
    t.height_reference = height_reference;
    t.protocol_heights_m = protocol_heights;
    for (const std::vector<double>& v : protocol)
      t.protocol_diameter_cm.push_back(AggregateIqr(v, diameter_rule, k));
    return t;
  }
};

/// The row of a frame that could not be read (kUnreadableFrame) or whose measuring failed
/// (kError).
FrameRow UnreadableRow(const std::string& name,
                       Method method,
                       const std::string& why,
                       MeasureStatus status = MeasureStatus::kUnreadableFrame);

/// The profile rows of one frame.
std::vector<ProfileRow> ProfileRows(const std::string& frame, const StemProfile& profile);

/// The log rows of a plan.
std::vector<LogRow> LogRows(const std::string& frame, LogPlan plan, const BuckingPlan& p);

/// One point-cloud frame's results: its row, its profile rows and its optimal plan.
struct Frame3d {
  FrameRow row;
  std::vector<ProfileRow> profile;
  BuckingPlan plan;
  StemProfile sections;  ///< for the fusion of views with poses
  StemTaper taper;       ///< for the stem model
  Eigen::Matrix3d stem_from_camera = Eigen::Matrix3d::Identity();
  std::optional<CameraPoseInWorld> world_from_camera;
  bool pose_from_odometry = false;  ///< FrameInfo::pose_from_odometry
  /// With a pose: each height's view for the fused section outline, and the stem axis.
  std::array<OutlineView, kNumHeights> outline_views;
  Eigen::Vector3d axis_in_world = Eigen::Vector3d::Zero();
  int fork_id = 0;  ///< TrunkSegmentation::fork_id: its fork sibling in the frame has the same
};

/// A posed view of the sections at 0.3 m, DBH and 2.7 m for the fused outline: each ok
/// section's arc points in the world frame (at most 96, evenly taken), its diameter and the
/// camera's position.
void AddOutlineViews(const FrameMeasurement& m, const CameraPoseInWorld& pose, Frame3d& out);

/// The tree's sections fused into their outlines (measure/section_outline.hpp) over its ok
/// posed frames.
void AddOutlines(const std::vector<Frame3d>& frames, TreeRow& tree);

/// Frame `i`'s colour image for GrabCut when asked for; `problem` says why there is none.
RgbImage ColourFor(const Capture& capture,
                   size_t i,
                   const MeasureOptions& options,
                   std::string* problem);

/// A point-cloud measurement of frame `i` as its rows, profile and plan.
Frame3d FromMeasurement(const Capture& capture,
                        size_t i,
                        const FrameMeasurement& m,
                        const std::string& colour_problem,
                        const MeasureOptions& options);

/// The point-cloud row of frame `i` (the stem in the middle of the view), its decoded depth
/// taken over.
Frame3d Measure3d(const Capture& capture,
                  size_t i,
                  DepthImage depth,
                  const MeasureOptions& options);

/// The tree's profile fused over its ok frames: at each height the median of the frames' ok
/// diameters, with their spread / sqrt(n) as its standard error.
std::vector<ProfileRow> FusedDiameters(const std::vector<const Frame3d*>& ok_frames);

/// Where every ok frame has a camera pose (two or more), the fused rows' centres in the world
/// frame (FuseProfiles: each view's centre weighed by its standard errors about its own line
/// of sight) and their standard error.
void AddFusedCentres(const std::vector<const Frame3d*>& ok_frames, std::vector<ProfileRow>& rows);

/// The tree's fused profile and its plan: that of the ok frame whose straightness is nearest
/// the tree's (the frame that sees the most stem when none has one), and its stem model: in a
/// survey (`up_in_world` given) whose frame has a pose, in the survey's frame (the poses'
/// world turned so that `up_in_world` is +z), else in the frame's camera coordinates.
void AddTreeProfileAndPlan(const std::vector<Frame3d>& frames,
                           const TreeRow& tree,
                           CaptureMeasurement& out,
                           const Eigen::Vector3d* up_in_world = nullptr);

/// The survey's frame from the poses' world: the rotation taking `up_in_world` to +z.
Eigen::Matrix3d SurveyFromWorld(const Eigen::Vector3d& up_in_world);

}  // namespace forsense3d::detail
