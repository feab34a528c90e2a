#include "forsense3d/results/results_io.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "column_table.hpp"
#include "forsense3d/core/version.hpp"
#include "forsense3d/io/atomic_write.hpp"
#include "forsense3d/io/json_file.hpp"
#include "forsense3d/io/text.hpp"
#include "forsense3d/measure/log_products.hpp"
#include "forsense3d/results/geopackage.hpp"
#include "forsense3d/results/stem_model.hpp"

using nlohmann::json;

namespace forsense3d {
using detail::Column;
using detail::CountColumn;
using detail::EnumColumn;
using detail::GravityText;
using detail::IntColumn;
using detail::Num;
using detail::NumberColumn;
using detail::OptionalEnumColumn;
using detail::ParseInt;
using detail::ParseNum;
using detail::ParseOptionalGravity;
using detail::ParseOptionalStatus;
using detail::ReadCsv;
using detail::RealColumn;
using detail::StatusText;
using detail::StringColumn;
using detail::TextColumn;
using detail::WriteCsv;
}  // namespace forsense3d

namespace forsense3d {
namespace {

json TreeIdJson(const TreeId& id) { return detail::TreeIdToJson(id); }
TreeId TreeIdOf(const json& v) {
  if (const std::optional<TreeId> id = detail::TreeIdFromJson(v)) return *id;
  throw std::invalid_argument("tree_id must be a number or a non-empty string");
}

json JNum(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::vector<Column<FrameRow>> FrameColumns() {
  using R = FrameRow;
  auto number = [](const char* name, double R::*field, int digits) {
    return NumberColumn<R>(name, field, digits);
  };
  std::vector<Column<R>> cols = {TextColumn<R>("frame", &R::frame),
                                 TextColumn<R>("tree_id", &R::tree_id),
                                 EnumColumn<R>("method", &R::method, ParseMethod),
                                 EnumColumn<R>("status", &R::status, ParseMeasureStatus)};
  for (Quantity q : kDiameters) {
    const size_t h = HeightIndex(q);
    cols.push_back(RealColumn<R>(
        Key(q),
        [h](const R& r) { return r.diameter_cm[h]; },
        2,
        [h](R& r, double v) { r.diameter_cm[h] = v; }));
  }
  cols.push_back(number("straightness", &R::straightness, 4));
  cols.push_back(number("dbh_circle_fit_cm", &R::dbh_circle_fit_cm, 2));
  cols.push_back(number("circle_rms_cm", &R::circle_rms_cm, 3));
  cols.push_back(number("arc_coverage_deg", &R::arc_coverage_deg, 1));
  cols.push_back(number("distance_m", &R::distance_m, 3));
  cols.push_back(number("lean_deg", &R::lean_deg, 2));
  cols.push_back(number("lean_azimuth_deg", &R::lean_azimuth_deg, 1));
  static const char* const kStatusNames[kNumHeights] = {"d030_status", "dbh_status", "d270_status"};
  for (size_t h = 0; h < kNumHeights; ++h)
    cols.push_back(StringColumn<R>(
        kStatusNames[h],
        [h](const R& r) { return StatusText(r.height_status[h]); },
        [h](R& r, const std::string& c) { r.height_status[h] = ParseOptionalStatus(c); }));
  cols.push_back(StringColumn<R>(
      "straightness_status",
      [](const R& r) { return StatusText(r.straightness_status); },
      [](R& r, const std::string& c) { r.straightness_status = ParseOptionalStatus(c); }));
  cols.push_back(number("max_sagitta_cm", &R::max_sagitta_cm, 2));
  cols.push_back(number("sweep_cm_per_m", &R::sweep_cm_per_m, 3));
  cols.push_back(
      OptionalEnumColumn<R>("sweep_direction", &R::sweep_direction, ParseSweepDirection));
  cols.push_back(number("sinuosity", &R::sinuosity, 5));
  cols.push_back(number("profile_top_m", &R::profile_top_m, 3));
  cols.push_back(number("fork_height_m", &R::fork_height_m, 2));
  cols.push_back(number("volume_m3", &R::volume_m3, 6));
  cols.push_back(number("span_volume_m3", &R::span_volume_m3, 6));
  cols.push_back(number("harvestable_m3", &R::harvestable_m3, 6));
  cols.push_back(number("bucking_value", &R::bucking_value, 4));
  cols.push_back(number("fixed_logs_value", &R::fixed_logs_value, 4));
  cols.push_back(number("dbh_d_tilde_cm", &R::dbh_d_tilde_cm, 3));
  cols.push_back(number("dbh_p_tilde_cm", &R::dbh_p_tilde_cm, 3));
  cols.push_back(number("dbh_width_px", &R::dbh_width_px, 2));
  cols.push_back(OptionalEnumColumn<R>("gravity_source", &R::gravity, ParseGravityOrigin));
  cols.push_back(
      OptionalEnumColumn<R>("height_reference", &R::height_reference, ParseHeightReference));
  cols.push_back(number("time_ms", &R::time_ms, 1));
  cols.push_back(TextColumn<R>("detail", &R::detail));
  return cols;
}

std::vector<Column<TreeRow>> TreeColumns() {
  using T = TreeRow;
  auto count = [](const char* name, Quantity q, int Aggregate::*field) {
    return CountColumn<T>(
        name,
        [q, field](const T& t) { return t.Get(q).*field; },
        [q, field](T& t, int v) {
          Aggregate& a = IsDiameter(q) ? t.diameter_cm[HeightIndex(q)] : t.straightness;
          a.*field = v;
          a.num_input = a.num_used + a.num_dropped;
        });
  };
  auto straightness_of = [](Method m) {
    return RealColumn<T>(
        m == Method::k2d ? "straightness_2d" : "straightness_3d",
        [m](const T& t) { return t.method == m ? t.straightness.value : kNotMeasured; },
        4,
        [](T& t, double v) {
          if (std::isfinite(v)) t.straightness.value = v;
        });
  };
  std::vector<Column<T>> cols = {TextColumn<T>("tree_id", &T::tree_id),
                                 EnumColumn<T>("method", &T::method, ParseMethod),
                                 IntColumn<T>("n_frames", &T::n_frames),
                                 IntColumn<T>("n_frames_ok", &T::n_frames_ok)};
  for (Quantity q : kDiameters) {
    const size_t h = HeightIndex(q);
    cols.push_back(RealColumn<T>(
        Key(q),
        [h](const T& t) { return t.diameter_cm[h].value; },
        2,
        [h](T& t, double v) { t.diameter_cm[h].value = v; }));
  }
  cols.push_back(straightness_of(Method::k2d));
  cols.push_back(straightness_of(Method::k3d));
  cols.push_back(RealColumn<T>(
      "lean_deg",
      [](const T& t) { return t.lean_deg.value; },
      2,
      [](T& t, double v) { t.lean_deg.value = v; }));
  cols.push_back(EnumColumn<T>("quality", &T::quality, ParseTreeQuality));
  cols.push_back(EnumColumn<T>("diameter_rule", &T::diameter_rule, ParseAggregateRule));
  cols.push_back(EnumColumn<T>("straightness_rule", &T::straightness_rule, ParseAggregateRule));
  static const char* const kUsed[4] = {
      "d030_n_used", "dbh_n_used", "d270_n_used", "straightness_n_used"};
  static const char* const kDropped[4] = {
      "d030_n_dropped", "dbh_n_dropped", "d270_n_dropped", "straightness_n_dropped"};
  for (size_t i = 0; i < kQuantities.size(); ++i) {
    cols.push_back(count(kUsed[i], kQuantities[i], &Aggregate::num_used));
    cols.push_back(count(kDropped[i], kQuantities[i], &Aggregate::num_dropped));
  }
  auto spread = [](const char* name, Quantity q, int digits) {
    return RealColumn<T>(
        name,
        [q](const T& t) {
          const Aggregate& a = t.Get(q);
          return a.num_used > 0 ? a.spread : kNotMeasured;
        },
        digits,
        [q](T& t, double v) {
          (IsDiameter(q) ? t.diameter_cm[HeightIndex(q)] : t.straightness).spread = v;
        });
  };
  cols.push_back(spread("dbh_spread_cm", Quantity::kDbh, 2));
  cols.push_back(spread("straightness_spread", Quantity::kStraightness, 4));
  auto aggregate = [](const char* name, Aggregate T::*field, int digits) {
    return RealColumn<T>(
        name,
        [field](const T& t) { return (t.*field).value; },
        digits,
        [field](T& t, double v) { (t.*field).value = v; });
  };
  cols.push_back(aggregate("max_sagitta_cm", &T::max_sagitta_cm, 3));
  cols.push_back(aggregate("sweep_cm_per_m", &T::sweep_cm_per_m, 3));
  cols.push_back(aggregate("sinuosity", &T::sinuosity, 5));
  cols.push_back(aggregate("span_volume_m3", &T::span_volume_m3, 6));
  cols.push_back(aggregate("harvestable_m3", &T::harvestable_m3, 6));
  static const char* const kPosition[3] = {"x_m", "y_m", "z_m"};
  detail::AddVectorColumns<T>(cols, kPosition, &T::position_m, 3);
  cols.push_back(
      detail::OptionalEnumColumn<T>("position_frame", &T::position_frame, ParsePositionFrame));
  cols.push_back(TextColumn<T>("height_reference", &T::height_reference));
  static const char* const kOutline[3] = {"outline_d030_cm", "outline_dbh_cm", "outline_d270_cm"};
  detail::AddVectorColumns<T>(cols, kOutline, &T::outline_cm, 2);
  cols.push_back(NumberColumn<T>("outline_azimuth_range_deg", &T::outline_azimuth_range_deg, 1));
  cols.push_back(IntColumn<T>("row", &T::planted_row, /*zero_empty=*/true));
  cols.push_back(TextColumn<T>("tag", &T::tag));
  cols.push_back(NumberColumn<T>("latitude_deg", &T::latitude_deg, 8));
  cols.push_back(NumberColumn<T>("longitude_deg", &T::longitude_deg, 8));
  cols.push_back(CountColumn<T>(
      "forked",
      [](const T& t) { return t.forked ? 1 : 0; },
      [](T& t, int v) { t.forked = v == 1; }));
  cols.push_back(IntColumn<T>("fork_group", &T::fork_group, /*zero_empty=*/true));
  cols.push_back(NumberColumn<T>("fork_height_m", &T::fork_height_m, 2));
  return cols;
}

// ---- results.json ------------------------------------------------------------------------

json FrameJson(const FrameRow& r) {
  json j = {
      {"frame", r.frame},
      {"tree_id", TreeIdJson(r.tree_id)},
      {"method", ToString(r.method)},
      {"status", ToString(r.status)},
      {"detail", r.detail},
      {"straightness", JNum(r.straightness)},
      {"straightness_status", StatusText(r.straightness_status)},
      {"max_sagitta_cm", JNum(r.max_sagitta_cm)},
      {"sweep_cm_per_m", JNum(r.sweep_cm_per_m)},
      {"sweep_direction", r.sweep_direction ? ToString(*r.sweep_direction) : ""},
      {"section_rows_px", r.section_rows_px},
      {"dbh_circle_fit_cm", JNum(r.dbh_circle_fit_cm)},
      {"circle_rms_cm", JNum(r.circle_rms_cm)},
      {"arc_coverage_deg", JNum(r.arc_coverage_deg)},
      {"dbh_d_tilde_cm", JNum(r.dbh_d_tilde_cm)},
      {"dbh_p_tilde_cm", JNum(r.dbh_p_tilde_cm)},
      {"dbh_width_px", JNum(r.dbh_width_px)},
      {"distance_m", JNum(r.distance_m)},
      {"lean_deg", JNum(r.lean_deg)},
      {"lean_azimuth_deg", JNum(r.lean_azimuth_deg)},
      {"sinuosity", JNum(r.sinuosity)},
      {"profile_top_m", JNum(r.profile_top_m)},
      {"fork_height_m", JNum(r.fork_height_m)},
      {"volume_m3", JNum(r.volume_m3)},
      {"span_volume_m3", JNum(r.span_volume_m3)},
      {"harvestable_m3", JNum(r.harvestable_m3)},
      {"bucking_value", JNum(r.bucking_value)},
      {"fixed_logs_value", JNum(r.fixed_logs_value)},
      {"protocol_sections",
       [&r] {
         json a = json::array();
         for (size_t k = 0; k < r.protocol_heights_m.size(); ++k)
           a.push_back({{"height_m", r.protocol_heights_m[k]},
                        {"diameter_cm", JNum(r.protocol_diameter_cm[k])},
                        {"status", StatusText(r.protocol_status[k])}});
         return a;
       }()},
      {"gravity_source", GravityText(r.gravity)},
      {"height_reference", r.height_reference ? ToString(*r.height_reference) : std::string()},
      {"trunk_pixels", r.trunk_pixels},
      {"ground_pixels", r.ground_pixels},
      {"trunk_seed_px", r.trunk_seed_px},
      {"ground_seed_px", r.ground_seed_px},
      {"time_ms", r.time_ms}};
  static const char* kStatus[kNumHeights] = {"d030_status", "dbh_status", "d270_status"};
  for (size_t h = 0; h < kNumHeights; ++h) {
    j[Key(kDiameters[h])] = JNum(r.diameter_cm[h]);
    j[kStatus[h]] = StatusText(r.height_status[h]);
  }
  return j;
}

json AggregateJson(const Aggregate& a) {
  return json{{"value", JNum(a.value)},
              {"n_used", a.num_used},
              {"n_dropped", a.num_dropped},
              {"spread", a.num_used > 0 ? JNum(a.spread) : json(nullptr)},
              {"q1", a.num_input > 0 ? JNum(a.q1) : json(nullptr)},
              {"q3", a.num_input > 0 ? JNum(a.q3) : json(nullptr)}};
}

json TreeJson(const TreeRow& t) {
  json j = {{"tree_id", TreeIdJson(t.tree_id)},
            {"method", ToString(t.method)},
            {"n_frames", t.n_frames},
            {"n_frames_ok", t.n_frames_ok},
            {"straightness", AggregateJson(t.straightness)},
            {"lean_deg", AggregateJson(t.lean_deg)},
            {"diameter_rule", ToString(t.diameter_rule)},
            {"straightness_rule", ToString(t.straightness_rule)},
            {"quality", ToString(t.quality)},
            {"height_reference", t.height_reference}};
  if (!t.protocol_heights_m.empty()) {
    json a = json::array();
    for (size_t k = 0; k < t.protocol_heights_m.size(); ++k)
      a.push_back({{"height_m", t.protocol_heights_m[k]},
                   {"diameter_cm", AggregateJson(t.protocol_diameter_cm[k])}});
    j["protocol_heights"] = a;
  }
  for (Quantity q : kDiameters) j[Key(q)] = AggregateJson(t.Get(q));
  j["max_sagitta_cm"] = AggregateJson(t.max_sagitta_cm);
  if (t.method == Method::k3d) {
    j["sweep_cm_per_m"] = AggregateJson(t.sweep_cm_per_m);
    j["sinuosity"] = AggregateJson(t.sinuosity);
    j["span_volume_m3"] = AggregateJson(t.span_volume_m3);
    j["harvestable_m3"] = AggregateJson(t.harvestable_m3);
  }
  if (t.planted_row > 0) j["row"] = t.planted_row;
  if (!t.tag.empty()) j["tag"] = t.tag;
  if (std::isfinite(t.latitude_deg)) {
    j["latitude_deg"] = t.latitude_deg;
    j["longitude_deg"] = t.longitude_deg;
  }
  if (t.forked) {
    j["forked"] = true;
    j["fork_group"] = t.fork_group;
    j["fork_height_m"] = JNum(t.fork_height_m);
  }
  if (t.position_frame) {
    j["position_m"] = {JNum(t.position_m[0]), JNum(t.position_m[1]), JNum(t.position_m[2])};
    j["position_frame"] = ToString(*t.position_frame);
  }
  if (std::isfinite(t.outline_cm[1]) || std::isfinite(t.outline_cm[0]) ||
      std::isfinite(t.outline_cm[2])) {
    j["outline_cm"] = {JNum(t.outline_cm[0]), JNum(t.outline_cm[1]), JNum(t.outline_cm[2])};
    j["outline_azimuth_range_deg"] = JNum(t.outline_azimuth_range_deg);
  }
  return j;
}

double NumOr(const json& o, const char* key) {
  return o.contains(key) && o[key].is_number() ? o[key].get<double>() : kNotMeasured;
}
std::string StrOr(const json& o, const char* key) {
  return o.contains(key) && o[key].is_string() ? o[key].get<std::string>() : std::string();
}
int IntOr(const json& o, const char* key, int fallback) {
  return o.contains(key) && o[key].is_number_integer() ? o[key].get<int>() : fallback;
}
template <size_t N>
void IntsOr(const json& o, const char* key, std::array<int, N>* out) {
  if (!o.contains(key) || !o[key].is_array()) return;
  for (size_t i = 0; i < N && i < o[key].size(); ++i)
    if (o[key][i].is_number_integer()) (*out)[i] = o[key][i].get<int>();
}

FrameRow FrameOf(const json& f) {
  FrameRow r;
  r.frame = StrOr(f, "frame");
  // A walk-by's frame of no tree (none in view, or a stem too brief to count) has "".
  if (f.contains("tree_id"))
    r.tree_id = f["tree_id"] == "" ? std::string() : TreeIdOf(f["tree_id"]);
  r.method = ParseMethod(StrOr(f, "method"));
  r.status = ParseMeasureStatus(StrOr(f, "status"));
  r.detail = StrOr(f, "detail");
  static const char* kStatus[kNumHeights] = {"d030_status", "dbh_status", "d270_status"};
  for (size_t h = 0; h < kNumHeights; ++h) {
    r.diameter_cm[h] = NumOr(f, Key(kDiameters[h]));
    r.height_status[h] = ParseOptionalStatus(StrOr(f, kStatus[h]));
  }
  r.straightness = NumOr(f, "straightness");
  r.straightness_status = ParseOptionalStatus(StrOr(f, "straightness_status"));
  r.max_sagitta_cm = NumOr(f, "max_sagitta_cm");
  r.sweep_cm_per_m = NumOr(f, "sweep_cm_per_m");
  if (!StrOr(f, "sweep_direction").empty())
    r.sweep_direction = ParseSweepDirection(StrOr(f, "sweep_direction"));
  r.dbh_circle_fit_cm = NumOr(f, "dbh_circle_fit_cm");
  r.circle_rms_cm = NumOr(f, "circle_rms_cm");
  r.arc_coverage_deg = NumOr(f, "arc_coverage_deg");
  r.dbh_d_tilde_cm = NumOr(f, "dbh_d_tilde_cm");
  r.dbh_p_tilde_cm = NumOr(f, "dbh_p_tilde_cm");
  r.dbh_width_px = NumOr(f, "dbh_width_px");
  r.distance_m = NumOr(f, "distance_m");
  r.lean_deg = NumOr(f, "lean_deg");
  r.lean_azimuth_deg = NumOr(f, "lean_azimuth_deg");
  r.sinuosity = NumOr(f, "sinuosity");
  r.profile_top_m = NumOr(f, "profile_top_m");
  r.fork_height_m = NumOr(f, "fork_height_m");
  r.volume_m3 = NumOr(f, "volume_m3");
  r.span_volume_m3 = NumOr(f, "span_volume_m3");
  r.harvestable_m3 = NumOr(f, "harvestable_m3");
  r.bucking_value = NumOr(f, "bucking_value");
  r.fixed_logs_value = NumOr(f, "fixed_logs_value");
  r.gravity = ParseOptionalGravity(f.contains("gravity_source") ? StrOr(f, "gravity_source")
                                                                : StrOr(f, "gravity"));
  if (f.contains("protocol_sections") && f["protocol_sections"].is_array())
    for (const json& p : f["protocol_sections"]) {
      r.protocol_heights_m.push_back(NumOr(p, "height_m"));
      r.protocol_diameter_cm.push_back(NumOr(p, "diameter_cm"));
      r.protocol_status.push_back(ParseOptionalStatus(StrOr(p, "status")));
    }
  if (const std::string ref = StrOr(f, "height_reference"); !ref.empty())
    r.height_reference = ParseHeightReference(ref);
  IntsOr(f, "section_rows_px", &r.section_rows_px);
  r.trunk_pixels = IntOr(f, "trunk_pixels", 0);
  r.ground_pixels = IntOr(f, "ground_pixels", 0);
  IntsOr(f, "trunk_seed_px", &r.trunk_seed_px);
  IntsOr(f, "ground_seed_px", &r.ground_seed_px);
  r.time_ms = NumOr(f, "time_ms");
  return r;
}

Aggregate AggregateOf(const json& t, const char* key) {
  Aggregate a;
  a.value = a.spread = a.q1 = a.q3 = kNotMeasured;
  if (!t.contains(key) || !t[key].is_object()) return a;
  const json& o = t[key];
  a.value = NumOr(o, "value");
  auto count = [&](const char* name) {
    const int n = IntOr(o, name, 0);
    if (n < 0 || n > 1000000000)
      throw std::invalid_argument(std::string(key) + "." + name + " is not a count");
    return n;
  };
  a.num_used = count("n_used");
  a.num_dropped = count("n_dropped");
  a.num_input = a.num_used + a.num_dropped;
  a.spread = NumOr(o, "spread");
  a.q1 = NumOr(o, "q1");
  a.q3 = NumOr(o, "q3");
  return a;
}

TreeRow TreeOf(const json& t) {
  TreeRow r;
  if (t.contains("tree_id")) r.tree_id = TreeIdOf(t["tree_id"]);
  r.method = ParseMethod(StrOr(t, "method"));
  r.n_frames = IntOr(t, "n_frames", 0);
  r.n_frames_ok = IntOr(t, "n_frames_ok", 0);
  for (Quantity q : kDiameters) r.diameter_cm[HeightIndex(q)] = AggregateOf(t, Key(q));
  r.straightness = AggregateOf(t, "straightness");
  r.lean_deg = AggregateOf(t, "lean_deg");
  r.max_sagitta_cm = AggregateOf(t, "max_sagitta_cm");
  r.sweep_cm_per_m = AggregateOf(t, "sweep_cm_per_m");
  r.sinuosity = AggregateOf(t, "sinuosity");
  r.span_volume_m3 = AggregateOf(t, "span_volume_m3");
  r.harvestable_m3 = AggregateOf(t, "harvestable_m3");
  r.diameter_rule = ParseAggregateRule(StrOr(t, "diameter_rule"));
  r.straightness_rule = ParseAggregateRule(StrOr(t, "straightness_rule"));
  r.quality = ParseTreeQuality(StrOr(t, "quality"));
  r.height_reference = StrOr(t, "height_reference");
  if (t.contains("protocol_heights") && t["protocol_heights"].is_array())
    for (const json& p : t["protocol_heights"]) {
      r.protocol_heights_m.push_back(NumOr(p, "height_m"));
      r.protocol_diameter_cm.push_back(AggregateOf(p, "diameter_cm"));
    }
  if (const std::string frame = StrOr(t, "position_frame"); !frame.empty())
    r.position_frame = ParsePositionFrame(frame);
  r.planted_row = IntOr(t, "row", 0);
  r.tag = StrOr(t, "tag");
  r.latitude_deg = NumOr(t, "latitude_deg");
  r.longitude_deg = NumOr(t, "longitude_deg");
  if (t.contains("position_m") && t["position_m"].is_array() && t["position_m"].size() == 3)
    for (int k = 0; k < 3; ++k)
      if (t["position_m"][k].is_number()) r.position_m[k] = t["position_m"][k].get<double>();
  if (t.contains("outline_cm") && t["outline_cm"].is_array() && t["outline_cm"].size() == 3)
    for (int k = 0; k < 3; ++k)
      if (t["outline_cm"][k].is_number()) r.outline_cm[k] = t["outline_cm"][k].get<double>();
  r.outline_azimuth_range_deg = NumOr(t, "outline_azimuth_range_deg");
  r.forked = t.contains("forked") && t["forked"].is_boolean() && t["forked"].get<bool>();
  r.fork_group = IntOr(t, "fork_group", 0);
  r.fork_height_m = NumOr(t, "fork_height_m");
  return r;
}

}  // namespace

namespace {

/// "d_1.30m": a protocol height's column stem.
std::string ProtocolColumn(double height_m) {
  char name[32];
  std::snprintf(name, sizeof(name), "d_%.2fm", height_m);
  return name;
}

/// The protocol heights of the first row that has them (the rows of one capture share them).
template <typename Row>
std::vector<double> ProtocolHeightsOf(const std::vector<Row>& rows) {
  for (const Row& r : rows)
    if (!r.protocol_heights_m.empty()) return r.protocol_heights_m;
  return {};
}

}  // namespace

namespace {

/// frames.csv's columns, and after them the protocol's heights (--heights): d_<H>m_cm and
/// d_<H>m_status each (written, not read back: results.json keeps them).
std::vector<Column<FrameRow>> FrameColumnsFor(const std::vector<FrameRow>& frames) {
  using R = FrameRow;
  std::vector<Column<R>> cols = FrameColumns();
  const std::vector<double> heights = ProtocolHeightsOf(frames);
  for (size_t k = 0; k < heights.size(); ++k) {
    cols.push_back(RealColumn<R>(
        ProtocolColumn(heights[k]) + "_cm",
        [k](const R& r) {
          return k < r.protocol_diameter_cm.size() ? r.protocol_diameter_cm[k] : kNotMeasured;
        },
        2,
        [](R&, double) {}));
    cols.push_back(StringColumn<R>(
        ProtocolColumn(heights[k]) + "_status",
        [k](const R& r) {
          return StatusText(k < r.protocol_status.size() ? r.protocol_status[k] : std::nullopt);
        },
        [](R&, const std::string&) {}));
  }
  return cols;
}

/// trees.csv's columns, and the protocol's heights: d_<H>m_cm and d_<H>m_n_used each.
std::vector<Column<TreeRow>> TreeColumnsFor(const std::vector<TreeRow>& trees) {
  using T = TreeRow;
  std::vector<Column<T>> cols = TreeColumns();
  const std::vector<double> heights = ProtocolHeightsOf(trees);
  for (size_t k = 0; k < heights.size(); ++k) {
    cols.push_back(RealColumn<T>(
        ProtocolColumn(heights[k]) + "_cm",
        [k](const T& t) {
          return k < t.protocol_diameter_cm.size() ? t.protocol_diameter_cm[k].value : kNotMeasured;
        },
        2,
        [](T&, double) {}));
    cols.push_back(CountColumn<T>(
        ProtocolColumn(heights[k]) + "_n_used",
        [k](const T& t) {
          return k < t.protocol_diameter_cm.size() ? t.protocol_diameter_cm[k].num_used : 0;
        },
        [](T&, int) {}));
  }
  return cols;
}

}  // namespace

std::string FramesCsv(const std::vector<FrameRow>& frames) {
  return WriteCsv(FrameColumnsFor(frames), frames);
}

std::string TreesCsv(const std::vector<TreeRow>& trees) {
  return WriteCsv(TreeColumnsFor(trees), trees);
}

namespace detail {
CellTable FramesCells(const std::vector<FrameRow>& frames) {
  return Cells(FrameColumnsFor(frames), frames);
}
CellTable TreesCells(const std::vector<TreeRow>& trees) {
  return Cells(TreeColumnsFor(trees), trees);
}
}  // namespace detail

namespace {

/// One line of survey.csv: the plot's or a planted row's.
struct SurveyLine {
  std::string row;  ///< "all", or the row's number
  int stems = 0, stems_with_dbh = 0, forked_stems = 0, forked_trees = 0, num_gaps = 0;
  double spacing_m = kNotMeasured;
  std::string gaps_m;
  double area_ha = kNotMeasured, stems_per_ha = kNotMeasured, basal_area_m2 = 0.0,
         basal_area_m2_per_ha = kNotMeasured, qmd_cm = kNotMeasured;
  std::string position_frame;
};

std::vector<Column<SurveyLine>> SurveyColumns() {
  using R = SurveyLine;
  return {detail::TextColumn<R>("row", &R::row),
          IntColumn<R>("stems", &R::stems),
          IntColumn<R>("stems_with_dbh", &R::stems_with_dbh),
          IntColumn<R>("forked_stems", &R::forked_stems),
          IntColumn<R>("forked_trees", &R::forked_trees),
          detail::NumberColumn<R>("spacing_m", &R::spacing_m, 4),
          IntColumn<R>("num_gaps", &R::num_gaps),
          detail::TextColumn<R>("gaps_m", &R::gaps_m),
          detail::NumberColumn<R>("area_ha", &R::area_ha, 6),
          detail::NumberColumn<R>("stems_per_ha", &R::stems_per_ha, 6),
          detail::NumberColumn<R>("basal_area_m2", &R::basal_area_m2, 6),
          detail::NumberColumn<R>("basal_area_m2_per_ha", &R::basal_area_m2_per_ha, 6),
          detail::NumberColumn<R>("qmd_cm", &R::qmd_cm, 4),
          detail::TextColumn<R>("position_frame", &R::position_frame)};
}

std::vector<SurveyLine> SurveyLines(const SurveyStats& s) {
  std::vector<SurveyLine> lines;
  SurveyLine all;
  all.row = "all";
  all.stems = s.stems;
  all.stems_with_dbh = s.stems_with_dbh;
  all.forked_stems = s.forked_stems;
  all.forked_trees = s.forked_trees;
  all.area_ha = s.area_ha;
  all.stems_per_ha = s.stems_per_ha;
  all.basal_area_m2 = s.basal_area_m2;
  all.basal_area_m2_per_ha = s.basal_area_m2_per_ha;
  all.qmd_cm = s.qmd_cm;
  all.position_frame = s.position_frame ? ToString(*s.position_frame) : "";
  for (const PlantedRow& r : s.planted_rows) all.num_gaps += static_cast<int>(r.gaps_m.size());
  lines.push_back(all);
  for (const PlantedRow& r : s.planted_rows) {
    SurveyLine l;
    l.row = std::to_string(r.number);
    l.stems = r.stems;
    l.stems_with_dbh = r.stems_with_dbh;
    l.forked_stems = r.forked_stems;
    l.forked_trees = r.forked_trees;
    l.spacing_m = r.spacing_m;
    l.num_gaps = static_cast<int>(r.gaps_m.size());
    for (const auto& g : r.gaps_m) {
      char buf[96];
      std::snprintf(
          buf, sizeof(buf), "%s%.3f %.3f %.3f", l.gaps_m.empty() ? "" : ";", g[0], g[1], g[2]);
      l.gaps_m += buf;
    }
    l.basal_area_m2 = r.basal_area_m2;
    l.qmd_cm = r.qmd_cm;
    l.position_frame = all.position_frame;
    lines.push_back(l);
  }
  return lines;
}

}  // namespace

std::string SurveyCsv(const SurveyStats& s) { return WriteCsv(SurveyColumns(), SurveyLines(s)); }

namespace detail {
CellTable SurveyCells(const SurveyStats& s) { return Cells(SurveyColumns(), SurveyLines(s)); }
}  // namespace detail

std::vector<FrameRow> ReadFramesCsv(const std::string& path) {
  return ReadCsv(FrameColumns(), path);
}

std::vector<TreeRow> ReadTreesCsv(const std::string& path) { return ReadCsv(TreeColumns(), path); }

std::vector<TreeRow> ParseTreesCsv(const std::string& text, const std::string& source) {
  return detail::ParseCsvRows(TreeColumns(), text, source);
}

std::string ResultsJsonText(const std::string& capture_path,
                            const CaptureMeasurement& m,
                            const std::string& parameters_json) {
  json frames = json::array(), trees = json::array();
  for (const FrameRow& r : m.frames) frames.push_back(FrameJson(r));
  for (const TreeRow& t : m.trees) trees.push_back(TreeJson(t));
  json results;
  results["capture"] = capture_path;
  if (!m.sensor.empty()) results["sensor"] = m.sensor;
  if (!m.device.empty()) {
    json records = json::object();
    for (const auto& [key, value] : m.device.records) records[key] = value;
    results["device"] = {{"name", m.device.name},
                         {"serial_number", m.device.serial_number},
                         {"firmware_version", m.device.firmware_version},
                         {"records", records}};
  }
  results["software"] = {
      {"name", "forsense3d"}, {"version", ProjectVersion()}, {"commit", GitCommit()}};
  results["parameters"] = json::parse(parameters_json);
  results["frames"] = frames;
  results["trees"] = trees;
  results["num_unreadable_frames"] = m.num_unreadable;
  results["num_error_frames"] = m.num_errors;
  if (m.survey) {
    const SurveyStats& sv = *m.survey;
    json rows = json::array();
    for (const PlantedRow& r : sv.planted_rows) {
      json gaps = json::array();
      for (const auto& g : r.gaps_m) gaps.push_back({g[0], g[1], g[2]});
      rows.push_back({{"row", r.number},
                      {"stems", r.stems},
                      {"stems_with_dbh", r.stems_with_dbh},
                      {"forked_stems", r.forked_stems},
                      {"forked_trees", r.forked_trees},
                      {"basal_area_m2", r.basal_area_m2},
                      {"qmd_cm", JNum(r.qmd_cm)},
                      {"spacing_m", JNum(r.spacing_m)},
                      {"gaps_m", gaps}});
    }
    results["survey"] = {{"stems", sv.stems},
                         {"stems_with_dbh", sv.stems_with_dbh},
                         {"forked_stems", sv.forked_stems},
                         {"forked_trees", sv.forked_trees},
                         {"area_ha", JNum(sv.area_ha)},
                         {"stems_per_ha", JNum(sv.stems_per_ha)},
                         {"basal_area_m2", sv.basal_area_m2},
                         {"basal_area_m2_per_ha", JNum(sv.basal_area_m2_per_ha)},
                         {"qmd_cm", JNum(sv.qmd_cm)},
                         {"position_frame", sv.position_frame ? ToString(*sv.position_frame) : ""},
                         {"geo_referenced", sv.geo_referenced},
                         {"rows", rows}};
    if (sv.geo_referenced) {
      results["survey"]["origin_latitude_deg"] = sv.origin_latitude_deg;
      results["survey"]["origin_longitude_deg"] = sv.origin_longitude_deg;
      results["survey"]["heading_deg"] = sv.heading_deg;
    }
    if (sv.gps_fixes_used > 0) {
      results["survey"]["gps_fixes_used"] = sv.gps_fixes_used;
      results["survey"]["gps_rms_m"] = sv.gps_rms_m;
    }
  }
  if (m.odometry) {
    const OdometrySummary& o = *m.odometry;
    results["odometry"] = {{"frames", o.frames},
                           {"icp_steps", o.icp_steps},
                           {"kept_steps", o.kept_steps},
                           {"unreadable_frames", o.unreadable},
                           {"path_length_m", o.path_length_m},
                           {"mean_icp_rms_m", o.mean_icp_rms_m},
                           {"max_stem_correction_m", o.max_stem_correction_m}};
  }
  if (!m.warnings.empty()) results["warnings"] = m.warnings;
  return results.dump(2) + "\n";
}

void WriteMeasurementFiles(const std::string& dir,
                           const std::string& capture_path,
                           const CaptureMeasurement& m,
                           const std::string& parameters_json) {
  // All written whole before any is moved into `dir`: a full disk loses nothing there.
  StagedFiles files(dir);
  files.Write("frames.csv", FramesCsv(m.frames));
  files.Write("trees.csv", TreesCsv(m.trees));
  files.Write("profiles.csv", ProfilesCsv(m.profiles));
  files.Write("logs.csv", LogsCsv(m.logs));
  // Each tree's stem model; in a survey with poses, the stand's stems together in stand.ply.
  const std::string survey_frame =
      "the survey's frame (metres: the poses' world turned so that up is +z; the stems where "
      "the survey places them)";
  std::vector<const StemMesh*> stand;
  for (const StemModelFile& f : m.stem_models) {
    if (f.mesh.empty()) continue;
    std::string id = f.tree_id;  // a file name from the tag: letters, digits, '-' and '_'
    for (char& c : id)
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
    const std::string frame = f.in_survey_frame
                                  ? survey_frame
                                  : "frame " + f.frame + "'s camera (x right, y down, z forward)";
    files.Write("stem_" + id + ".ply",
                PlyText(f.mesh,
                        "forsense3d stem model of tree " + id +
                            ": one ring per profile section, coloured by log; in " + frame));
    if (f.in_survey_frame) stand.push_back(&f.mesh);
  }
  if (!stand.empty())
    files.Write("stand.ply",
                PlyText(MergeMeshes(stand),
                        "forsense3d stand model: " + std::to_string(stand.size()) +
                            " stems, each coloured by log; in " + survey_frame));
  if (m.survey) files.Write("survey.csv", SurveyCsv(*m.survey));
  if (m.survey && m.survey->geo_referenced) WriteTreesGeoPackage(files.Path("trees.gpkg"), m.trees);
  files.Write("results.json", ResultsJsonText(capture_path, m, parameters_json));
  files.Commit();
}

CaptureMeasurement ReadMeasurementResults(const std::string& path, std::string* capture_path) {
  const json j = detail::ReadJsonFile(path);
  if (!j.is_object() || !j.contains("frames") || !j["frames"].is_array() || !j.contains("trees") ||
      !j["trees"].is_array())
    throw CaptureError(path, "is not a forsense3d measure results.json (no frames/trees)");
  CaptureMeasurement m;
  if (capture_path) *capture_path = StrOr(j, "capture");
  auto entry = [&](const char* what, size_t i, const json& e, auto read) {
    if (!e.is_object())
      throw CaptureError(path, std::string(what) + " " + std::to_string(i) + " is not an object");
    try {
      return read(e);
    } catch (const std::exception& ex) {
      throw CaptureError(path, std::string(what) + " " + std::to_string(i) + ": " + ex.what());
    }
  };
  for (size_t i = 0; i < j["frames"].size(); ++i)
    m.frames.push_back(entry("frame", i, j["frames"][i], FrameOf));
  for (size_t i = 0; i < j["trees"].size(); ++i)
    m.trees.push_back(entry("tree", i, j["trees"][i], TreeOf));
  m.num_unreadable = IntOr(j, "num_unreadable_frames", 0);
  m.num_errors = IntOr(j, "num_error_frames", 0);
  m.sensor = StrOr(j, "sensor");
  if (j.contains("device") && j["device"].is_object()) {
    const json& d = j["device"];
    m.device.name = StrOr(d, "name");
    m.device.serial_number = StrOr(d, "serial_number");
    m.device.firmware_version = StrOr(d, "firmware_version");
    if (d.contains("records") && d["records"].is_object())
      for (const auto& [key, value] : d["records"].items())
        if (value.is_string()) m.device.records.emplace_back(key, value.get<std::string>());
  }
  return m;
}

}  // namespace forsense3d
