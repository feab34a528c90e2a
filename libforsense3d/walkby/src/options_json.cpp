// The measuring options as JSON (results.json's "parameters", the results database's), and the
// results files of a measurement with its options.
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "forsense3d/measure/log_products.hpp"
#include "forsense3d/results/results_io.hpp"
#include "forsense3d/walkby/measure_capture.hpp"

namespace forsense3d {

namespace {

using nlohmann::json;

json JNum(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

/// The frame pipeline's parameters, stage by stage (results.json's "parameters").
json FrameStagesJson(const FrameParams& f) {
  json j;
  j["upsample_to_rgb"] = f.upsample_to_rgb;
  j["upsample"] = {{"max_relative_step", f.upsample.max_relative_step},
                   {"min_valid_weight", f.upsample.min_valid_weight}};
  j["min_valid_fraction"] = f.min_valid_fraction;
  j["section_heights_m"] = f.section_heights_m;
  j["grabcut"] = {{"enabled", f.grabcut},
                  {"iterations", f.grabcut_params.iterations},
                  {"max_side_px", f.grabcut_params.max_side_px},
                  {"band_px", f.grabcut_params.band_px}};
  j["normals"] = {{"step_px", f.normals.step_px},
                  {"smooth_radius_px", f.normals.smooth_radius_px},
                  {"max_relative_spread", f.normals.max_relative_spread}};
  j["ground_plane"] = {{"distance_threshold_m", f.ground.distance_threshold_m},
                       {"max_iterations", f.ground.max_iterations},
                       {"max_points", f.ground.max_points},
                       {"max_refine_points", f.ground.max_refine_points},
                       {"min_inliers", f.ground.min_inliers},
                       {"max_tilt_deg", f.ground.max_tilt_deg}};
  const SegmentationParams& s = f.segmentation;
  j["segmentation"] = {{"eps_trunk", s.eps_trunk},
                       {"eps_ground", s.eps_ground},
                       {"seed_window_fraction", s.seed_window_fraction},
                       {"ground_grow_eps", s.ground_grow_eps},
                       {"depth_step_abs_m", s.depth_step_abs_m},
                       {"depth_step_rel", s.depth_step_rel},
                       {"min_height_m", s.min_height_m},
                       {"min_trunk_span_m", s.min_trunk_span_m},
                       {"min_trunk_like_fraction", s.min_trunk_like_fraction},
                       {"max_seed_attempts", s.max_seed_attempts},
                       {"min_region_pixels", s.min_region_pixels}};
  const OrientationParams& r = f.orientation;
  j["orientation"] = {{"stripes_bottom_m", r.stripes_bottom_m},
                      {"stripe_height_m", r.stripe_height_m},
                      {"num_stripes", r.num_stripes},
                      {"min_points_per_stripe", r.min_points_per_stripe},
                      {"breast_height_m", r.breast_height_m},
                      {"max_stripe_disagreement_deg", r.max_stripe_disagreement_deg},
                      {"max_lean_deg", r.max_lean_deg}};
  j["stem_profile"] = {{"enabled", f.stem_profile},
                       {"start_m", f.profile.start_m},
                       {"step_m", f.profile.step_m},
                       {"max_height_m", f.profile.max_height_m}};
  j["stem_form"] = {{"from_m", f.form.from_m},
                    {"to_m", f.form.to_m},
                    {"smoothing_half_window_m", f.form.smoothing_half_window_m},
                    {"end_tolerance_m", f.form.end_tolerance_m},
                    {"min_coverage", f.form.min_coverage}};
  j["stem_taper"] = {{"max_gap_m", f.taper.max_gap_m},
                     {"diameter_half_window_m", f.taper.diameter_half_window_m},
                     {"centre_half_window_m", f.taper.centre_half_window_m}};
  j["volume"] = {{"formula", ToString(f.volume.formula)}, {"section_m", f.volume.section_m}};
  return j;
}

/// The section's parameters: the chord model, the arc, the circle cross-check, the width.
json SectionJson(const SectionParams& c) {
  json j;
  j["section"] = {{"model", ToString(c.model)},
                  {"align_to_trunk", c.arc.align_to_trunk},
                  {"band_half_height_m", c.arc.band_half_height_m},
                  {"min_scanlines", c.arc.min_scanlines},
                  {"min_points", c.arc.min_points},
                  {"min_arc_coverage_deg", c.min_arc_coverage_deg},
                  {"fit_tolerance_abs_cm", 100.0 * c.fit_tolerance_abs_m},
                  {"fit_tolerance_rel", c.fit_tolerance_rel},
                  {"fit_tolerance_rel_silhouettes", c.fit_tolerance_rel_silhouettes},
                  {"fit_tolerance_sigmas", c.fit_tolerance_sigmas},
                  {"fit_tolerance_max_rel", c.fit_tolerance_max_rel},
                  {"min_width_px", c.min_width_px},
                  {"min_circle_check_width_px", c.min_circle_check_width_px},
                  {"max_outlier_fraction", c.max_outlier_fraction},
                  {"width", ToString(c.width)},
                  {"edge_window_pitches", c.arc.edge_window_pitches},
                  {"edge_window_max_half_height_m", c.arc.edge_window_max_half_height_m},
                  {"max_circle_points", c.max_circle_points},
                  {"circle_loss_scale_m", c.circle.loss_scale_m},
                  {"circle_max_iterations", c.circle.max_iterations}};
  return j["section"];
}

/// The walk-by's parameters: tracking, the survey, the estimated poses, the geo-reference.
json AllTreesJson(const MeasureOptions& o) {
  json j;
  j["all_trees"] = {{"enabled", o.all_trees},
                    {"track_radius_m", o.track_radius_m},
                    {"min_tree_frames", o.min_tree_frames},
                    {"max_trees_per_frame", o.max_trees_per_frame},
                    {"row_width_m", o.survey.row_width_m},
                    {"gap_factor", o.survey.gap_factor},
                    {"area_ha", JNum(o.survey.area_ha)},
                    {"tags", !o.tags_text.empty()},
                    {"estimate_poses", o.estimate_poses},
                    {"stem_correction_gain", o.stem_correction_gain}};
  if (o.all_trees && o.estimate_poses) {
    const OdometryParams& p = o.odometry;
    j["all_trees"]["odometry"] = {{"downsample", p.downsample},
                                  {"min_depth_m", p.min_depth_m},
                                  {"max_depth_m", p.max_depth_m},
                                  {"max_depth_diff_m", p.max_depth_diff_m},
                                  {"points_fraction", p.points_fraction},
                                  {"icp_iterations", p.icp_iterations},
                                  {"max_step_translation_m", p.max_step_translation_m},
                                  {"max_step_rotation_deg", p.max_step_rotation_deg},
                                  {"keyframe_distance_m", p.keyframe_distance_m},
                                  {"keyframe_turn_deg", p.keyframe_turn_deg},
                                  {"gravity_gain", p.gravity_gain}};
  }
  if (!o.gps_track.empty()) j["all_trees"]["gps_fixes"] = o.gps_track.size();
  if (o.geo)
    j["all_trees"]["geo"] = {{"origin_latitude_deg", o.geo->origin_latitude_deg},
                             {"origin_longitude_deg", o.geo->origin_longitude_deg},
                             {"heading_deg", o.geo->heading_deg}};
  return j["all_trees"];
}

}  // namespace

std::string OptionsToJson(const MeasureOptions& o) {
  json j = FrameStagesJson(o.frame);
  j["methods"] = ToString(o.methods);
  j["aggregate"] = {{"rule", ToString(o.rule)},
                    {"rule_2d", ToString(o.rule_2d)},
                    {"rule_2d_straightness", ToString(o.rule_2d_straightness)},
                    {"iqr_k", o.iqr_k}};
  const Method2dParams& m2 = o.method_2d;
  j["method_2d"] = {{"crop_fraction", m2.crop_fraction},
                    {"depth_cutoff_fraction", m2.depth_cutoff_fraction},
                    {"breast_height_m", m2.breast_height_m},
                    {"heights_m", m2.heights_m},
                    {"centre_window_px", m2.centre_window_px},
                    {"min_run_px", m2.min_run_px},
                    {"max_gap_px", m2.max_gap_px},
                    {"reject_cut_runs", m2.reject_cut_runs},
                    {"min_straightness_rows", m2.min_straightness_rows}};
  j["bucking"] = json::parse(BuckingParamsToJson(o.bucking));
  j["bucking"]["fixed_log_length_m"] = o.fixed_log_length_m;
  j["section"] = SectionJson(o.frame.section);
  j["all_trees"] = AllTreesJson(o);
  return j.dump(2);
}

std::string ResultsJson(const std::string& capture_path,
                        const CaptureMeasurement& m,
                        const MeasureOptions& options) {
  return ResultsJsonText(capture_path, m, OptionsToJson(options));
}

void WriteMeasurement(const std::string& dir,
                      const std::string& capture_path,
                      const CaptureMeasurement& m,
                      const MeasureOptions& options) {
  WriteMeasurementFiles(dir, capture_path, m, OptionsToJson(options));
}

}  // namespace forsense3d
