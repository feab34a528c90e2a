#include "forsense3d/io/truth.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/json_file.hpp"

using nlohmann::json;

namespace forsense3d {

const TreeTruth* CaptureTruth::FindTree(const TreeId& tree_id) const {
  for (const TreeTruth& t : trees)
    if (t.tree_id == tree_id) return &t;
  return nullptr;
}

namespace {

json NumberOrNull(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

double NumberOrNan(const json& obj, const char* key, const std::string& path) {
  if (!obj.contains(key) || obj.at(key).is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (!obj.at(key).is_number()) throw CaptureError(path, std::string(key) + " must be a number");
  return obj.at(key).get<double>();
}

}  // namespace

std::string TruthToJson(const CaptureTruth& truth) {
  json j;
  j["generator"] = truth.generator;
  json trees = json::array();
  for (const TreeTruth& t : truth.trees) {
    json jt = {{"tree_id", detail::TreeIdToJson(t.tree_id)},
               {"d030_cm", NumberOrNull(t.d030_cm)},
               {"dbh_cm", NumberOrNull(t.dbh_cm)},
               {"dbh_height_m", t.dbh_height_m},
               {"d270_cm", NumberOrNull(t.d270_cm)},
               {"straightness_3d", NumberOrNull(t.straightness_3d)},
               {"lean_deg", NumberOrNull(t.lean_deg)},
               {"base_m", {t.base_x_m, t.base_y_m, t.base_z_m}}};
    if (std::isfinite(t.max_sagitta_cm)) jt["max_sagitta_cm"] = t.max_sagitta_cm;
    const char* tape_keys[3] = {"tape_d030_cm", "tape_dbh_cm", "tape_d270_cm"};
    for (int k = 0; k < 3; ++k)
      if (std::isfinite(t.tape_cm[k])) jt[tape_keys[k]] = t.tape_cm[k];
    if (std::isfinite(t.dbh_centre_m[0]))
      jt["dbh_centre_m"] = {t.dbh_centre_m[0], t.dbh_centre_m[1], t.dbh_centre_m[2]};
    if (t.row > 0) jt["row"] = t.row;
    if (t.fork_group > 0) {
      jt["fork_group"] = t.fork_group;
      if (std::isfinite(t.fork_height_m)) jt["fork_height_m"] = t.fork_height_m;
    }
    trees.push_back(jt);
  }
  j["trees"] = trees;
  if (!truth.gaps.empty()) {
    json gaps = json::array();
    for (const GapTruth& g : truth.gaps)
      gaps.push_back({{"row", g.row}, {"position_m", {g.x_m, g.y_m}}});
    j["gaps"] = gaps;
  }
  json frames = json::array();
  for (const FrameTruth& f : truth.frames) {
    json ids = json::array();
    for (const TreeId& id : f.tree_ids) ids.push_back(detail::TreeIdToJson(id));
    json jf = {{"frame", f.frame}, {"tree_ids", ids}, {"stem_pixels", f.stem_pixels}};
    if (!f.distances_m.empty()) jf["distances_m"] = f.distances_m;
    auto numbers = [](const std::vector<double>& v) {
      json a = json::array();
      for (double x : v) a.push_back(NumberOrNull(x));
      return a;
    };
    if (!f.sweep_azimuth_deg.empty()) jf["sweep_azimuth_deg"] = numbers(f.sweep_azimuth_deg);
    if (!f.lean_azimuth_deg.empty()) jf["lean_azimuth_deg"] = numbers(f.lean_azimuth_deg);
    if (!f.stem_span_m.empty()) {
      json spans = json::array();
      for (const auto& sp : f.stem_span_m)
        spans.push_back({NumberOrNull(sp[0]), NumberOrNull(sp[1])});
      jf["stem_span_m"] = spans;
    }
    if (std::isfinite(f.camera_height_m)) jf["camera_height_m"] = f.camera_height_m;
    frames.push_back(jf);
  }
  j["frames"] = frames;
  return j.dump(1) + "\n";
}

namespace {

CaptureTruth TruthFromJson(const json& j, const std::string& path) {
  if (!j.is_object() || !j.contains("trees") || !j["trees"].is_array())
    throw CaptureError(path, "must hold an object with a \"trees\" array");
  CaptureTruth truth;
  if (j.contains("generator") && j["generator"].is_string()) truth.generator = j["generator"];
  for (const json& t : j["trees"]) {
    const std::string which = "tree " + std::to_string(truth.trees.size() + 1);
    if (!t.is_object() || !t.contains("tree_id") || !detail::TreeIdFromJson(t["tree_id"]))
      throw CaptureError(path, which + ": needs a tree_id (a number or a tag such as \"A-17\")");
    TreeTruth tt;
    tt.tree_id = *detail::TreeIdFromJson(t["tree_id"]);
    tt.d030_cm = NumberOrNan(t, "d030_cm", path);
    tt.dbh_cm = NumberOrNan(t, "dbh_cm", path);
    tt.dbh_height_m = t.contains("dbh_height_m") && t["dbh_height_m"].is_number()
                          ? t["dbh_height_m"].get<double>()
                          : 1.4;
    tt.d270_cm = NumberOrNan(t, "d270_cm", path);
    tt.straightness_3d = NumberOrNan(t, "straightness_3d", path);
    tt.lean_deg = NumberOrNan(t, "lean_deg", path);
    tt.max_sagitta_cm = NumberOrNan(t, "max_sagitta_cm", path);
    tt.tape_cm = {NumberOrNan(t, "tape_d030_cm", path),
                  NumberOrNan(t, "tape_dbh_cm", path),
                  NumberOrNan(t, "tape_d270_cm", path)};
    if (t.contains("base_m") && t["base_m"].is_array() && t["base_m"].size() == 3) {
      tt.base_x_m = t["base_m"][0].get<double>();
      tt.base_y_m = t["base_m"][1].get<double>();
      tt.base_z_m = t["base_m"][2].get<double>();
    }
    if (t.contains("dbh_centre_m") && t["dbh_centre_m"].is_array() && t["dbh_centre_m"].size() == 3)
      for (int k = 0; k < 3; ++k)
        if (t["dbh_centre_m"][k].is_number())
          tt.dbh_centre_m[k] = t["dbh_centre_m"][k].get<double>();
    if (t.contains("row") && t["row"].is_number_integer()) tt.row = t["row"].get<int>();
    if (t.contains("fork_group") && t["fork_group"].is_number_integer())
      tt.fork_group = t["fork_group"].get<int>();
    tt.fork_height_m = NumberOrNan(t, "fork_height_m", path);
    truth.trees.push_back(tt);
  }
  if (j.contains("gaps") && j["gaps"].is_array())
    for (const json& g : j["gaps"]) {
      if (!g.is_object() || !g.contains("position_m") || !g["position_m"].is_array() ||
          g["position_m"].size() != 2 || !g["position_m"][0].is_number() ||
          !g["position_m"][1].is_number())
        throw CaptureError(path, "gaps: each needs \"position_m\": [x, y]");
      GapTruth gt;
      if (g.contains("row") && g["row"].is_number_integer()) gt.row = g["row"].get<int>();
      gt.x_m = g["position_m"][0].get<double>();
      gt.y_m = g["position_m"][1].get<double>();
      truth.gaps.push_back(gt);
    }
  if (j.contains("frames") && j["frames"].is_array()) {
    for (const json& f : j["frames"]) {
      if (!f.is_object() || !f.contains("frame")) continue;
      FrameTruth ft;
      ft.frame = f["frame"].is_string() ? f["frame"].get<std::string>() : f["frame"].dump();
      if (f.contains("tree_ids") && f["tree_ids"].is_array())
        for (const json& id : f["tree_ids"])
          if (const std::optional<TreeId> tag = detail::TreeIdFromJson(id))
            ft.tree_ids.push_back(*tag);
      if (f.contains("stem_pixels") && f["stem_pixels"].is_array())
        for (const json& n : f["stem_pixels"])
          if (n.is_number_integer()) ft.stem_pixels.push_back(n.get<int>());
      // A per-tree array: kept only when it has one entry per tree id.
      auto per_tree = [&](const char* key, std::vector<double>* out) {
        if (!f.contains(key) || !f[key].is_array() || f[key].size() != ft.tree_ids.size()) return;
        for (const json& d : f[key])
          out->push_back(d.is_number() ? d.get<double>()
                                       : std::numeric_limits<double>::quiet_NaN());
      };
      per_tree("distances_m", &ft.distances_m);
      per_tree("sweep_azimuth_deg", &ft.sweep_azimuth_deg);
      per_tree("lean_azimuth_deg", &ft.lean_azimuth_deg);
      if (f.contains("stem_span_m") && f["stem_span_m"].is_array() &&
          f["stem_span_m"].size() == ft.tree_ids.size())
        for (const json& sp : f["stem_span_m"]) {
          std::array<double, 2> v = {std::numeric_limits<double>::quiet_NaN(),
                                     std::numeric_limits<double>::quiet_NaN()};
          for (size_t k = 0; k < 2 && sp.is_array() && k < sp.size(); ++k)
            if (sp[k].is_number()) v[k] = sp[k].get<double>();
          ft.stem_span_m.push_back(v);
        }
      ft.camera_height_m = f.contains("camera_height_m") && f["camera_height_m"].is_number()
                               ? f["camera_height_m"].get<double>()
                               : std::numeric_limits<double>::quiet_NaN();
      truth.frames.push_back(std::move(ft));
    }
  }
  return truth;
}

}  // namespace

CaptureTruth ReadTruth(const std::string& path) {
  const json j = detail::ReadJsonFile(path);
  try {
    return TruthFromJson(j, path);
  } catch (const json::exception& e) {
    throw CaptureError(path, std::string("a value of the wrong type: ") + e.what());
  }
}

}  // namespace forsense3d
