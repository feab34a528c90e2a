// forsense3d synth: write a synthetic capture from a preset or a scene file.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.hpp"
#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/point_cloud.hpp"
#include "forsense3d/synth/from_cloud.hpp"
#include "forsense3d/synth/generate.hpp"
#include "forsense3d/synth/presets.hpp"
#include "forsense3d/synth/scene.hpp"
#include "forsense3d/synth/suite.hpp"
#include "forsense3d/synth/walkby.hpp"

namespace forsense3d::tools {
namespace {

struct SynthOptions {
  std::string preset;
  std::string scene_file;
  std::string out;
  std::string print_scene;
  int64_t seed = -1;
  int frames = 0;
  bool overwrite = false;
  bool list = false;
  bool suite = false;
  int count = 60;
  double max_tilt_deg = 25.0;
  bool form_suite = false;
  std::string condition;
  double min_distance_m = 0.0, max_distance_m = 0.0;
  std::vector<std::string> sensors;
  // --from-cloud
  std::string cloud;
  std::vector<double> stem_base;
  std::string sensor = "d455-848x480";
  bool landscape = false;
  double distance_m = 2.0, height_m = 1.4, pitch_deg = 0.0, roll_deg = 0.0;
  std::vector<double> azimuths;
  int azimuth_count = 0;
  std::string reference;
  bool no_ground = false;
  double splat_max_radius_m = synth::SplatParams{}.max_radius_m;
  bool flat_splats = false;
  // --walkby
  bool walkby = false;
  int rows = 1, positions = 10;
  double fps = 30.0, max_ovality = 0.12, forks = 0.0;
  double min_spacing_m = 0.0, max_spacing_m = 0.0;  ///< 0: the walk-by's defaults
};

/// The walk-by scene of the options (synth/walkby.hpp).
synth::Scene WalkbyFromOptions(const SynthOptions& opt) {
  synth::WalkbyParams p;
  if (opt.seed >= 0) p.seed = static_cast<uint64_t>(opt.seed);
  p.name = "walkby-" + std::to_string(p.seed);
  if (!opt.sensors.empty()) p.sensor = opt.sensors.front();
  p.portrait = !opt.landscape;
  p.rows = opt.rows;
  p.positions_per_row = opt.positions;
  p.fps = opt.fps;
  p.max_ovality = opt.max_ovality;
  p.fork_fraction = opt.forks;
  if (opt.min_spacing_m > 0.0) p.min_spacing_m = opt.min_spacing_m;
  if (opt.max_spacing_m > 0.0) p.max_spacing_m = std::max(opt.max_spacing_m, p.min_spacing_m);
  if (opt.min_distance_m > 0.0) p.min_distance_m = opt.min_distance_m;
  if (opt.max_distance_m > 0.0) p.max_distance_m = std::max(opt.max_distance_m, p.min_distance_m);
  synth::Scene scene = synth::WalkbyScene(p);
  if (opt.frames > 0) scene.walk.num_frames = opt.frames;
  return scene;
}

int RunFromCloud(const SynthOptions& opt) {
  if (opt.out.empty()) {
    PrintError("synth: --out DIR is required");
    return 2;
  }
  if (!opt.stem_base.empty() && opt.stem_base.size() != 3) {
    PrintError(
        "synth: --stem-base takes X,Y,Z (where the stem meets the ground, in the cloud's "
        "coordinates)");
    return 2;
  }
  synth::CloudCaptureSpec spec;
  spec.cloud_path = opt.cloud;
  if (opt.stem_base.empty()) {
    try {
      spec.stem_base_m = synth::EstimateStemBase(ReadPointCloud(opt.cloud).points_m);
    } catch (const CaptureError& e) {
      PrintError(e.what());
      return 1;
    } catch (const std::invalid_argument& e) {
      PrintError(std::string("synth: cannot estimate the stem base (give --stem-base): ") +
                 e.what());
      return 2;
    }
    spec.stem_base_estimated = true;
    std::fprintf(stderr,
                 "stem base estimated at (%.3f, %.3f, %.3f): the stem 1.0-1.6 m up and the "
                 "lowest ground near it; give --stem-base X,Y,Z to set it\n",
                 spec.stem_base_m.x(),
                 spec.stem_base_m.y(),
                 spec.stem_base_m.z());
  } else {
    spec.stem_base_m = Eigen::Vector3d(opt.stem_base[0], opt.stem_base[1], opt.stem_base[2]);
  }
  spec.sensor = opt.sensor;
  spec.portrait = !opt.landscape;
  spec.distance_m = opt.distance_m;
  spec.height_m = opt.height_m;
  spec.pitch_deg = opt.pitch_deg;
  spec.roll_deg = opt.roll_deg;
  spec.reference_path = opt.reference;
  spec.add_ground = !opt.no_ground;
  spec.splat.max_radius_m = opt.splat_max_radius_m;
  spec.splat.curved = !opt.flat_splats;
  if (opt.seed >= 0) spec.seed = static_cast<uint64_t>(opt.seed);
  if (opt.azimuth_count > 0) {
    spec.azimuths_deg.clear();
    for (int i = 0; i < opt.azimuth_count; ++i)
      spec.azimuths_deg.push_back(360.0 * i / opt.azimuth_count);
  } else if (!opt.azimuths.empty()) {
    spec.azimuths_deg = opt.azimuths;
  }
  const auto start = std::chrono::steady_clock::now();
  try {
    synth::WriteCloudCapture(spec, opt.out, opt.overwrite, [](int done, int total) {
      if (total > 1) PrintProgress("rendering frame", done, total);
    });
  } catch (const CaptureError& e) {
    PrintError(e.what());
    return 1;
  } catch (const std::invalid_argument& e) {
    PrintError(std::string("synth: ") + e.what());
    return 2;
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("wrote %s: %zu frame(s) of %s from %s in %.1f s\n",
              opt.out.c_str(),
              spec.azimuths_deg.size(),
              spec.sensor.c_str(),
              spec.cloud_path.c_str(),
              s);
  return 0;
}

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// `--suite` and `--walkby` take neither --preset nor --scene, and every capture needs --out;
/// false, with the error said, otherwise.
bool CheckSceneChoice(const SynthOptions& opt, const char* kind) {
  if (!opt.preset.empty() || !opt.scene_file.empty()) {
    PrintError(std::string("synth: ") + kind + " takes neither --preset nor --scene");
    return false;
  }
  if (opt.out.empty()) {
    PrintError("synth: --out DIR is required");
    return false;
  }
  return true;
}

int RunSuite(const SynthOptions& opt) {
  if (!CheckSceneChoice(opt, "--suite")) return 2;
  synth::SuiteParams p;
  p.num_captures = opt.count;
  if (opt.frames > 0) p.frames_per_capture = opt.frames;
  if (opt.seed >= 0) p.seed = static_cast<uint64_t>(opt.seed);
  p.max_tilt_deg = opt.max_tilt_deg;
  p.form = opt.form_suite;
  p.condition = opt.condition;
  if (opt.min_distance_m > 0.0) p.min_distance_m = opt.min_distance_m;
  if (opt.max_distance_m > 0.0) p.max_distance_m = opt.max_distance_m;
  if (!opt.sensors.empty()) p.sensors = opt.sensors;
  try {
    p.Check();
  } catch (const std::invalid_argument& e) {
    PrintError(std::string("synth: ") + e.what());
    return 2;
  }
  const auto start = std::chrono::steady_clock::now();
  synth::WriteSuite(p, opt.out, opt.overwrite, [](int done, int total) {
    PrintProgress("writing capture", done, total);
  });
  std::printf("wrote %s: %d captures of %d frame(s), seed %llu, in %.1f s\n",
              opt.out.c_str(),
              p.num_captures,
              p.frames_per_capture,
              static_cast<unsigned long long>(p.seed),
              SecondsSince(start));
  return 0;
}

int RunWalkby(const SynthOptions& opt) {
  if (!CheckSceneChoice(opt, "--walkby")) return 2;
  synth::Scene scene;
  try {
    scene = WalkbyFromOptions(opt);
  } catch (const std::invalid_argument& e) {
    PrintError(std::string("synth: ") + e.what());
    return 2;
  }
  const auto start = std::chrono::steady_clock::now();
  synth::WriteSyntheticCapture(
      scene, synth::SceneToJson(scene), opt.out, opt.overwrite, [](int done, int total) {
        PrintProgress("rendering frame", done, total);
      });
  std::printf("wrote %s: walk-by \"%s\", %d frame(s), %zu tree(s), %zu gap(s) in %.1f s\n",
              opt.out.c_str(),
              scene.name.c_str(),
              scene.walk.num_frames,
              scene.stems.size(),
              scene.gaps.size(),
              SecondsSince(start));
  return 0;
}

/// The scene JSON of --preset or --scene, with --seed and --frames written into it (so that
/// scene.json records what was rendered); false, with the error said, when it cannot be read.
bool SceneText(const SynthOptions& opt, std::string* text) {
  if (!opt.preset.empty()) {
    *text = synth::ScenePresetByName(opt.preset).json;
  } else if (!ReadTextFile(opt.scene_file, opt.scene_file, text)) {
    return false;
  }
  if (opt.seed < 0 && opt.frames <= 0) return true;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(*text);
  } catch (const nlohmann::json::exception& e) {
    PrintError((opt.scene_file.empty() ? opt.preset : opt.scene_file) +
               ": not valid JSON: " + e.what());
    return false;
  }
  if (opt.seed >= 0) j["seed"] = opt.seed;
  if (opt.frames > 0) j["walk"]["num_frames"] = opt.frames;
  *text = j.dump(2);
  return true;
}

int RunScene(const SynthOptions& opt) {
  if (opt.preset.empty() == opt.scene_file.empty()) {
    PrintError("synth: give exactly one of --preset NAME, --scene FILE.json, --suite or --walkby");
    return 2;
  }
  if (opt.out.empty()) {
    PrintError("synth: --out DIR is required");
    return 2;
  }
  std::string text;
  if (!SceneText(opt, &text)) return 1;
  synth::Scene scene;
  try {
    scene = synth::ParseSceneJson(text);
  } catch (const std::invalid_argument& e) {
    PrintError((opt.scene_file.empty() ? "preset " + opt.preset : opt.scene_file) + ": " +
               e.what());
    return 1;
  }
  const auto start = std::chrono::steady_clock::now();
  synth::WriteSyntheticCapture(scene, text, opt.out, opt.overwrite, [](int done, int total) {
    if (total > 1) PrintProgress("rendering frame", done, total);
  });
  std::printf("wrote %s: scene \"%s\", seed %llu, %d frame(s), %zu tree(s) in %.1f s\n",
              opt.out.c_str(),
              scene.name.c_str(),
              static_cast<unsigned long long>(scene.seed),
              scene.walk.num_frames,
              scene.stems.size(),
              SecondsSince(start));
  return 0;
}

int RunSynth(const SynthOptions& opt) {
  if (opt.list) {
    for (const auto& p : synth::ScenePresets())
      std::printf("%-20s %s\n", p.name.c_str(), p.description.c_str());
    return 0;
  }
  if (!opt.print_scene.empty()) {
    std::printf("%s\n", synth::ScenePresetByName(opt.print_scene).json.c_str());
    return 0;
  }
  if (!opt.cloud.empty()) return RunFromCloud(opt);
  if (opt.suite) return RunSuite(opt);
  if (opt.walkby) return RunWalkby(opt);
  return RunScene(opt);
}

/// A scene: a preset or a JSON file, where to write it, its seed and frames.
void AddSceneOptions(CLI::App* cmd, SynthOptions* opt) {
  cmd->add_option("--preset", opt->preset, "Named scene (see --list-presets)");
  cmd->add_option("--scene", opt->scene_file, "Scene JSON file (docs/synthetic-scenes.md)");
  cmd->add_option("--out", opt->out, "Capture folder to write");
  cmd->add_option("--seed", opt->seed, "Override the scene's random seed")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--frames",
                  opt->frames,
                  "Override the number of frames (--suite: frames per capture, default 4)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--overwrite", opt->overwrite, "Replace DIR if it exists");
  cmd->add_flag("--suite",
                opt->suite,
                "Write a comparison suite: DIR/suite-NNN, one random tree and camera pose each "
                "(D455 848x480, iPhone, D455 1280x720 in turn; 1-5 m; tilts up to --max-tilt)");
}

/// --from-cloud: a real scan in a virtual camera.
void AddCloudOptions(CLI::App* cmd, SynthOptions* opt) {
  cmd->add_option("--from-cloud",
                  opt->cloud,
                  "Render a real point cloud (.las, .pcd, .ply, .xyz/.txt) into a virtual camera");
  cmd->add_option(
         "--stem-base",
         opt->stem_base,
         "--from-cloud: X,Y,Z where the stem meets the ground (default: estimated from the cloud)")
      ->delimiter(',')
      ->expected(3);
  cmd->add_option(
      "--sensor", opt->sensor, "--from-cloud: d455-848x480 (default), d455-1280x720, iphone-lidar");
  cmd->add_flag(
      "--landscape", opt->landscape, "--from-cloud, --walkby: hold the camera in landscape");
  cmd->add_option("--distance", opt->distance_m, "--from-cloud: camera to the stem, m (default 2)");
  cmd->add_option(
      "--height", opt->height_m, "--from-cloud: camera above the stem base, m (default 1.4)");
  cmd->add_option("--azimuths", opt->azimuths, "--from-cloud: azimuths in degrees, one frame each")
      ->delimiter(',');
  cmd->add_option("--azimuth-count",
                  opt->azimuth_count,
                  "--from-cloud: N frames at evenly spaced azimuths around the stem");
  cmd->add_option("--pitch", opt->pitch_deg, "--from-cloud: camera pitch, degrees (up positive)");
  cmd->add_option("--roll", opt->roll_deg, "--from-cloud: camera roll, degrees");
  cmd->add_option("--reference",
                  opt->reference,
                  "--from-cloud: QSM cylinder file (TreeQSM .txt or rTwig .csv) for truth.json");
  cmd->add_flag("--no-ground", opt->no_ground, "--from-cloud: do not add a ground plane");
  cmd->add_option(
         "--splat-max-radius",
         opt->splat_max_radius_m,
         "--from-cloud: largest splat radius in dense scans, m (default 0.04; synth/splat.hpp)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag(
      "--flat-splats", opt->flat_splats, "--from-cloud: flat discs instead of curved patches");
}

/// --suite: a comparison suite.
void AddSuiteOptions(CLI::App* cmd, SynthOptions* opt) {
  cmd->add_option("--count", opt->count, "--suite: number of captures (default 60)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--max-tilt",
                  opt->max_tilt_deg,
                  "--suite: largest camera tilt from level, degrees (default 25)")
      ->check(CLI::Range(0.0, 59.0));
  cmd->add_option("--condition",
                  opt->condition,
                  "--suite: a field condition applied to every scene: no-gravity, no-ground, "
                  "base, close, thin, sparse, tof-3.5m (docs/accuracy.md, field conditions)");
  cmd->add_flag("--form",
                opt->form_suite,
                "--suite: a stem-form suite (every stem bowed 2-6 cm across the view, along the "
                "line of sight or oblique in turn; flared feet; sloped, bumpy ground)");
  cmd->add_option("--min-distance",
                  opt->min_distance_m,
                  "--suite: nearest camera, m (default 1; --walkby: 1.5)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--max-distance",
                  opt->max_distance_m,
                  "--suite: farthest camera, m (default 5; --walkby: 4)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--sensors",
                  opt->sensors,
                  "--suite: sensors in turn (default d455-848x480 iphone-lidar d455-1280x720); "
                  "--walkby: the sensor (default d455-848x480)")
      ->delimiter(',');
}

/// --walkby: a synthetic walk-by survey.
void AddWalkbyOptions(CLI::App* cmd, SynthOptions* opt) {
  cmd->add_flag("--walkby",
                opt->walkby,
                "Write a walk-by survey: planted rows of out-of-round stems 2-4 m apart, bushes, "
                "the surveyor walking past 1.5-4 m away at 1.2 m/s (synth/walkby.hpp)");
  cmd->add_option("--rows", opt->rows, "--walkby: planted rows, 1 or 2 (default 1)")
      ->check(CLI::Range(1, 2));
  cmd->add_option("--trees", opt->positions, "--walkby: planting positions per row (default 10)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--min-spacing",
                  opt->min_spacing_m,
                  "--walkby: the closest a row's spacing is drawn, m (default 2)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--max-spacing",
                  opt->max_spacing_m,
                  "--walkby: the widest a row's spacing is drawn, m (default 4)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--fps", opt->fps, "--walkby: frames per second (default 30)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--max-ovality",
                  opt->max_ovality,
                  "--walkby: largest (Dmax - Dmin) / Dmean (default 0.12)")
      ->check(CLI::Range(0.0, 0.3));
  cmd->add_option("--forks",
                  opt->forks,
                  "--walkby: share of planting positions holding a tree forked below breast "
                  "height, 0-0.5 (default 0)")
      ->check(CLI::Range(0.0, 0.5));
}

}  // namespace

void AddSynthCommand(CLI::App& app) {
  auto opt = std::make_shared<SynthOptions>();
  CLI::App* cmd = app.add_subcommand("synth", "Write a synthetic capture with ground truth");
  AddSceneOptions(cmd, opt.get());
  AddCloudOptions(cmd, opt.get());
  AddSuiteOptions(cmd, opt.get());
  AddWalkbyOptions(cmd, opt.get());
  cmd->add_flag("--list-presets", opt->list, "List the presets and exit");
  cmd->add_option("--print-scene", opt->print_scene, "Print a preset's scene JSON and exit");
  OnRun(cmd, [opt]() { return RunSynth(*opt); });
}

}  // namespace forsense3d::tools
