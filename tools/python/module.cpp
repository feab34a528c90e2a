// forsense3d._core: the Python module's native part (pybind11). The package
// (tools/python/forsense3d/__init__.py) wraps it: rows as dataclasses and pandas DataFrames.
// Every call that reads or measures frames releases the GIL.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "forsense3d/core/version.hpp"
#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/recording.hpp"
#include "forsense3d/io/text.hpp"
#include "forsense3d/measure/chord.hpp"
#include "forsense3d/measure/log_products.hpp"
#include "forsense3d/measure/volume.hpp"
#include "forsense3d/results/results_io.hpp"
#include "forsense3d/synth/generate.hpp"
#include "forsense3d/synth/presets.hpp"
#include "forsense3d/synth/scene.hpp"
#include "forsense3d/synth/walkby.hpp"
#include "forsense3d/walkby/measure_capture.hpp"

namespace py = pybind11;

namespace forsense3d::python {
namespace {

py::dict IntrinsicsDict(const Intrinsics& k) {
  py::dict d;
  d["width_px"] = k.width_px;
  d["height_px"] = k.height_px;
  d["fx_px"] = k.fx_px;
  d["fy_px"] = k.fy_px;
  d["cx_px"] = k.cx_px;
  d["cy_px"] = k.cy_px;
  return d;
}

/// Recording options as the command line's flags give them (--format, --frames, --every,
/// --intrinsics, --keep-low-confidence, --colour-within).
RecordingOptions MakeRecordingOptions(const std::optional<std::string>& format,
                                      const std::optional<std::string>& frames,
                                      int every,
                                      const std::optional<std::vector<double>>& intrinsics,
                                      bool keep_low_confidence,
                                      double colour_within_ms) {
  RecordingOptions o;
  if (format) o.format = ParseRecordingFormat(*format);
  if (frames) ParseFrameRange(*frames, &o);
  o.every = every;
  if (intrinsics) {
    if (intrinsics->size() != 4)
      throw std::invalid_argument("intrinsics: expected (fx, fy, cx, cy)");
    o.depth_intrinsics = std::array<double, 4>{
        (*intrinsics)[0], (*intrinsics)[1], (*intrinsics)[2], (*intrinsics)[3]};
  }
  o.keep_low_confidence = keep_low_confidence;
  o.colour_within_s = 1e-3 * colour_within_ms;
  o.Check();
  return o;
}

/// A frame given as a numpy array: one capture of one frame, measured as `measure` measures a
/// capture folder.
class ArrayFrame final : public FrameSource {
 public:
  explicit ArrayFrame(DepthImage depth) : depth_(std::move(depth)) {}
  DepthImage ReadDepth(size_t) const override { return depth_; }

 private:
  DepthImage depth_;
};

DepthImage DepthFromArray(const py::array_t<float, py::array::c_style | py::array::forcecast>& a) {
  if (a.ndim() != 2) throw std::invalid_argument("depth: expected a 2-D array (rows, columns)");
  DepthImage d(static_cast<int>(a.shape(1)), static_cast<int>(a.shape(0)));
  std::memcpy(d.depth_m.data(), a.data(), d.depth_m.size() * sizeof(float));
  return d;
}

/// The command line's other measuring options, by their long names with '_' for '-':
/// model, heights, volume_formula, products, fixed_log_length, no_align, upsample, grabcut,
/// tags, area, gps, max_gap_2d_px, reject_cut_2d. Throws std::invalid_argument for another.
void ApplyExtraOptions(const py::dict& extra, MeasureOptions& o) {
  static const char* const kKnown =
      "model, heights, volume_formula, products, fixed_log_length, no_align, upsample, "
      "grabcut, tags, area, gps, max_gap_2d_px, reject_cut_2d";
  for (const auto& [key, value] : extra) {
    const std::string k = py::str(key);
    if (k == "model") {
      o.frame.section.model = ParseChordModel(value.cast<std::string>());
    } else if (k == "heights") {
      o.frame.protocol_heights_m = value.cast<std::vector<double>>();
      for (double h : o.frame.protocol_heights_m)
        if (!(h > 0.0 && h <= 30.0))
          throw std::invalid_argument("heights: a height in metres is 0 < H <= 30");
    } else if (k == "volume_formula") {
      o.frame.volume.formula = ParseVolumeFormula(value.cast<std::string>());
    } else if (k == "products") {
      o.bucking = ReadBuckingParams(value.cast<std::string>());
    } else if (k == "fixed_log_length") {
      o.fixed_log_length_m = value.cast<double>();
    } else if (k == "no_align") {
      o.frame.section.arc.align_to_trunk = !value.cast<bool>();
    } else if (k == "upsample") {
      o.frame.upsample_to_rgb = value.cast<bool>();
    } else if (k == "grabcut") {
      o.frame.grabcut = value.cast<bool>();
    } else if (k == "tags") {
      o.tags_text = ReadFileWhole(value.cast<std::string>());
      if (o.tags_text.empty()) o.tags_text = "\n";  // reported as empty
    } else if (k == "area") {
      o.survey.area_ha = value.cast<double>();
    } else if (k == "gps") {
      o.gps_track = ParseGpsTrack(ReadFileWhole(value.cast<std::string>()));
    } else if (k == "max_gap_2d_px") {
      o.method_2d.max_gap_px = value.cast<int>();
    } else if (k == "reject_cut_2d") {
      o.method_2d.reject_cut_runs = value.cast<bool>();
    } else {
      throw std::invalid_argument("no measuring option \"" + k + "\" (known: " + kKnown + ")");
    }
  }
  o.bucking.volume = o.frame.volume;  // as the command line: the plans use the same formula
}

MeasureOptions MakeMeasureOptions(const std::string& method,
                                  bool all_trees,
                                  int jobs,
                                  double dbh_height_m,
                                  int min_tree_frames,
                                  bool estimate_poses,
                                  const std::optional<std::vector<double>>& origin,
                                  const std::string& lut_cache_dir,
                                  const py::dict& extra) {
  MeasureOptions o;
  o.methods = ParseMethodSelection(method);
  o.all_trees = all_trees;
  o.threads = jobs;
  o.frame.section_heights_m[1] = dbh_height_m;
  o.method_2d.heights_m[1] = dbh_height_m;
  o.frame.section.lut_cache_dir = lut_cache_dir;
  o.min_tree_frames = min_tree_frames;
  o.estimate_poses = estimate_poses;
  if (origin) {
    if (origin->size() != 3)
      throw std::invalid_argument("origin: expected (latitude_deg, longitude_deg, heading_deg)");
    GeoReference g;
    g.origin_latitude_deg = (*origin)[0];
    g.origin_longitude_deg = (*origin)[1];
    g.heading_deg = (*origin)[2];
    g.Check();
    o.geo = g;
  }
  ApplyExtraOptions(extra, o);
  if (o.geo && !o.gps_track.empty()) throw std::invalid_argument("give origin or gps, not both");
  o.Check();
  return o;
}

/// The measurement's tables as the CSV files hold them (the package turns them into rows).
py::dict Tables(const CaptureMeasurement& m) {
  py::dict d;
  d["frames"] = FramesCsv(m.frames);
  d["trees"] = TreesCsv(m.trees);
  d["profiles"] = ProfilesCsv(m.profiles);
  d["logs"] = LogsCsv(m.logs);
  d["survey"] = m.survey ? py::object(py::str(SurveyCsv(*m.survey))) : py::object(py::none());
  d["warnings"] = m.warnings;
  return d;
}

/// MeasureCapture without the GIL, its tables with it.
py::dict MeasuredTables(const Capture& cap, const MeasureOptions& o) {
  CaptureMeasurement result;
  {
    py::gil_scoped_release release;
    result = MeasureCapture(cap, o);
  }
  return Tables(result);
}

void CheckIndex(const Capture& c, size_t i) {
  if (i >= c.frames.size())
    throw py::index_error("frame index " + std::to_string(i) + " out of range (" +
                          std::to_string(c.frames.size()) + " frames)");
}

void BindRecording(py::module_& m) {
  py::class_<Capture, std::shared_ptr<Capture>>(m, "Recording")
      .def_property_readonly("path", [](const Capture& c) { return c.root; })
      .def_property_readonly("format", [](const Capture& c) { return FormatDescription(c); })
      .def_property_readonly("sensor", [](const Capture& c) { return c.info.sensor; })
      .def_property_readonly("depth_intrinsics",
                             [](const Capture& c) { return IntrinsicsDict(c.info.depth); })
      .def_property_readonly("rgb_intrinsics",
                             [](const Capture& c) -> py::object {
                               if (!c.info.rgb) return py::none();
                               return IntrinsicsDict(*c.info.rgb);
                             })
      .def_property_readonly("frame_names",
                             [](const Capture& c) {
                               std::vector<std::string> n;
                               for (const FrameInfo& f : c.frames) n.push_back(f.name);
                               return n;
                             })
      .def_property_readonly("streams", [](const Capture& c) { return c.streams; })
      .def_property_readonly("warnings", [](const Capture& c) { return c.warnings; })
      .def("__len__", [](const Capture& c) { return c.frames.size(); })
      .def(
          "depth",
          [](const Capture& c, size_t i) {
            CheckIndex(c, i);
            DepthImage d;
            {
              py::gil_scoped_release release;
              d = ReadDepthFrame(c, i);
            }
            py::array_t<float> a({d.height_px, d.width_px});
            std::memcpy(a.mutable_data(), d.depth_m.data(), d.depth_m.size() * sizeof(float));
            return a;
          },
          py::arg("index"),
          "Frame `index`'s depth in metres, (rows, columns) float32; 0 where there is none")
      .def(
          "colour",
          [](const Capture& c, size_t i) {
            CheckIndex(c, i);
            RgbImage img;
            {
              py::gil_scoped_release release;
              img = ReadRgbFrame(c, i);
            }
            py::array_t<uint8_t> a({img.height_px, img.width_px, 3});
            std::memcpy(a.mutable_data(), img.rgb.data(), img.rgb.size());
            return a;
          },
          py::arg("index"),
          "Frame `index`'s colour image, (rows, columns, 3) uint8 R, G, B")
      .def(
          "gravity",
          [](const Capture& c, size_t i) -> py::object {
            CheckIndex(c, i);
            const std::optional<Eigen::Vector3d> g = c.Gravity(i);
            if (!g) return py::none();
            return py::cast(Eigen::Vector3d(*g));
          },
          py::arg("index"),
          "Frame `index`'s gravity (unit, pointing down) in the camera frame, or None")
      .def(
          "pose",
          [](const Capture& c, size_t i) -> py::object {
            CheckIndex(c, i);
            const auto& p = c.frames[i].world_from_camera;
            if (!p) return py::none();
            Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
            t.topLeftCorner<3, 3>() = p->rotation;
            t.topRightCorner<3, 1>() = p->position_m;
            return py::cast(t);
          },
          py::arg("index"),
          "Frame `index`'s camera pose (4x4 world from camera, metres), or None")
      .def(
          "timestamp",
          [](const Capture& c, size_t i) -> py::object {
            CheckIndex(c, i);
            if (!c.frames[i].timestamp_s) return py::none();
            return py::float_(*c.frames[i].timestamp_s);
          },
          py::arg("index"));
}

}  // namespace
}  // namespace forsense3d::python

namespace forsense3d::python {
namespace {

void BindOpen(py::module_& m) {
  m.def(
      "open_recording",
      [](const std::string& path,
         const std::optional<std::string>& format,
         const std::optional<std::string>& frames,
         int every,
         const std::optional<std::vector<double>>& intrinsics,
         bool keep_low_confidence,
         double colour_within_ms) {
        const RecordingOptions o = MakeRecordingOptions(
            format, frames, every, intrinsics, keep_low_confidence, colour_within_ms);
        py::gil_scoped_release release;
        return std::make_shared<Capture>(OpenRecording(path, o));
      },
      py::arg("path"),
      py::arg("format") = py::none(),
      py::arg("frames") = py::none(),
      py::arg("every") = 1,
      py::arg("intrinsics") = py::none(),
      py::arg("keep_low_confidence") = false,
      py::arg("colour_within_ms") = 20.0);
}

void BindMeasure(py::module_& m) {
  m.def(
      "measure_recording",
      [](const std::shared_ptr<Capture>& cap,
         const std::string& method,
         bool all_trees,
         int jobs,
         double dbh_height_m,
         int min_tree_frames,
         bool estimate_poses,
         const std::optional<std::vector<double>>& origin,
         const std::string& lut_cache_dir,
         const py::dict& extra) {
        const MeasureOptions o = MakeMeasureOptions(method,
                                                    all_trees,
                                                    jobs,
                                                    dbh_height_m,
                                                    min_tree_frames,
                                                    estimate_poses,
                                                    origin,
                                                    lut_cache_dir,
                                                    extra);
        return MeasuredTables(*cap, o);
      },
      py::arg("recording"),
      py::arg("method") = "3d",
      py::arg("all_trees") = false,
      py::arg("jobs") = 1,
      py::arg("dbh_height_m") = 1.4,
      py::arg("min_tree_frames") = 3,
      py::arg("estimate_poses") = true,
      py::arg("origin") = py::none(),
      py::arg("lut_cache_dir") = "",
      py::arg("extra") = py::dict());
  m.def(
      "measure_array",
      [](const py::array_t<float, py::array::c_style | py::array::forcecast>& depth,
         const std::vector<double>& intrinsics,
         const std::optional<std::vector<double>>& gravity,
         const std::string& method,
         double dbh_height_m,
         const std::string& lut_cache_dir,
         const py::dict& extra) {
        if (intrinsics.size() != 4)
          throw std::invalid_argument("intrinsics: expected (fx, fy, cx, cy)");
        auto cap = std::make_shared<Capture>();
        DepthImage d = DepthFromArray(depth);
        cap->info.depth = Intrinsics{
            d.width_px, d.height_px, intrinsics[0], intrinsics[1], intrinsics[2], intrinsics[3]};
        cap->info.depth.Check();
        if (gravity) {
          if (gravity->size() != 3) throw std::invalid_argument("gravity: expected (x, y, z)");
          cap->info.gravity_in_camera =
              Eigen::Vector3d((*gravity)[0], (*gravity)[1], (*gravity)[2]);
        }
        FrameInfo f;
        f.name = "000000";
        cap->frames.push_back(f);
        cap->source = std::make_shared<ArrayFrame>(std::move(d));
        const MeasureOptions o = MakeMeasureOptions(
            method, false, 1, dbh_height_m, 3, false, std::nullopt, lut_cache_dir, extra);
        return MeasuredTables(*cap, o);
      },
      py::arg("depth"),
      py::arg("intrinsics"),
      py::arg("gravity") = py::none(),
      py::arg("method") = "3d",
      py::arg("dbh_height_m") = 1.4,
      py::arg("lut_cache_dir") = "",
      py::arg("extra") = py::dict());
}

void BindSynth(py::module_& m) {
  m.def("presets", []() {
    std::vector<std::pair<std::string, std::string>> out;
    for (const synth::ScenePreset& p : synth::ScenePresets())
      out.emplace_back(p.name, p.description);
    return out;
  });
  m.def(
      "synthesize",
      [](const std::string& out,
         const std::optional<std::string>& preset,
         const std::optional<std::string>& scene_json,
         bool overwrite) {
        if (preset.has_value() == scene_json.has_value())
          throw std::invalid_argument("give one of preset or scene_json");
        const std::string json = preset ? synth::ScenePresetByName(*preset).json : *scene_json;
        const synth::Scene scene = synth::ParseSceneJson(json);
        py::gil_scoped_release release;
        synth::WriteSyntheticCapture(scene, json, out, overwrite);
      },
      py::arg("out"),
      py::arg("preset") = py::none(),
      py::arg("scene_json") = py::none(),
      py::arg("overwrite") = false);
  m.def(
      "synthesize_walkby",
      [](const std::string& out,
         int rows,
         int trees,
         const std::string& sensor,
         double fps,
         uint64_t seed,
         double forks,
         bool overwrite) {
        synth::WalkbyParams p;
        p.rows = rows;
        p.positions_per_row = trees;
        p.sensor = sensor;
        p.fps = fps;
        p.seed = seed;
        p.fork_fraction = forks;
        const synth::Scene scene = synth::WalkbyScene(p);
        py::gil_scoped_release release;
        synth::WriteSyntheticCapture(scene, "", out, overwrite);
      },
      py::arg("out"),
      py::arg("rows") = 1,
      py::arg("trees") = 10,
      py::arg("sensor") = "d455-848x480",
      py::arg("fps") = 30.0,
      py::arg("seed") = 2027,
      py::arg("forks") = 0.0,
      py::arg("overwrite") = false);
}

}  // namespace
}  // namespace forsense3d::python

PYBIND11_MODULE(_core, m) {
  using namespace forsense3d;
  using namespace forsense3d::python;
  m.doc() = "forsense3d's native core: recordings, measuring, the synthetic generator";
  m.attr("version") = VersionLine();
  static py::exception<CaptureError> capture_error(m, "CaptureError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const CaptureError& e) {
      capture_error(e.what());
    }
  });
  BindRecording(m);
  BindOpen(m);
  BindMeasure(m);
  BindSynth(m);
}
