#include "forsense3d/measure/log_products.hpp"

#include <nlohmann/json.hpp>

#include "forsense3d/io/json_file.hpp"

namespace forsense3d {

std::string BuckingParamsToJson(const BuckingParams& p) {
  nlohmann::ordered_json j;
  j["kerf_m"] = p.kerf_m;
  j["trim_m"] = p.trim_m;
  j["grid_m"] = p.grid_m;
  j["volume_formula"] = ToString(p.volume.formula);
  j["volume_section_m"] = p.volume.section_m;
  j["products"] = nlohmann::ordered_json::array();
  for (const LogProduct& lp : p.products) {
    nlohmann::ordered_json q;
    q["name"] = lp.name;
    q["min_length_m"] = lp.min_length_m;
    q["max_length_m"] = lp.max_length_m;
    q["length_step_m"] = lp.length_step_m;
    q["min_small_end_diameter_cm"] = lp.min_small_end_diameter_cm;
    q["max_sweep_cm_per_m"] = lp.max_sweep_cm_per_m;
    q["value_per_m3"] = lp.value_per_m3;
    q["bark_deduction_cm"] = lp.bark_deduction_cm;
    q["straightness_weighted"] = lp.straightness_weighted;
    j["products"].push_back(q);
  }
  return j.dump(2) + "\n";
}

namespace {

template <typename T>
void Take(const nlohmann::json& j,
          const char* key,
          T& value,
          const std::string& path,
          const std::string& where) {
  if (!j.contains(key)) return;
  try {
    value = j.at(key).get<T>();
  } catch (const nlohmann::json::exception&) {
    throw CaptureError(path, where + "\"" + key + "\" has the wrong type");
  }
}

}  // namespace

BuckingParams ReadBuckingParams(const std::string& path) {
  const nlohmann::json j = detail::ReadJsonFile(path);
  if (!j.is_object()) throw CaptureError(path, "must hold a JSON object");
  BuckingParams p;
  Take(j, "kerf_m", p.kerf_m, path, "");
  Take(j, "trim_m", p.trim_m, path, "");
  Take(j, "grid_m", p.grid_m, path, "");
  Take(j, "volume_section_m", p.volume.section_m, path, "");
  if (j.contains("volume_formula")) {
    std::string f;
    Take(j, "volume_formula", f, path, "");
    p.volume.formula = ParseVolumeFormula(f);
  }
  if (j.contains("products")) {
    const nlohmann::json& ps = j.at("products");
    if (!ps.is_array() || ps.empty())
      throw CaptureError(path, "\"products\" must be a non-empty array");
    p.products.clear();
    for (size_t i = 0; i < ps.size(); ++i) {
      const std::string where = "products[" + std::to_string(i) + "]: ";
      if (!ps[i].is_object()) throw CaptureError(path, where + "must be an object");
      LogProduct lp;
      Take(ps[i], "name", lp.name, path, where);
      Take(ps[i], "min_length_m", lp.min_length_m, path, where);
      lp.max_length_m = lp.min_length_m;  // one length unless a maximum is given
      Take(ps[i], "max_length_m", lp.max_length_m, path, where);
      Take(ps[i], "length_step_m", lp.length_step_m, path, where);
      Take(ps[i], "min_small_end_diameter_cm", lp.min_small_end_diameter_cm, path, where);
      Take(ps[i], "max_sweep_cm_per_m", lp.max_sweep_cm_per_m, path, where);
      Take(ps[i], "value_per_m3", lp.value_per_m3, path, where);
      Take(ps[i], "bark_deduction_cm", lp.bark_deduction_cm, path, where);
      Take(ps[i], "straightness_weighted", lp.straightness_weighted, path, where);
      p.products.push_back(lp);
    }
  }
  p.Check();
  return p;
}

}  // namespace forsense3d
