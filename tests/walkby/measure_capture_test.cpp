#include "forsense3d/walkby/measure_capture.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <new>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <stdexcept>

#include "../test_util.hpp"
#include "forsense3d/eval/survey_score.hpp"
#include "forsense3d/io/capture_folder.hpp"
#include "forsense3d/io/recording.hpp"
#include "forsense3d/io/ros1_bag.hpp"
#include "forsense3d/io/scanner3d_writer.hpp"
#include "forsense3d/io/truth.hpp"
#include "forsense3d/results/results_io.hpp"
#include "forsense3d/synth/generate.hpp"
#include "forsense3d/synth/presets.hpp"
#include "forsense3d/synth/walkby.hpp"
#include "forsense3d/walkby/survey.hpp"

namespace forsense3d {
namespace {

using testing::Slurp;

TEST(MeasureCapture, MeasuresTheBundledExampleAndSkipsACorruptFrame) {
  testing::TempDir tmp;
  const std::string dir = tmp / "cap";
  synth::Scene scene = synth::ParseSceneJson(synth::ScenePresetByName("d455-single").json);
  scene.walk.num_frames = 4;
  synth::WriteSyntheticCapture(scene, "", dir, false);
  std::ofstream(dir + "/depth/000002.png") << "not a png";  // a corrupt frame
  const Capture cap = OpenCapture(dir);
  int calls = 0;
  const CaptureMeasurement m = MeasureCapture(cap, {}, [&](int, int) { ++calls; });
  EXPECT_EQ(calls, 4);
  ASSERT_EQ(m.frames.size(), 4u);
  EXPECT_EQ(m.num_unreadable, 1);
  EXPECT_EQ(m.frames[2].status, MeasureStatus::kUnreadableFrame);
  EXPECT_NE(m.frames[2].detail.find("000002.png"), std::string::npos);
  ASSERT_EQ(m.trees.size(), 1u);
  const TreeRow& t = m.trees[0];
  EXPECT_EQ(t.n_frames, 3);
  EXPECT_EQ(t.n_frames_ok, 3);
  EXPECT_EQ(t.quality, TreeQuality::kGood);
  const CaptureTruth truth = ReadTruth(cap.truth_path);
  EXPECT_NEAR(t.Get(Quantity::kDbh).value, truth.trees[0].dbh_cm, 1.5);
  EXPECT_NEAR(t.Get(Quantity::kD270).value, truth.trees[0].d270_cm, 1.5);

  WriteMeasurement(tmp / "out", dir, m, {});
  const std::string frames = Slurp(tmp / "out/frames.csv");
  EXPECT_EQ(frames.rfind("frame,tree_id,method,status,d030_cm,dbh_cm,d270_cm,straightness,"
                         "dbh_circle_fit_cm,circle_rms_cm,arc_coverage_deg,distance_m,lean_deg",
                         0),
            0u);
  EXPECT_NE(frames.find("000002,1,3d,unreadable_frame,,,"), std::string::npos);
  const std::string trees = Slurp(tmp / "out/trees.csv");
  EXPECT_EQ(trees.rfind("tree_id,method,n_frames,n_frames_ok,d030_cm,dbh_cm,d270_cm,"
                        "straightness_2d,straightness_3d,lean_deg,quality,diameter_rule,"
                        "straightness_rule",
                        0),
            0u);
  const nlohmann::json j = nlohmann::json::parse(Slurp(tmp / "out/results.json"));
  EXPECT_EQ(j["frames"].size(), 4u);
  EXPECT_EQ(j["parameters"]["section"]["model"], "ray");
  EXPECT_NEAR(j["trees"][0]["dbh_cm"]["value"].get<double>(), t.Get(Quantity::kDbh).value, 1e-9);
  EXPECT_EQ(j["software"]["name"], "forsense3d");
  EXPECT_FALSE(j["software"]["commit"].get<std::string>().empty());
}

TEST(MeasureCapture, ProfilesVolumesAndBuckingPlansPerFrameAndPerTree) {
  testing::TempDir tmp;
  synth::Scene scene = synth::ParseSceneJson(synth::ScenePresetByName("d455-single").json);
  scene.walk.num_frames = 3;
  synth::WriteSyntheticCapture(scene, "", tmp / "cap", false);
  const CaptureMeasurement m = MeasureCapture(OpenCapture(tmp / "cap"));
  ASSERT_EQ(m.trees.size(), 1u);
  ASSERT_EQ(m.trees[0].n_frames_ok, 3);
  int frame_rows = 0, fused_ok = 0;
  for (const ProfileRow& r : m.profiles) {
    if (!r.frame.empty()) {
      ++frame_rows;
      if (r.status != MeasureStatus::kOk) EXPECT_TRUE(std::isnan(r.diameter_cm));
      continue;
    }
    EXPECT_TRUE(std::isnan(r.centre_in_camera_m[0]));  // no one camera's frame
    if (r.status == MeasureStatus::kOk) {
      ++fused_ok;
      EXPECT_GE(r.n_frames, 1);
      EXPECT_GT(r.diameter_cm, 10.0);
      // The generator writes each frame's pose: the fused centre is in the scene's frame,
      // where this upright stem stands at the origin (within the 1 cm a single view direction
      // leaves along its line of sight on this elliptical, barked stem).
      if (r.height_m > 0.5 && r.height_m < 2.5) {
        EXPECT_LT(std::hypot(r.centre_in_world_m[0], r.centre_in_world_m[1]), 0.015) << r.height_m;
        EXPECT_NEAR(r.centre_in_world_m[2], r.height_m, 0.05);
        EXPECT_GT(r.centre_se_world_cm, 0.0);
      }
    }
  }
  EXPECT_GT(frame_rows, 3 * 30);
  EXPECT_GT(fused_ok, 30);
  for (const FrameRow& f : m.frames) {
    ASSERT_TRUE(f.ok());
    EXPECT_GT(f.profile_top_m, 2.7);
    EXPECT_GT(f.volume_m3, f.span_volume_m3 * 0.99);
    EXPECT_NEAR(f.harvestable_m3, f.span_volume_m3 * f.straightness, 1e-12);
    EXPECT_GE(f.bucking_value + 1e-12, f.fixed_logs_value);
    EXPECT_TRUE(std::isfinite(f.lean_azimuth_deg) || f.lean_deg < 0.01);
  }
  // Each frame's plan and the tree's plan, which is one of the frames'.
  int tree_logs = 0;
  for (const LogRow& l : m.logs) {
    EXPECT_GT(l.value, 0.0);
    EXPECT_LE(l.cut_m, 4.0);
    if (l.plan == LogPlan::kTree) ++tree_logs;
  }
  EXPECT_GE(tree_logs, 1);
  ASSERT_EQ(m.stem_models.size(), 1u);
  EXPECT_FALSE(m.stem_models[0].mesh.empty());
  EXPECT_FALSE(m.stem_models[0].in_survey_frame);  // one tree: the camera's frame
  testing::TempDir tmp2;
  WriteMeasurement(tmp2 / "out", tmp / "cap", m, {});
  EXPECT_EQ(Slurp(tmp2 / "out/stem_1.ply").rfind("ply\nformat ascii 1.0\n", 0), 0u);
  EXPECT_FALSE(std::filesystem::exists(tmp2 / "out/stand.ply"));
  EXPECT_TRUE(std::isfinite(m.trees[0].span_volume_m3.value));
  EXPECT_TRUE(std::isfinite(m.trees[0].max_sagitta_cm.value));
}

TEST(MeasureCapture, NonOkFramesNeverEnterTheTreeValue) {
  testing::TempDir tmp;
  synth::Scene scene = synth::ParseSceneJson(synth::ScenePresetByName("too-close").json);
  scene.walk.num_frames = 2;
  synth::WriteSyntheticCapture(scene, "", tmp / "cap", false);
  const CaptureMeasurement m = MeasureCapture(OpenCapture(tmp / "cap"));
  ASSERT_EQ(m.trees.size(), 1u);
  EXPECT_EQ(m.trees[0].n_frames_ok, 0);
  EXPECT_TRUE(std::isnan(m.trees[0].Get(Quantity::kDbh).value));
  EXPECT_EQ(m.trees[0].quality, TreeQuality::kNoOkFrames);
  EXPECT_EQ(m.frames[0].status, MeasureStatus::kTooClose);
}

TEST(MeasureCapture, BothMethodsSideBySideWithTheirOwnAggregation) {
  testing::TempDir tmp;
  synth::Scene scene = synth::ParseSceneJson(synth::ScenePresetByName("d455-single").json);
  scene.walk.num_frames = 5;
  scene.walk.jitter_deg = 1.0;
  synth::WriteSyntheticCapture(scene, "", tmp / "cap", false);
  MeasureOptions options;
  options.methods = MethodSelection::kAll;
  options.method_2d.max_gap_px = 8;
  options.method_2d.reject_cut_runs = true;
  const CaptureMeasurement m = MeasureCapture(OpenCapture(tmp / "cap"), options);
  ASSERT_EQ(m.frames.size(), 10u);  // one row per frame and method
  ASSERT_EQ(m.trees.size(), 2u);
  EXPECT_EQ(m.trees[0].method, Method::k3d);
  EXPECT_EQ(m.trees[1].method, Method::k2d);
  const TreeRow& t2 = m.trees[1];
  EXPECT_EQ(t2.diameter_rule, AggregateRule::kMean);
  EXPECT_EQ(t2.straightness_rule, AggregateRule::kMinimum);
  // The tree row is the IQR-filtered mean of the ok 2D frames and the minimum straightness.
  std::vector<double> dbh, straightness;
  for (const FrameRow& r : m.frames)
    if (r.method == Method::k2d && r.ok()) {
      dbh.push_back(r.Value(Quantity::kDbh));
      straightness.push_back(r.straightness);
    }
  ASSERT_GE(dbh.size(), 3u);
  const Aggregate mean = AggregateIqr(dbh, AggregateRule::kMean);
  EXPECT_DOUBLE_EQ(t2.Get(Quantity::kDbh).value, mean.value);
  EXPECT_EQ(t2.Get(Quantity::kDbh).num_used + t2.Get(Quantity::kDbh).num_dropped,
            static_cast<int>(dbh.size()));
  EXPECT_DOUBLE_EQ(t2.straightness.value,
                   AggregateIqr(straightness, AggregateRule::kMinimum).value);
  const CaptureTruth truth = ReadTruth(OpenCapture(tmp / "cap").truth_path);
  EXPECT_NEAR(t2.Get(Quantity::kDbh).value, truth.trees[0].dbh_cm, 2.0);
  EXPECT_GT(t2.straightness.value, 0.9);
  // The point-cloud frames give the 3D centre line's sagitta and sweep direction too.
  for (const FrameRow& r : m.frames)
    if (r.method == Method::k3d && r.ok() && std::isfinite(r.straightness)) {
      EXPECT_TRUE(std::isfinite(r.max_sagitta_cm));
      EXPECT_LT(r.max_sagitta_cm, 2.0);
      EXPECT_TRUE(r.sweep_direction.has_value());
    }
  // The point-cloud row's straightness is in 3D, from its stem profiles: this stem is straight.
  EXPECT_GT(m.trees[0].straightness.value, 0.95);
  EXPECT_EQ(m.trees[0].straightness_rule, AggregateRule::kMedian);

  WriteMeasurement(tmp / "out", tmp / "cap", m, options);
  const std::string trees = Slurp(tmp / "out/trees.csv");
  EXPECT_NE(trees.find("\n1,3d,5,"), std::string::npos) << trees;
  EXPECT_NE(trees.find("\n1,2d,5,"), std::string::npos) << trees;
  const nlohmann::json j = nlohmann::json::parse(Slurp(tmp / "out/results.json"));
  EXPECT_EQ(j["parameters"]["methods"], "all");
  EXPECT_EQ(j["parameters"]["method_2d"]["max_gap_px"], 8);
  EXPECT_EQ(j["parameters"]["aggregate"]["rule_2d"], "mean");
}

TEST(MeasureCapture, ParseMethodSelection) {
  EXPECT_EQ(ParseMethodSelection("2d"), MethodSelection::k2d);
  EXPECT_EQ(ParseMethodSelection("all"), MethodSelection::kAll);
  EXPECT_STREQ(ToString(MethodSelection::k3d), "3d");
  EXPECT_THROW(ParseMethodSelection("4d"), std::invalid_argument);
}

}  // namespace
}  // namespace forsense3d

namespace forsense3d {
namespace {

TEST(MeasureCapture, UsesColourImagesForGrabCutWhenAsked) {
  testing::TempDir tmp;
  synth::Scene scene = synth::ParseSceneJson(synth::ScenePresetByName("d455-landscape").json);
  scene.render_rgb = true;
  scene.walk.num_frames = 1;
  synth::WriteSyntheticCapture(scene, "", tmp / "cap", false);
  const Capture cap = OpenCapture(tmp / "cap");
  MeasureOptions options;
  options.frame.grabcut = true;
  const CaptureMeasurement m = MeasureCapture(cap, options);
  ASSERT_EQ(m.frames.size(), 1u);
  EXPECT_EQ(m.frames[0].status, MeasureStatus::kOk) << m.frames[0].detail;
  EXPECT_TRUE(m.frames[0].detail.empty()) << m.frames[0].detail;
  EXPECT_NE(OptionsToJson(options).find("\"grabcut\""), std::string::npos);
  // GrabCut ran on the colour image: it reshaped the trunk mask the frame was measured with.
  const CaptureMeasurement plain = MeasureCapture(cap);
  ASSERT_EQ(plain.frames.size(), 1u);
  EXPECT_GT(plain.frames[0].trunk_pixels, 0);
  EXPECT_NE(m.frames[0].trunk_pixels, plain.frames[0].trunk_pixels);
  // Without colour images the option changes nothing.
  synth::Scene grey = scene;
  grey.render_rgb = false;
  synth::WriteSyntheticCapture(grey, "", tmp / "grey", false);
  const Capture grey_cap = OpenCapture(tmp / "grey");
  EXPECT_EQ(MeasureCapture(grey_cap, options).frames[0].trunk_pixels,
            MeasureCapture(grey_cap).frames[0].trunk_pixels);
}

}  // namespace
}  // namespace forsense3d

namespace forsense3d {
namespace {

TEST(MeasureCapture, BothStemsOfATreeForkedBelowBreastHeightAreTreesFlaggedForked) {
  // The d455-walkby preset at 7.5 fps with its middle tree forked at 0.7 m into two stems of
  // 24 and 26 cm parting along the walk (synth::ForkedStems): four trees, the middle two
  // flagged forked, in one fork group, the fork's height within 0.3 m, and each stem's DBH
  // within 1.5 cm of its own.
  testing::TempDir tmp;
  synth::Scene scene = synth::ParseSceneJson(synth::ScenePresetByName("d455-walkby").json);
  scene.walk.num_frames /= 4;
  scene.walk.fps /= 4.0;
  const std::array<synth::StemSpec, 2> fork =
      synth::ForkedStems(scene.stems[1], 0.7, 0.0, {0.24, 0.26}, 1);
  scene.stems = {scene.stems[0], fork[1], fork[0], scene.stems[2]};  // fork[1] at smaller x
  for (size_t k = 0; k < scene.stems.size(); ++k) scene.stems[k].tree_id = static_cast<int>(k) + 1;
  synth::WriteSyntheticCapture(scene, "", tmp / "walk", false);
  const Capture cap = OpenCapture(tmp / "walk");
  MeasureOptions options;
  options.all_trees = true;
  const CaptureMeasurement m = MeasureCapture(cap, options);
  const CaptureTruth truth = ReadTruth(tmp / "walk/truth.json");
  ASSERT_EQ(m.trees.size(), 4u);
  for (size_t k = 0; k < 4; ++k) {
    const bool forked = k == 1 || k == 2;
    EXPECT_EQ(m.trees[k].forked, forked) << k;
    EXPECT_NEAR(m.trees[k].Get(Quantity::kDbh).value, truth.trees[k].dbh_cm, 1.5) << k;
    if (!forked) continue;
    EXPECT_EQ(truth.trees[k].fork_group, 1);
    EXPECT_NEAR(m.trees[k].fork_height_m, 0.7, 0.3) << k;
  }
  EXPECT_EQ(m.trees[1].fork_group, m.trees[2].fork_group);
  EXPECT_NE(m.trees[1].fork_group, 0);
  ASSERT_TRUE(m.survey);
  EXPECT_EQ(m.survey->forked_stems, 2);
  EXPECT_EQ(m.survey->forked_trees, 1);
  ASSERT_EQ(m.survey->planted_rows.size(), 1u);
  EXPECT_EQ(m.survey->planted_rows[0].forked_stems, 2);
  const SurveyScore score = ScoreSurvey(truth, m.trees);
  EXPECT_EQ(score.matched, 4);
  EXPECT_EQ(score.truth_forked, 2);
  EXPECT_EQ(score.forked_flagged, 2);
  EXPECT_EQ(score.false_forks, 0);
}

TEST(MeasureCapture, AllTreesOfAWalkByAreFoundOnceInWalkingOrder) {
  // The d455-walkby preset (three stems 5.5 m apart, the camera walked past 2.5 m away with its
  // poses in frames.csv), at 7.5 fps: three trees, numbered in the order they are passed,
  // each within 1.2 cm of its truth at breast height, and no other trees.
  testing::TempDir tmp;
  const std::string json = synth::ScenePresetByName("d455-walkby").json;
  synth::Scene scene = synth::ParseSceneJson(json);
  // The same walk at a quarter of the frame rate (fewer frames to render).
  scene.walk.num_frames /= 4;
  scene.walk.fps /= 4.0;
  const synth::CaptureSynthesizer synth(scene);
  synth::WriteSyntheticCapture(scene, json, tmp / "walk", false);
  const Capture cap = OpenCapture(tmp / "walk");
  ASSERT_TRUE(cap.frames[10].world_from_camera);
  MeasureOptions options;
  options.all_trees = true;
  const CaptureMeasurement m = MeasureCapture(cap, options);
  const std::vector<TreeTruth> truth = synth.TreeTruths();
  ASSERT_EQ(m.trees.size(), truth.size());
  // Walking order: the trees stand along the row in the order of their truth.
  for (size_t k = 0; k < truth.size(); ++k) {
    EXPECT_EQ(m.trees[k].tree_id, std::to_string(k + 1));
    EXPECT_GE(m.trees[k].n_frames_ok, 8) << k;
    EXPECT_NEAR(m.trees[k].Get(Quantity::kDbh).value, truth[k].dbh_cm, 1.2) << k;
  }
  for (const FrameRow& r : m.frames) EXPECT_NE(r.tree_id, "4");
  // Frames between the trees, with none in view, are recorded as such.
  int without = 0;
  for (const FrameRow& r : m.frames)
    if (r.tree_id.empty()) {
      ++without;
      EXPECT_NE(r.status, MeasureStatus::kOk);
    }
  int rows = without;
  for (const TreeRow& t : m.trees) rows += t.n_frames;
  EXPECT_EQ(rows, static_cast<int>(m.frames.size()));
  EXPECT_GE(static_cast<int>(m.frames.size()), static_cast<int>(cap.frames.size()));
  // Where each tree stands (the poses' world: the scene's frame), and its outline.
  for (size_t k = 0; k < truth.size(); ++k) {
    EXPECT_EQ(m.trees[k].position_frame, PositionFrame::kWorld);
    EXPECT_NEAR(m.trees[k].position_m[0], truth[k].dbh_centre_m[0], 0.10) << k;
    EXPECT_NEAR(m.trees[k].position_m[1], truth[k].dbh_centre_m[1], 0.10) << k;
    EXPECT_GT(m.trees[k].outline_azimuth_range_deg, 10.0) << k;
    EXPECT_NEAR(m.trees[k].outline_cm[1], truth[k].tape_cm[1], 1.2) << k;
  }
  ASSERT_TRUE(m.survey);
  ASSERT_EQ(m.survey->planted_rows.size(), 1u);
  EXPECT_EQ(m.survey->planted_rows[0].stems, 3);
  EXPECT_NEAR(m.survey->planted_rows[0].spacing_m, 5.5, 0.2);
  // The stem models stand where the trees are, upright (the scene's world has z up), and
  // together in stand.ply.
  ASSERT_EQ(m.stem_models.size(), truth.size());
  size_t vertices = 0;
  for (size_t k = 0; k < truth.size(); ++k) {
    const StemModelFile& f = m.stem_models[k];
    ASSERT_TRUE(f.in_survey_frame);
    ASSERT_FALSE(f.mesh.empty());
    vertices += f.mesh.vertices_m.size();
    Eigen::Vector3f lo = f.mesh.vertices_m[0], hi = lo, mean = Eigen::Vector3f::Zero();
    for (const Eigen::Vector3f& v : f.mesh.vertices_m) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
      mean += v / static_cast<float>(f.mesh.vertices_m.size());
    }
    EXPECT_NEAR(mean.x(), truth[k].dbh_centre_m[0], 0.15) << k;
    EXPECT_NEAR(mean.y(), truth[k].dbh_centre_m[1], 0.15) << k;
    EXPECT_GT(hi.z() - lo.z(), 2.0) << k;  // tall along +z, a stem's width across
    EXPECT_LT(hi.x() - lo.x(), 0.6) << k;
  }
  testing::TempDir out;
  WriteMeasurement(out / "m", tmp / "walk", m, {});
  const std::string stand = Slurp(out / "m/stand.ply");
  EXPECT_NE(stand.find("element vertex " + std::to_string(vertices) + "\n"), std::string::npos);
  EXPECT_NE(Slurp(out / "m/stem_2.ply").find("the survey's frame"), std::string::npos);

  // Two workers give the same rows (frame order is kept whatever the workers do).
  MeasureOptions two = options;
  two.threads = 2;
  const CaptureMeasurement m2 = MeasureCapture(cap, two);
  EXPECT_EQ(TreesCsv(m2.trees), TreesCsv(m.trees));
  EXPECT_EQ(ProfilesCsv(m2.profiles), ProfilesCsv(m.profiles));
  EXPECT_EQ(LogsCsv(m2.logs), LogsCsv(m.logs));
  ASSERT_EQ(m2.frames.size(), m.frames.size());
  for (size_t i = 0; i < m.frames.size(); ++i) {
    EXPECT_EQ(m2.frames[i].tree_id, m.frames[i].tree_id);
    EXPECT_EQ(m2.frames[i].frame, m.frames[i].frame);
    const double a = m2.frames[i].diameter_cm[1], b = m.frames[i].diameter_cm[1];
    EXPECT_TRUE((std::isnan(a) && std::isnan(b)) || a == b) << i;
  }

  // Streamed: each tree's rows are handed on once the walk has passed it (here after 10
  // frames unseen), in walking order; together they are the rows kept in memory otherwise.
  MeasureOptions streaming = options;
  streaming.finish_after_frames = 10;
  CaptureMeasurement streamed;
  std::vector<TreeId> handed;
  const CaptureMeasurement rest = MeasureCapture(cap, streaming, {}, [&](CaptureMeasurement& part) {
    for (const FrameRow& r : part.frames)
      if (!r.tree_id.empty() && (handed.empty() || handed.back() != r.tree_id))
        handed.push_back(r.tree_id);
    streamed.frames.insert(streamed.frames.end(), part.frames.begin(), part.frames.end());
    streamed.profiles.insert(streamed.profiles.end(), part.profiles.begin(), part.profiles.end());
  });
  EXPECT_EQ(TreesCsv(rest.trees), TreesCsv(m.trees));
  EXPECT_GE(handed.size(), 2u);  // the first trees went before the walk ended
  for (size_t k = 0; k < handed.size(); ++k) EXPECT_EQ(handed[k], std::to_string(k + 1));
  EXPECT_EQ(streamed.frames.size() + rest.frames.size(), m.frames.size());
  EXPECT_EQ(streamed.profiles.size() + rest.profiles.size(), m.profiles.size());

  // A stem must be placed in min_tree_frames frames to be a tree: asking for more frames
  // than any tree has leaves none, and every frame's rows say why.
  MeasureOptions strict = options;
  strict.min_tree_frames = 1000;
  const CaptureMeasurement none = MeasureCapture(cap, strict);
  EXPECT_TRUE(none.trees.empty());
  EXPECT_EQ(none.frames.size(), m.frames.size());
  int dropped = 0;
  for (const FrameRow& r : none.frames) {
    EXPECT_TRUE(r.tree_id.empty());
    dropped += r.detail.find("not counted as a tree") != std::string::npos;
  }
  EXPECT_EQ(dropped, rows - without);
}

/// Every other frame of a capture folder with everything lower than `clear_m` above the
/// ground z = -tan(slope) x left out (tall grass, or a camera held high): no ground in view.
class GroundHidden final : public FrameSource {
 public:
  GroundHidden(Capture capture, double slope_deg, double clear_m)
      : capture_(std::move(capture)),
        tan_slope_(std::tan(slope_deg * 3.14159265358979 / 180.0)),
        clear_m_(clear_m) {}
  DepthImage ReadDepth(size_t index) const override {
    DepthImage d = ReadDepthFrame(capture_, index);
    const CameraPoseInWorld& pose = *capture_.frames[index].world_from_camera;
    const Intrinsics& k = capture_.info.depth;
    if (index % 2 == 1)
      for (int v = 0; v < d.height_px; ++v)
        for (int u = 0; u < d.width_px; ++u) {
          const double z = d.at(u, v);
          const Eigen::Vector3d p((u - k.cx_px) * z / k.fx_px, (v - k.cy_px) * z / k.fy_px, z);
          const Eigen::Vector3d w = pose.rotation * p + pose.position_m;
          if (w.z() < -tan_slope_ * w.x() + clear_m_) d.at(u, v) = 0.0f;
        }
    return d;
  }

 private:
  const Capture capture_;
  const double tan_slope_, clear_m_;
};

TEST(MeasureCapture, ATreeSeenWithAndWithoutTheGroundIsOneTree) {
  // The d455-walkby preset at 7.5 fps on ground falling 8.5 degrees along the walk while the
  // camera stays level, 1.4 m above the first tree's base and 3 m above the last's; every
  // other frame sees nothing lower than 0.5 m above the ground, so it takes the section on the
  // optical axis for breast height: up to 1.6 m above the ground's breast height. Each stem is
  // still one tree, placed where its truth stands, its DBH from the frames that saw the
  // ground; the others count as seen, their rows saying why they were not used.
  testing::TempDir tmp;
  synth::Scene scene = synth::ParseSceneJson(synth::ScenePresetByName("d455-walkby").json);
  scene.walk.num_frames /= 4;
  scene.walk.fps /= 4.0;
  scene.ground.slope_deg = 8.5;
  scene.ground.slope_azimuth_deg = 180.0;  // uphill towards -x: the ground falls as we walk
  synth::WriteSyntheticCapture(scene, "", tmp / "walk", false);
  Capture cap = OpenCapture(tmp / "walk");
  cap.source = std::make_shared<GroundHidden>(cap, scene.ground.slope_deg, 0.5);
  MeasureOptions options;
  options.all_trees = true;
  const CaptureMeasurement m = MeasureCapture(cap, options);
  const CaptureTruth truth = ReadTruth(tmp / "walk/truth.json");
  int from_camera = 0, aside = 0;
  for (const FrameRow& r : m.frames) {
    from_camera += r.height_reference == HeightReference::kCamera && !r.tree_id.empty();
    aside += r.detail.find("not used for the tree") != std::string::npos;
  }
  EXPECT_GE(from_camera, 10);  // the case is there
  EXPECT_EQ(aside, from_camera);
  ASSERT_EQ(m.trees.size(), truth.trees.size());
  for (size_t k = 0; k < truth.trees.size(); ++k) {
    EXPECT_EQ(m.trees[k].height_reference, "ground") << k;
    EXPECT_GT(m.trees[k].n_frames, m.trees[k].n_frames_ok) << k;  // seen, not all used
    EXPECT_NEAR(m.trees[k].Get(Quantity::kDbh).value, truth.trees[k].dbh_cm, 1.5) << k;
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(m.trees[k].position_m[c], truth.trees[k].dbh_centre_m[c], 0.15) << k << c;
  }
  const SurveyScore score = ScoreSurvey(truth, m.trees);
  EXPECT_EQ(score.matched, static_cast<int>(truth.trees.size()));
}

TEST(MeasureCapture, A3dScannerAppWalkPlacesEveryTreeOnTheEarthByItsGps) {
  // An iPhone walk-by past one row of 5 planting positions at 7.5 fps, exported as the 3D
  // Scanner App writes "All Data", each frame with the GPS fix of its camera (the scene's x
  // east, y north of 47.5 N 8.7 E): with no --origin or --gps, every tree gets a latitude and
  // longitude within 0.3 m of where its truth stands.
  testing::TempDir tmp;
  synth::WalkbyParams p;
  p.sensor = "iphone-lidar";
  p.positions_per_row = 5;
  p.gap_fraction = 0.0;
  p.fps = 7.5;
  p.seed = 11;
  const synth::Scene scene = synth::WalkbyScene(p);
  synth::WriteSyntheticCapture(scene, "", tmp / "walk", false);
  Scanner3dWriteParams params;
  params.gps_origin_deg = std::array<double, 2>{47.5, 8.7};
  WriteScanner3dFolder(OpenCapture(tmp / "walk"), tmp / "scan", false, params);
  const Capture cap = OpenRecording(tmp / "scan");
  ASSERT_FALSE(cap.gps_track.empty());
  MeasureOptions options;
  options.all_trees = true;
  const CaptureMeasurement m = MeasureCapture(cap, options);
  ASSERT_TRUE(m.survey);
  EXPECT_TRUE(m.survey->geo_referenced);
  EXPECT_GE(m.survey->gps_fixes_used, 10);
  EXPECT_LT(m.survey->gps_rms_m, 0.01);
  const CaptureTruth truth = ReadTruth(tmp / "walk/truth.json");
  ASSERT_EQ(m.trees.size(), truth.trees.size());
  const double deg = M_PI / 180.0, r = 6371008.8;
  for (size_t k = 0; k < m.trees.size(); ++k) {
    const TreeRow& t = m.trees[k];
    ASSERT_TRUE(std::isfinite(t.latitude_deg) && std::isfinite(t.longitude_deg)) << k;
    const double north = (t.latitude_deg - 47.5) * deg * r;
    const double east = (t.longitude_deg - 8.7) * deg * r * std::cos(47.5 * deg);
    EXPECT_NEAR(east, truth.trees[k].dbh_centre_m[0], 0.3) << k;
    EXPECT_NEAR(north, truth.trees[k].dbh_centre_m[1], 0.3) << k;
  }
}

TEST(MeasureCapture, AWalkWithNoTreesRecordsEveryFrameAsSuch) {
  // Ground and a wall, no stem: every frame keeps a row saying why, no tree, no survey.
  testing::TempDir tmp;
  synth::Scene scene;
  scene.walls.push_back(synth::WallSpec{});
  scene.camera.position_m = Eigen::Vector3d(0.0, -2.0, 1.4);
  scene.camera.yaw_deg = 90.0;
  scene.walk.num_frames = 3;
  synth::WriteSyntheticCapture(scene, synth::SceneToJson(scene), tmp / "empty", false);
  MeasureOptions options;
  options.all_trees = true;
  const CaptureMeasurement m = MeasureCapture(OpenCapture(tmp / "empty"), options);
  EXPECT_TRUE(m.trees.empty());
  EXPECT_FALSE(m.survey);
  ASSERT_EQ(m.frames.size(), 3u);
  for (const FrameRow& r : m.frames) {
    EXPECT_TRUE(r.tree_id.empty());
    EXPECT_NE(r.status, MeasureStatus::kOk);
    EXPECT_FALSE(r.detail.empty());
  }
}

std::string RealData(const std::string& rel) {
  return std::string(FORSENSE3D_SOURCE_DIR) + "/../shared/data/real/" + rel;
}

// Real phone time-of-flight shots (../shared/data/real/holcomb-tof): no gravity recorded, no
// ground in range. The 16.1 cm trunk (tape) is measured from the section the optical axis
// meets, with gravity along its own axis.
TEST(MeasureCapture, RealTimeOfFlightShotsWithoutGravityOrGround) {
  if (!std::filesystem::exists(RealData("holcomb-tof")))
    GTEST_SKIP() << "the real shots are not at " << RealData("holcomb-tof");
  int measured = 0;
  for (const char* shot : {"holcomb-s2-c22", "holcomb-s2-c23", "holcomb-s2-c24"}) {
    SCOPED_TRACE(shot);
    const Capture cap = OpenCapture(RealData(std::string("holcomb-tof/") + shot));
    ASSERT_FALSE(cap.info.gravity_in_camera.has_value());
    const CaptureMeasurement m = MeasureCapture(cap, {});
    ASSERT_EQ(m.frames.size(), 1u);
    const FrameRow& f = m.frames[0];
    EXPECT_EQ(f.gravity, GravityOrigin::kStemAxis);
    EXPECT_EQ(f.height_reference, HeightReference::kCamera);
    EXPECT_TRUE(std::isnan(f.lean_deg));  // the axis is the vertical: no lean to measure
    if (!f.ok()) continue;
    ++measured;
    EXPECT_NEAR(
        f.diameter_cm[kBreastHeightSection], ReadTruth(cap.truth_path).trees[0].dbh_cm, 1.0);
    EXPECT_NEAR(f.distance_m, 1.2, 0.2);
    ASSERT_EQ(m.trees.size(), 1u);
    EXPECT_EQ(m.trees[0].height_reference, "camera");
  }
  EXPECT_GE(measured, 2);
}

// A real RealSense SDK recording of an office (../shared/data/real/realsense-sdk): no tree, so
// no diameter.
TEST(MeasureCapture, RealSdkRecordingWithoutATreeHasNoDiameter) {
  const std::string bag = RealData("realsense-sdk/single_depth_color_640x480.bag");
  if (!std::filesystem::exists(bag)) GTEST_SKIP() << "the real bag is not at " << bag;
  const Capture cap = OpenRecording(RealData("realsense-sdk/single_depth_color_640x480.bag"));
  const CaptureMeasurement m = MeasureCapture(cap, {});
  ASSERT_EQ(m.frames.size(), 2u);
  for (const FrameRow& f : m.frames) {
    EXPECT_EQ(f.status, MeasureStatus::kNoTrunk) << f.detail;
    for (double d : f.diameter_cm) EXPECT_TRUE(std::isnan(d));
  }
  ASSERT_EQ(m.trees.size(), 1u);
  EXPECT_EQ(m.trees[0].n_frames_ok, 0);
  EXPECT_TRUE(std::isnan(m.trees[0].Get(Quantity::kDbh).value));
}

// The real SDK bag cut at every 5% and 100 copies with bits flipped (seeded): each opens with
// the frames of its whole chunks or is refused with a message naming the file; no copy costs
// the process, and every frame listed is measured or is its own row's problem.
TEST(MeasureCapture, TheRealSdkBagCutOrBitFlippedCostsOnlyWhatIsDamaged) {
  const std::string real = RealData("realsense-sdk/single_depth_color_640x480.bag");
  if (!std::filesystem::exists(real)) GTEST_SKIP() << "the real bag is not at " << real;
  testing::TempDir tmp;
  std::ifstream in(real, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  const Ros1Bag whole = Ros1Bag::Open(real);
  // The end of each depth frame's chunk, and of the last chunk holding a message the capture
  // needs before any frame (the camera info, the depth units).
  std::vector<uint64_t> frame_chunk_end;
  uint64_t needed_end = 0;
  const Ros1BagIndex& ix = whole.index();
  for (const BagMessage& m : ix.messages) {
    const BagConnection* c = ix.Connection(m.connection);
    ASSERT_NE(c, nullptr);
    ASSERT_GE(m.chunk, 0);
    const BagChunk& ch = ix.chunks[static_cast<size_t>(m.chunk)];
    const uint64_t end = ch.data_offset + ch.data_size;
    if (c->topic.find("Depth_0/image/data") != std::string::npos)
      frame_chunk_end.push_back(end);
    else if (c->topic.find("Depth_0/info/camera_info") != std::string::npos ||
             c->topic.find("Depth Units") != std::string::npos)
      needed_end = std::max(needed_end, end);
  }
  ASSERT_EQ(frame_chunk_end.size(), 2u);
  // Opens, reads and measures `path`: the frames listed, or -1 when it is refused.
  auto measure = [&](const std::string& path) -> int {
    Capture cap;
    try {
      cap = OpenRecording(path);
    } catch (const CaptureError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      return -1;
    }
    MeasureOptions o;
    o.threads = 2;
    const CaptureMeasurement m = MeasureCapture(cap, o);
    EXPECT_EQ(m.frames.size(), cap.frames.size());
    for (const FrameRow& r : m.frames)
      EXPECT_FALSE(r.status == MeasureStatus::kError) << path << ": " << r.detail;
    return static_cast<int>(cap.frames.size());
  };
  for (int pct = 5; pct < 100; pct += 5) {
    const size_t cut = bytes.size() * static_cast<size_t>(pct) / 100;
    const std::string path = tmp / ("cut" + std::to_string(pct) + ".bag");
    std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(cut));
    int whole_frames = 0;
    for (uint64_t end : frame_chunk_end) whole_frames += end <= cut && needed_end <= cut;
    const int got = measure(path);
    if (whole_frames > 0)
      EXPECT_GE(got, whole_frames) << "cut at " << pct << "%";
    else
      EXPECT_LE(got, 2) << "cut at " << pct << "%";
  }
  // Bits flipped anywhere (even copies), or only in the payloads of the chunks after the first
  // (odd copies: the first holds the camera info, without which nothing can be measured).
  std::vector<std::pair<uint64_t, uint64_t>> later_payloads;
  for (size_t k = 1; k < ix.chunks.size(); ++k)
    later_payloads.emplace_back(ix.chunks[k].data_offset, ix.chunks[k].data_size);
  ASSERT_FALSE(later_payloads.empty());
  std::mt19937 rng(24);
  int refused_anywhere = 0;
  for (int copy = 0; copy < 100; ++copy) {
    std::string b = bytes;
    const int flips = 1 + static_cast<int>(rng() % 8);
    for (int k = 0; k < flips; ++k) {
      size_t at = rng() % b.size();
      if (copy % 2 == 1) {
        const auto& [first, size] = later_payloads[rng() % later_payloads.size()];
        at = static_cast<size_t>(first + rng() % size);
      }
      b[at] ^= static_cast<char>(1u << (rng() % 8));
    }
    const std::string path = tmp / ("flip" + std::to_string(copy) + ".bag");
    std::ofstream(path, std::ios::binary).write(b.data(), static_cast<std::streamsize>(b.size()));
    const int frames = measure(path);
    if (copy % 2 == 1)
      EXPECT_EQ(frames, 2) << "copy " << copy << ": the frames of a damaged chunk are its rows";
    else
      refused_anywhere += frames < 0;
  }
  // Most flips anywhere land in the first chunk (72% of the file, the camera info in it): those
  // copies are refused with the reason, the others measured.
  RecordProperty("refused_of_50_flipped_anywhere", refused_anywhere);
}

// A protocol's own heights (--heights), measured beside the three and written out.
TEST(MeasureCapture, MeasuresTheHeightsAProtocolNames) {
  testing::TempDir tmp;
  synth::Scene scene;
  synth::StemSpec st;
  st.dbh_m = 0.30;
  st.taper_cm_per_m = 0.0;
  scene.stems.push_back(st);
  scene.camera.portrait = true;
  scene.camera.distance_m = 2.0;
  scene.walk.num_frames = 3;
  scene.walk.jitter_deg = 0.5;
  synth::WriteSyntheticCapture(scene, "", tmp / "cap", false);
  MeasureOptions options;
  options.frame.protocol_heights_m = {1.0, 2.0};
  const CaptureMeasurement m = MeasureCapture(OpenCapture(tmp / "cap"), options);
  ASSERT_EQ(m.frames.size(), 3u);
  for (const FrameRow& f : m.frames) {
    ASSERT_EQ(f.protocol_heights_m, options.frame.protocol_heights_m);
    for (size_t k = 0; k < 2; ++k) {
      ASSERT_EQ(f.protocol_status[k], MeasureStatus::kOk);
      EXPECT_NEAR(f.protocol_diameter_cm[k], 30.0, 0.6);
    }
  }
  ASSERT_EQ(m.trees.size(), 1u);
  ASSERT_EQ(m.trees[0].protocol_diameter_cm.size(), 2u);
  EXPECT_NEAR(m.trees[0].protocol_diameter_cm[1].value, 30.0, 0.5);
  EXPECT_EQ(m.trees[0].protocol_diameter_cm[1].num_used, 3);
  WriteMeasurement(tmp / "out", tmp / "cap", m, options);
  const std::string frames = Slurp(tmp / "out/frames.csv");
  EXPECT_NE(frames.find(",d_1.00m_cm,d_1.00m_status,d_2.00m_cm,d_2.00m_status"), std::string::npos);
  EXPECT_NE(Slurp(tmp / "out/trees.csv").find("d_2.00m_cm,d_2.00m_n_used"), std::string::npos);
  std::string capture_path;
  const CaptureMeasurement back = ReadMeasurementResults(tmp / "out/results.json", &capture_path);
  ASSERT_EQ(back.frames.size(), 3u);
  EXPECT_EQ(back.frames[0].protocol_heights_m, options.frame.protocol_heights_m);
  EXPECT_NEAR(back.frames[0].protocol_diameter_cm[0], m.frames[0].protocol_diameter_cm[0], 1e-3);
  ASSERT_EQ(back.trees[0].protocol_diameter_cm.size(), 2u);
  EXPECT_NEAR(
      back.trees[0].protocol_diameter_cm[1].value, m.trees[0].protocol_diameter_cm[1].value, 1e-3);
}

/// The frames of `inner`, except that reading frame 1 throws a std::runtime_error, frame 2
/// std::bad_alloc and frame 3 an int.
class ThrowingSource : public FrameSource {
 public:
  explicit ThrowingSource(Capture inner) : inner_(std::move(inner)) {}
  DepthImage ReadDepth(size_t i) const override {
    if (i == 1) throw std::runtime_error("injected in frame 1");
    if (i == 2) throw std::bad_alloc();
    if (i == 3) throw 42;
    return ReadDepthFrame(inner_, i);
  }

 private:
  Capture inner_;
};

/// The d455-single preset's capture of `frames` frames, written to `dir` and opened.
Capture SingleStemCapture(const std::string& dir, int frames) {
  synth::Scene scene = synth::ParseSceneJson(synth::ScenePresetByName("d455-single").json);
  scene.walk.num_frames = frames;
  synth::WriteSyntheticCapture(scene, "", dir, false);
  return OpenCapture(dir);
}

TEST(MeasureCapture, AnyExceptionInAFrameIsThatFramesErrorRow) {
  testing::TempDir tmp;
  const Capture inner = SingleStemCapture(tmp / "cap", 5);
  Capture cap = inner;
  cap.source = std::make_shared<ThrowingSource>(inner);
  for (int threads : {1, 2}) {
    MeasureOptions o;
    o.methods = MethodSelection::kAll;
    o.threads = threads;
    const CaptureMeasurement m = MeasureCapture(cap, o);
    EXPECT_EQ(m.num_errors, 3);
    EXPECT_EQ(m.num_unreadable, 0);
    int errors = 0, ok = 0;
    for (const FrameRow& r : m.frames) {
      if (r.frame == "000001" || r.frame == "000002" || r.frame == "000003") {
        EXPECT_EQ(r.status, MeasureStatus::kError) << r.frame;
        ++errors;
      } else {
        ok += r.status == MeasureStatus::kOk;
      }
      if (r.frame == "000001") EXPECT_NE(r.detail.find("injected in frame 1"), std::string::npos);
      if (r.frame == "000003")
        EXPECT_NE(r.detail.find("unknown type"), std::string::npos) << r.detail;
    }
    EXPECT_EQ(errors, 6);  // both methods
    EXPECT_GE(ok, 2);      // the 3d rows of frames 0 and 4 at least
    ASSERT_FALSE(m.trees.empty());
    EXPECT_EQ(m.trees[0].n_frames, 2);
  }
  // The written rows say so.
  WriteMeasurement(tmp / "out", tmp / "cap", MeasureCapture(cap), {});
  EXPECT_NE(Slurp(tmp / "out/frames.csv").find("000002,1,3d,error,"), std::string::npos);
}

TEST(MeasureCapture, AThrowWhereTheRowsAreUsedReachesTheCallerAndStopsTheFrames) {
  testing::TempDir tmp;
  const Capture cap = SingleStemCapture(tmp / "cap", 8);
  for (int threads : {1, 2}) {
    MeasureOptions o;
    o.threads = threads;
    int last = 0;
    auto progress = [&](int done, int) {
      last = done;
      if (done == 3) throw std::runtime_error("injected where frame 3's rows are used");
    };
    try {
      MeasureCapture(cap, o, progress);
      ADD_FAILURE() << "no exception with " << threads << " threads";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "injected where frame 3's rows are used");
    }
    EXPECT_EQ(last, 3) << "the frames after the throw are not used";
  }
}

TEST(MeasureCapture, ABadOptionIsTheCallersErrorBeforeAnyFrame) {
  testing::TempDir tmp;
  const Capture cap = SingleStemCapture(tmp / "cap", 2);
  MeasureOptions o;
  o.threads = 0;
  EXPECT_THROW(MeasureCapture(cap, o), std::invalid_argument);
  o = {};
  o.frame.section.max_outlier_fraction = 0.0;
  int calls = 0;
  EXPECT_THROW(MeasureCapture(cap, o, [&](int, int) { ++calls; }), std::invalid_argument);
  EXPECT_EQ(calls, 0);
  o = {};
  o.track_radius_m = 0.0;
  EXPECT_THROW(MeasureCapture(cap, o), std::invalid_argument);
}

}  // namespace
}  // namespace forsense3d
