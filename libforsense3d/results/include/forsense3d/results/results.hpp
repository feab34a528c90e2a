// The results of measuring a capture: one row per frame, tree and method, and one per tree and
// method. Typed values inside (enums, NaN for "not measured"); results/results_io.hpp turns them
// into frames.csv, trees.csv and results.json and back; the quantities and methods they hold:
// results/quantity.hpp.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "forsense3d/core/camera.hpp"
#include "forsense3d/core/tree_id.hpp"
#include "forsense3d/io/capture.hpp"
#include "forsense3d/measure/aggregate.hpp"
#include "forsense3d/measure/gravity.hpp"
#include "forsense3d/measure/height_reference.hpp"
#include "forsense3d/measure/status.hpp"
#include "forsense3d/measure/stem_form.hpp"
#include "forsense3d/results/quantity.hpp"
#include "forsense3d/results/stem_model.hpp"

namespace forsense3d {

/// How many ok frames a tree's values rest on.
enum class TreeQuality {
  kGood,        ///< 3 or more
  kFewFrames,   ///< 1 or 2
  kNoOkFrames,  ///< none
};
const char* ToString(TreeQuality quality);  ///< "good", "few_frames", "no_ok_frames"
TreeQuality ParseTreeQuality(const std::string& text);
TreeQuality QualityOf(int num_ok_frames);

/// The frame a walk-by's tree positions are in.
enum class PositionFrame {
  kWorld,     ///< the recording's camera poses' world
  kOdometry,  ///< the poses estimated from the depth frames (walkby/odometry.hpp)
  kCamera,    ///< no poses: the camera frame
};
const char* ToString(PositionFrame frame);  ///< "world", "odometry", "camera"
/// Throws std::invalid_argument listing the choices.
PositionFrame ParsePositionFrame(const std::string& name);

/// One row of frames.csv: one frame, tree and method. Values are NaN unless measured (a
/// diameter: unless that height's status is ok).
struct FrameRow {
  std::string frame;
  TreeId tree_id = "1";
  Method method = Method::k3d;
  MeasureStatus status = MeasureStatus::kNotRun;  ///< kUnreadableFrame when it could not be read
  std::string detail;                             ///< why, when not ok
  std::array<double, kNumHeights> diameter_cm = {kNotMeasured, kNotMeasured, kNotMeasured};
  /// Each height's own status; none for a frame that was not read.
  std::array<std::optional<MeasureStatus>, kNumHeights> height_status;
  double straightness = kNotMeasured;                ///< 1 - MD/DMD over 0.3-2.7 m
  std::optional<MeasureStatus> straightness_status;  ///< none when the method does not measure it
  double max_sagitta_cm = kNotMeasured;  ///< MD: 3d, the centre line's largest 3D deviation;
                                         ///< 2d, the 2D centre line's, across the view
  double sweep_cm_per_m = kNotMeasured;  ///< 3d: MD over the 0.3-2.7 m span
  std::optional<SweepDirection> sweep_direction;  ///< 3d: where MD points, seen from the camera
  double dbh_circle_fit_cm = kNotMeasured, circle_rms_cm = kNotMeasured,
         arc_coverage_deg = kNotMeasured;
  double dbh_d_tilde_cm = kNotMeasured, dbh_p_tilde_cm = kNotMeasured, dbh_width_px = kNotMeasured;
  double distance_m = kNotMeasured;        ///< 3d: camera to the stem axis; 2d: depth at the centre
  double lean_deg = kNotMeasured;          ///< stem axis from the vertical (3d only)
  double lean_azimuth_deg = kNotMeasured;  ///< 3d: where it leans, seen from the camera (0
                                           ///< towards, 90 right, 180 away, 270 left)
  double sinuosity = kNotMeasured;         ///< 3d: centre line length over chord, 0.3-2.7 m
  double profile_top_m = kNotMeasured;     ///< 3d: the highest ok profile section
  /// 3d, every stem in view: where the stem's region parts from its fork sibling, or forks
  /// above (height above the ground, m: segmentation.hpp); NaN when it does not.
  double fork_height_m = kNotMeasured;
  double volume_m3 = kNotMeasured;         ///< 3d: gross volume over the taper the frame saw
  double span_volume_m3 = kNotMeasured;    ///< 3d: gross volume over 0.3-2.7 m
  double harvestable_m3 = kNotMeasured;    ///< 3d: span_volume_m3 x straightness (V_H, Eq. 3)
  double bucking_value = kNotMeasured;     ///< 3d: the optimal plan's value over the taper
  double fixed_logs_value = kNotMeasured;  ///< 3d: fixed-length logs from the base, likewise
  std::array<int, kNumHeights> section_rows_px = {-1, -1, -1};  ///< 2d: the upright rows taken
                                                                ///< as the three heights
  /// The protocol's heights (FrameParams::protocol_heights_m, `--heights`), each with its
  /// diameter (NaN unless its section is ok) and status (none: the method does not measure
  /// them, as the 2D method's three rows are fixed).
  std::vector<double> protocol_heights_m;
  std::vector<double> protocol_diameter_cm;
  std::vector<std::optional<MeasureStatus>> protocol_status;
  std::optional<GravityOrigin> gravity;  ///< where gravity came from (gravity_source); none:
                                         ///< not known (2d)
  /// What the heights count from: the ground plane, or (no ground in view; always for the 2D
  /// method, whose middle row is breast height) the section the optical axis meets; none for a
  /// frame that was not read.
  std::optional<HeightReference> height_reference;
  int trunk_pixels = 0, ground_pixels = 0;  ///< sizes of the trunk and ground masks
  std::array<int, 2> trunk_seed_px = {-1, -1}, ground_seed_px = {-1, -1};
  double time_ms = 0.0;

  bool ok() const { return status == MeasureStatus::kOk; }
  /// Height h's diameter is a measurement: the frame is ok, or only its breast height is out of
  /// view (a close-up of the foot, a span above 2 m) and h's own section is ok.
  bool HeightOk(size_t h) const {
    return ok() || (status == MeasureStatus::kHeightOutOfView && h < kNumHeights &&
                    height_status[h] == MeasureStatus::kOk);
  }
  /// The same for the protocol's height k.
  bool ProtocolHeightOk(size_t k) const {
    return k < protocol_status.size() && protocol_status[k] == MeasureStatus::kOk &&
           (ok() || status == MeasureStatus::kHeightOutOfView);
  }
  /// The value of `q` (a diameter or the sagitta in cm, the straightness, the lean in
  /// degrees); NaN when not measured.
  double Value(Quantity q) const;
};

/// One row of trees.csv: one tree and method.
struct TreeRow {
  TreeId tree_id = "1";
  Method method = Method::k3d;
  int n_frames = 0;     ///< frames that show the tree
  int n_frames_ok = 0;  ///< of those, with an ok breast-height result
  std::array<Aggregate, kNumHeights> diameter_cm;
  Aggregate straightness;  ///< value NaN when the method does not measure it
  Aggregate lean_deg;
  /// Form and volume (the diameter rule over the ok frames): the maximum sagitta for both
  /// methods, the rest for the point-cloud method only (NaN for the 2D method).
  Aggregate max_sagitta_cm, sweep_cm_per_m, sinuosity, span_volume_m3, harvestable_m3;
  AggregateRule diameter_rule = AggregateRule::kMedian;
  AggregateRule straightness_rule = AggregateRule::kMinimum;
  TreeQuality quality = TreeQuality::kNoOkFrames;
  /// Where the tree stands (measure --all-trees): the mean of its frames' breast-height
  /// centres, in `position_frame`; NaN and none otherwise.
  std::array<double, 3> position_m = {kNotMeasured, kNotMeasured, kNotMeasured};
  std::optional<PositionFrame> position_frame;
  /// What its ok frames' heights count from: "ground", "camera" (height_reference.hpp),
  /// "mixed" when they differ, "" without ok frames.
  std::string height_reference;
  /// The protocol's heights and each one's diameter over the frames (the diameter rule).
  std::vector<double> protocol_heights_m;
  std::vector<Aggregate> protocol_diameter_cm;
  /// The views fused into the section's outline (measure/section_outline.hpp) at 0.3 m, DBH and
  /// 2.7 m: the outline's perimeter / pi, what a tape reads; NaN where fewer than two posed
  /// views measured the height. `outline_azimuth_range_deg`: the directions the DBH views
  /// covered around the stem.
  std::array<double, kNumHeights> outline_cm = {kNotMeasured, kNotMeasured, kNotMeasured};
  double outline_azimuth_range_deg = kNotMeasured;
  /// Survey products (walkby/survey.hpp): the planted row it stands in (0: none), the
  /// user's tag for it, and its latitude and longitude (WGS 84) where the survey is
  /// geo-referenced.
  int planted_row = 0;
  std::string tag;
  double latitude_deg = kNotMeasured, longitude_deg = kNotMeasured;
  /// A forked tree (measure --all-trees): seen forked in 2 or more of its frames and a fifth
  /// of them. A tree forked below breast height is two stems, each a tree, that share a
  /// fork_group (a number, not consecutive; 0 when not forked); one forked higher is one tree
  /// with its own group. fork_height_m: the lower quartile of its frames' fork heights (a view
  /// along the parting sees the stems part higher); NaN when not forked.
  bool forked = false;
  int fork_group = 0;
  double fork_height_m = kNotMeasured;

  const Aggregate& Get(Quantity q) const;
  /// A point-cloud tree with a position (measure --all-trees).
  bool HasPosition() const;
};

/// One row of profiles.csv: a section of one frame's stem profile, or of a tree's profile
/// fused over its ok frames (frame empty).
struct ProfileRow {
  TreeId tree_id = "1";
  std::string frame;  ///< empty for the tree's fused profile
  Method method = Method::k3d;
  double height_m = 0.0;
  MeasureStatus status = MeasureStatus::kNotRun;
  double diameter_cm = kNotMeasured;
  /// The frame's section centre (metres); NaN in fused rows.
  std::array<double, 3> centre_in_camera_m = {kNotMeasured, kNotMeasured, kNotMeasured};
  std::array<double, 3> centre_in_stem_m = {kNotMeasured, kNotMeasured, kNotMeasured};
  double centre_se_across_cm = kNotMeasured;  ///< standard errors of the centre
  double centre_se_towards_cm = kNotMeasured;
  /// Fused rows, where every ok frame has a camera pose: the centre in the poses' world frame
  /// (FuseProfiles) and its standard error in its loosest direction.
  std::array<double, 3> centre_in_world_m = {kNotMeasured, kNotMeasured, kNotMeasured};
  double centre_se_world_cm = kNotMeasured;
  double diameter_se_cm = kNotMeasured;  ///< fused rows: the frames' spread / sqrt(n)
  int n_frames = 1;                      ///< fused rows: the ok frames at this height
};

/// Whose bucking plan a log belongs to.
enum class LogPlan {
  kFrame,  ///< that frame's optimal plan
  kTree,   ///< the tree's plan (its chosen frame's)
};
const char* ToString(LogPlan plan);  ///< "frame", "tree"
/// Throws std::invalid_argument listing the choices.
LogPlan ParseLogPlan(const std::string& name);

/// One row of logs.csv: one log of a bucking plan.
struct LogRow {
  TreeId tree_id = "1";
  std::string frame;  ///< the frame whose profile was bucked
  LogPlan plan = LogPlan::kFrame;
  int log = 0;  ///< 1 at the butt
  std::string product;
  double from_m = 0.0, to_m = 0.0, cut_m = 0.0, length_m = 0.0;
  double small_end_diameter_cm = kNotMeasured;  ///< under bark
  double volume_m3 = kNotMeasured;
  double sweep_cm_per_m = kNotMeasured;
  double straightness = kNotMeasured;
  double value = 0.0;
};

/// A tree's stem model (results/stem_model.hpp): the taper of the frame its plan comes from,
/// coloured by the plan's logs; in that frame's camera coordinates, or in a survey with poses
/// in the survey's frame (`in_survey_frame`: the poses' world turned so that its up is +z,
/// the stems standing where the survey places them).
struct StemModelFile {
  TreeId tree_id = "1";
  std::string frame;
  StemMesh mesh;
  bool in_survey_frame = false;
};

/// A planted row of a walk-by survey (walkby/survey.hpp).
struct PlantedRow {
  int number = 0;  ///< 1, 2, ... from the walking direction's right-hand side to its left
  int stems = 0;
  int stems_with_dbh = 0;
  int forked_stems = 0;             ///< stems flagged forked (TreeRow::forked)
  int forked_trees = 0;             ///< their fork groups: trees forked, whether one stem or two
  double basal_area_m2 = 0.0;       ///< sum of pi/4 DBH^2 over the row's trees
  double qmd_cm = kNotMeasured;     ///< the row's quadratic mean diameter
  double spacing_m = kNotMeasured;  ///< median between neighbours
  /// Where a missing tree should stand (the trees' position frame).
  std::vector<std::array<double, 3>> gaps_m;
};

/// A walk-by survey's trees as a plot (walkby/survey.hpp).
struct SurveyStats {
  int stems = 0;  ///< trees with a position
  int stems_with_dbh = 0;
  int forked_stems = 0, forked_trees = 0;  ///< as PlantedRow's, over the plot
  double area_ha = kNotMeasured;           ///< as the user gave it
  double stems_per_ha = kNotMeasured;
  double basal_area_m2 = 0.0;  ///< sum of pi/4 DBH^2
  double basal_area_m2_per_ha = kNotMeasured;
  double qmd_cm = kNotMeasured;  ///< quadratic mean diameter sqrt(mean DBH^2)
  std::vector<PlantedRow> planted_rows;
  std::optional<PositionFrame> position_frame;  ///< the trees' positions' frame
  bool geo_referenced = false;                  ///< the trees carry latitude and longitude
  /// Where a GPS track placed the survey (measure --gps): the fixes used and their residual.
  int gps_fixes_used = 0;
  double gps_rms_m = kNotMeasured;
  double origin_latitude_deg = kNotMeasured, origin_longitude_deg = kNotMeasured;
  double heading_deg = kNotMeasured;  ///< of the position frame's x axis, as given or fitted
};

/// Camera poses estimated from the depth frames (walkby/odometry.hpp) for a walk-by whose
/// recording has none: how many steps ICP measured, how many kept the last motion instead,
/// the path and the steps' residual.
struct OdometrySummary {
  int frames = 0;
  int icp_steps = 0;
  int kept_steps = 0;  ///< ICP failed: the previous motion was kept
  int unreadable = 0;  ///< frames without a pose
  double path_length_m = 0.0;
  double mean_icp_rms_m = 0.0;
  double max_stem_correction_m = 0.0;  ///< the largest shift the tracked stems made (drift seen)
  /// The estimated pose of each frame (EstimateCameraPoses; none where unreadable), before the
  /// stems' shifts: for scoring the estimate against recorded poses. Not written to files.
  std::vector<std::optional<CameraPoseInWorld>> world_from_camera;
};

struct CaptureMeasurement {
  std::vector<FrameRow> frames;
  std::vector<TreeRow> trees;
  std::vector<ProfileRow> profiles;        ///< every point-cloud frame's profile, then each tree's
  std::vector<LogRow> logs;                ///< every frame's optimal plan, then each tree's
  std::vector<StemModelFile> stem_models;  ///< one per tree with a plan
  int num_unreadable = 0;
  int num_errors = 0;                 ///< frames whose measuring failed unexpectedly (status error)
  std::optional<SurveyStats> survey;  ///< measure --all-trees with a placed tree
  std::optional<OdometrySummary> odometry;  ///< poses estimated from the depth frames
  std::vector<std::string> warnings;        ///< about the inputs (tags that do not fit the trees)
  std::string sensor;                       ///< the capture's free text (CaptureInfo::sensor)
  DeviceInfo device;                        ///< what the recording says of its device
};

}  // namespace forsense3d
