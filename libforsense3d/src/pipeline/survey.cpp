#include "forsense3d/pipeline/survey.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <set>
#include <stdexcept>

#include "forsense3d/core/robust_stats.hpp"
#include "io/csv.hpp"
#include "pipeline/column_table.hpp"

namespace forsense3d {

void GeoReference::Check() const {
  if (!(std::abs(origin_latitude_deg) < 89.0))
    throw std::invalid_argument("origin latitude must be within 89 degrees of the equator");
  if (!(std::abs(origin_longitude_deg) <= 180.0))
    throw std::invalid_argument("origin longitude must be in [-180, 180]");
  if (!std::isfinite(heading_deg)) throw std::invalid_argument("heading must be finite");
}

void SurveyParams::Check() const {
  if (!(row_width_m > 0.0)) throw std::invalid_argument("SurveyParams: row_width_m must be > 0");
  if (!(gap_factor > 1.0)) throw std::invalid_argument("SurveyParams: gap_factor must be > 1");
  if (!std::isnan(area_ha) && !(area_ha > 0.0))
    throw std::invalid_argument("SurveyParams: area_ha must be > 0");
}

namespace {

/// A horizontal basis (e1, e2) of a frame whose vertical is `up` (unit): e1 the frame's x axis
/// projected on the horizontal (its y where x is vertical), e2 = up x e1.
void HorizontalBasis(const Eigen::Vector3d& up, Eigen::Vector3d* e1, Eigen::Vector3d* e2) {
  const Eigen::Vector3d a0 =
      std::abs(up.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  *e1 = (a0 - a0.dot(up) * up).normalized();
  *e2 = up.cross(*e1);
}

bool HasPosition(const TreeRow& t) {
  return t.method == Method::k3d && std::isfinite(t.position_m[0]) &&
         std::isfinite(t.position_m[1]) && std::isfinite(t.position_m[2]);
}

/// The forked stems among `members` (indices into `trees`, through `index`) and their fork
/// groups.
template <typename Index>
void CountForks(const std::vector<TreeRow>& trees,
                const std::vector<size_t>& members,
                Index&& index,
                int* stems,
                int* groups) {
  std::set<int> seen;
  for (size_t m : members) {
    const TreeRow& t = trees[index(m)];
    if (!t.forked) continue;
    ++*stems;
    seen.insert(t.fork_group);
  }
  *groups = static_cast<int>(seen.size());
}

/// The tree's DBH for plot statistics: the outline's reading (the tape's) where there is one.
double DbhOf(const TreeRow& t) {
  return std::isfinite(t.outline_cm[1]) ? t.outline_cm[1] : t.diameter_cm[1].value;
}

}  // namespace

SurveyStats ComputeSurveyStats(std::vector<TreeRow>& trees,
                               const Eigen::Vector3d& up_in_world,
                               const SurveyParams& params) {
  params.Check();
  SurveyStats out;
  // A horizontal basis (e1, e2) of the position frame.
  const Eigen::Vector3d up = up_in_world.normalized();
  Eigen::Vector3d e1, e2;
  HorizontalBasis(up, &e1, &e2);
  std::vector<size_t> placed;
  std::vector<Eigen::Vector2d> xy;
  std::vector<double> heights;
  for (size_t i = 0; i < trees.size(); ++i) {
    if (!HasPosition(trees[i])) continue;
    const Eigen::Vector3d p(trees[i].position_m[0], trees[i].position_m[1], trees[i].position_m[2]);
    placed.push_back(i);
    xy.emplace_back(p.dot(e1), p.dot(e2));
    heights.push_back(p.dot(up));
  }
  out.stems = static_cast<int>(placed.size());
  out.area_ha = params.area_ha;
  if (!placed.empty()) out.position_frame = trees[placed.front()].position_frame;
  double sum_d2 = 0.0;
  for (size_t i : placed) {
    const double d = DbhOf(trees[i]);
    if (!std::isfinite(d)) continue;
    ++out.stems_with_dbh;
    sum_d2 += d * d;
    out.basal_area_m2 += M_PI / 4.0 * (d / 100.0) * (d / 100.0);
  }
  if (out.stems_with_dbh > 0) out.qmd_cm = std::sqrt(sum_d2 / out.stems_with_dbh);
  CountForks(
      trees, placed, [](size_t i) { return i; }, &out.forked_stems, &out.forked_trees);
  if (std::isfinite(params.area_ha)) {
    out.stems_per_ha = out.stems / params.area_ha;
    out.basal_area_m2_per_ha = out.basal_area_m2 / params.area_ha;
  }
  if (placed.size() < 2) return out;

  // The walking direction: the principal direction of the positions (rows run along it).
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : xy) mean += p / xy.size();
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const Eigen::Vector2d& p : xy) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  Eigen::Vector2d along = eig.eigenvectors().col(1);
  // Along the walk: the first tree (in the survey's numbering) comes first.
  if ((xy.back() - xy.front()).dot(along) < 0.0) along = -along;
  const Eigen::Vector2d across(-along.y(), along.x());

  // Rows: trees sorted by their offset across the walk, split where offsets part by more
  // than the row width.
  std::vector<size_t> order(placed.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return xy[a].dot(across) < xy[b].dot(across);
  });
  std::vector<std::vector<size_t>> rows(1);
  for (size_t k = 0; k < order.size(); ++k) {
    if (k > 0 && xy[order[k]].dot(across) - xy[order[k - 1]].dot(across) > params.row_width_m)
      rows.emplace_back();
    rows.back().push_back(order[k]);
  }
  // Rows numbered by their offset across the walk, from its right-hand side to its left.
  for (size_t r = 0; r < rows.size(); ++r) {
    SurveyRow row;
    row.row = static_cast<int>(r) + 1;
    std::vector<size_t>& members = rows[r];
    std::sort(members.begin(), members.end(), [&](size_t a, size_t b) {
      return xy[a].dot(along) < xy[b].dot(along);
    });
    row.stems = static_cast<int>(members.size());
    double row_d2 = 0.0;
    for (size_t m : members) {
      trees[placed[m]].row = row.row;
      const double d = DbhOf(trees[placed[m]]);
      if (!std::isfinite(d)) continue;
      ++row.stems_with_dbh;
      row_d2 += d * d;
      row.basal_area_m2 += M_PI / 4.0 * (d / 100.0) * (d / 100.0);
    }
    if (row.stems_with_dbh > 0) row.qmd_cm = std::sqrt(row_d2 / row.stems_with_dbh);
    CountForks(
        trees, members, [&](size_t m) { return placed[m]; }, &row.forked_stems, &row.forked_trees);
    std::vector<double> spacings;
    for (size_t k = 1; k < members.size(); ++k)
      spacings.push_back((xy[members[k]] - xy[members[k - 1]]).dot(along));
    if (!spacings.empty()) row.spacing_m = MedianOfFinite(spacings);
    // Gaps: where neighbours stand much farther apart than the row's spacing.
    if (spacings.size() >= 2 && row.spacing_m > 0.0)
      for (size_t k = 1; k < members.size(); ++k) {
        const double s = spacings[k - 1];
        if (s <= params.gap_factor * row.spacing_m) continue;
        const int missing = std::max(1, static_cast<int>(std::lround(s / row.spacing_m)) - 1);
        const Eigen::Vector2d a = xy[members[k - 1]], b = xy[members[k]];
        for (int g = 1; g <= missing; ++g) {
          const Eigen::Vector2d at = a + (b - a) * (static_cast<double>(g) / (missing + 1));
          const double h = 0.5 * (heights[members[k - 1]] + heights[members[k]]);
          const Eigen::Vector3d w = at.x() * e1 + at.y() * e2 + h * up;
          row.gaps_m.push_back({w.x(), w.y(), w.z()});
        }
      }
    out.rows.push_back(row);
  }
  return out;
}

void GeoReferenceTrees(std::vector<TreeRow>& trees,
                       const Eigen::Vector3d& up_in_world,
                       const GeoReference& geo) {
  geo.Check();
  constexpr double kEarthRadiusM = 6371008.8;  // WGS 84 mean radius
  constexpr double kDeg = M_PI / 180.0;
  Eigen::Vector3d e1, e2;
  HorizontalBasis(up_in_world.normalized(), &e1, &e2);
  const double h = geo.heading_deg * kDeg;
  for (TreeRow& t : trees) {
    if (!HasPosition(t)) continue;
    const Eigen::Vector3d p(t.position_m[0], t.position_m[1], t.position_m[2]);
    const double x = p.dot(e1), y = p.dot(e2);
    // e1 points along the bearing h; e2 is 90 degrees anticlockwise from it (seen from above).
    const double north = x * std::cos(h) + y * std::sin(h);
    const double east = x * std::sin(h) - y * std::cos(h);
    t.latitude_deg = geo.origin_latitude_deg + north / kEarthRadiusM / kDeg;
    t.longitude_deg = geo.origin_longitude_deg +
                      east / (kEarthRadiusM * std::cos(geo.origin_latitude_deg * kDeg)) / kDeg;
  }
}

std::vector<GpsFix> ParseGpsTrack(const std::string& csv_text) {
  const std::vector<std::vector<std::string>> records = detail::ParseCsv(csv_text);
  if (records.empty()) throw std::invalid_argument("GPS track: empty (no header)");
  auto trim = [](const std::string& c) {
    const size_t a = c.find_first_not_of(" \t"), b = c.find_last_not_of(" \t");
    return a == std::string::npos ? std::string() : c.substr(a, b - a + 1);
  };
  int t_col = -1, lat_col = -1, lon_col = -1;
  for (int k = 0; k < static_cast<int>(records[0].size()); ++k) {
    const std::string name = trim(records[0][k]);
    if (name == "timestamp_s") t_col = k;
    if (name == "latitude_deg") lat_col = k;
    if (name == "longitude_deg") lon_col = k;
  }
  if (t_col < 0 || lat_col < 0 || lon_col < 0)
    throw std::invalid_argument(
        "GPS track: the header must name timestamp_s, latitude_deg and longitude_deg");
  const size_t need = static_cast<size_t>(std::max({t_col, lat_col, lon_col}));
  std::vector<GpsFix> out;
  for (size_t i = 1; i < records.size(); ++i) {
    const std::vector<std::string>& c = records[i];
    GpsFix f;
    bool ok = c.size() > need;
    try {
      if (ok) {
        f.timestamp_s = detail::ParseNum(trim(c[t_col]));
        f.latitude_deg = detail::ParseNum(trim(c[lat_col]));
        f.longitude_deg = detail::ParseNum(trim(c[lon_col]));
      }
    } catch (const std::exception&) {  // std::stod's, or ParseNum's trailing text
      ok = false;
    }
    ok = ok && std::isfinite(f.timestamp_s) && std::abs(f.latitude_deg) <= 90.0 &&
         std::abs(f.longitude_deg) <= 180.0;
    if (!ok)
      throw std::invalid_argument("GPS track record " + std::to_string(i + 1) +
                                  " (the header is 1): not a timestamp, latitude and longitude");
    out.push_back(f);
  }
  return out;
}

Rigid2d FitRigid2d(const std::vector<Eigen::Vector2d>& from,
                   const std::vector<Eigen::Vector2d>& to) {
  Rigid2d out;
  const size_t n = std::min(from.size(), to.size());
  if (n == 0) return out;
  Eigen::Vector2d ca = Eigen::Vector2d::Zero(), cb = Eigen::Vector2d::Zero();
  for (size_t k = 0; k < n; ++k) ca += from[k], cb += to[k];
  ca /= static_cast<double>(n);
  cb /= static_cast<double>(n);
  double sxx = 0.0, sxy = 0.0;
  for (size_t k = 0; k < n; ++k) {
    const Eigen::Vector2d u = from[k] - ca, v = to[k] - cb;
    sxx += u.dot(v);
    sxy += u.x() * v.y() - u.y() * v.x();
  }
  out.angle_rad = std::atan2(sxy, sxx);
  out.shift_m = cb - out.Rotation() * ca;
  double ss = 0.0;
  for (size_t k = 0; k < n; ++k) ss += (out.Apply(from[k]) - to[k]).squaredNorm();
  out.rms_m = std::sqrt(ss / static_cast<double>(n));
  return out;
}

std::optional<GpsFit> FitGeoReferenceToGps(
    const std::vector<GpsFix>& track,
    const std::vector<std::pair<double, Eigen::Vector3d>>& camera_track,
    const Eigen::Vector3d& up_in_world,
    std::string* why) {
  auto fail = [&](const std::string& w) -> std::optional<GpsFit> {
    if (why) *why = w;
    return std::nullopt;
  };
  if (track.empty()) return fail("the GPS track has no fixes");
  if (camera_track.size() < 2) return fail("the recording has fewer than two posed, timed frames");
  constexpr double kEarthRadiusM = 6371008.8;  // as GeoReferenceTrees
  constexpr double kDeg = M_PI / 180.0;
  Eigen::Vector3d e1, e2;
  HorizontalBasis(up_in_world.normalized(), &e1, &e2);
  const double lat0 = track.front().latitude_deg, lon0 = track.front().longitude_deg;
  // Pairs: the camera (x, y along e1, e2) and the fix (east, north of the first fix).
  std::vector<Eigen::Vector2d> from, to;
  for (const GpsFix& f : track) {
    if (f.timestamp_s < camera_track.front().first || f.timestamp_s > camera_track.back().first)
      continue;
    const auto after = std::lower_bound(
        camera_track.begin(),
        camera_track.end(),
        f.timestamp_s,
        [](const std::pair<double, Eigen::Vector3d>& c, double t) { return c.first < t; });
    Eigen::Vector3d p = after->second;
    if (after != camera_track.begin() && after->first > f.timestamp_s) {
      const auto before = after - 1;
      const double s = (f.timestamp_s - before->first) / (after->first - before->first);
      p = before->second + s * (after->second - before->second);
    }
    from.emplace_back(p.dot(e1), p.dot(e2));
    to.emplace_back((f.longitude_deg - lon0) * kDeg * kEarthRadiusM * std::cos(lat0 * kDeg),
                    (f.latitude_deg - lat0) * kDeg * kEarthRadiusM);
  }
  if (from.size() < 3)
    return fail(std::to_string(from.size()) +
                " GPS fixes fall within the recording's time span; 3 or more are needed (are "
                "the fixes on the recording's clock?)");
  double spread = 0.0;  // the fixes' camera positions around their centroid
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : from) centre += p / static_cast<double>(from.size());
  for (const Eigen::Vector2d& p : from) spread = std::max(spread, (p - centre).norm());
  if (2.0 * spread < 5.0)
    return fail("the GPS fixes cover under 5 m of the camera's path: the heading is not fixed");
  const Rigid2d motion = FitRigid2d(from, to);  // (east, north) = R(theta) (x, y) + shift
  const double theta = motion.angle_rad;
  const Eigen::Vector2d shift = motion.shift_m;
  GpsFit fit;
  fit.fixes_used = static_cast<int>(from.size());
  fit.rms_m = motion.rms_m;
  // GeoReferenceTrees: east = x sin h - y cos h, north = x cos h + y sin h, i.e. a turn by
  // 90 degrees - h; its origin is where (x, y) = 0 lands.
  double heading = 90.0 - theta / kDeg;
  heading = std::fmod(std::fmod(heading, 360.0) + 360.0, 360.0);
  fit.geo.heading_deg = heading;
  fit.geo.origin_latitude_deg = lat0 + shift.y() / kEarthRadiusM / kDeg;
  fit.geo.origin_longitude_deg = lon0 + shift.x() / (kEarthRadiusM * std::cos(lat0 * kDeg)) / kDeg;
  return fit;
}

std::vector<std::string> ApplyTags(std::vector<TreeRow>& trees,
                                   const std::string& text,
                                   double radius_m) {
  std::vector<std::string> warnings;
  std::vector<std::string> lines;
  {
    size_t start = 0;
    while (start <= text.size()) {
      size_t end = text.find('\n', start);
      if (end == std::string::npos) end = text.size();
      std::string line = text.substr(start, end - start);
      while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
      while (!line.empty() && line.front() == ' ') line.erase(line.begin());
      if (!line.empty() && line.front() != '#') lines.push_back(line);
      start = end + 1;
    }
  }
  std::vector<TreeRow*> placed;
  for (TreeRow& t : trees)
    if (HasPosition(t)) placed.push_back(&t);
  auto split = [](const std::string& line) {
    std::vector<std::string> cells;
    size_t start = 0;
    while (true) {
      const size_t comma = line.find(',', start);
      cells.push_back(
          line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    for (std::string& c : cells) {
      while (!c.empty() && c.back() == ' ') c.pop_back();
      while (!c.empty() && c.front() == ' ') c.erase(c.begin());
    }
    return cells;
  };
  if (lines.empty()) return {"the tag list is empty"};
  const std::vector<std::string> header = split(lines.front());
  const auto col = [&](const char* name) {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    return -1;
  };
  const int c_tag = col("tag"), c_x = col("x_m"), c_y = col("y_m");
  if (c_tag >= 0 && c_x >= 0 && c_y >= 0) {
    // Tags with positions: each tree takes the nearest.
    std::vector<int> used(lines.size(), 0);
    for (TreeRow* t : placed) {
      int best = -1;
      double best_d = radius_m;
      for (size_t k = 1; k < lines.size(); ++k) {
        const std::vector<std::string> cells = split(lines[k]);
        if (static_cast<int>(cells.size()) <= std::max({c_tag, c_x, c_y})) {
          if (t == placed.front())
            warnings.push_back("tag line " + std::to_string(k + 1) + " has too few columns");
          continue;
        }
        char* end = nullptr;
        const double x = std::strtod(cells[c_x].c_str(), &end);
        const double y = std::strtod(cells[c_y].c_str(), &end);
        const double d = std::hypot(t->position_m[0] - x, t->position_m[1] - y);
        if (d < best_d) best_d = d, best = static_cast<int>(k);
      }
      if (best < 0) {
        warnings.push_back("tree " + t->tree_id + " has no tag within " +
                           std::to_string(radius_m).substr(0, 4) + " m");
        continue;
      }
      t->tag = split(lines[best])[c_tag];
      if (++used[best] == 2) warnings.push_back("tag " + t->tag + " is nearest to two trees");
    }
    return warnings;
  }
  // A list in walking order (a one-column file, with or without a "tag" header).
  size_t first = (header.size() == 1 && header.front() == "tag") ? 1 : 0;
  const size_t n_tags = lines.size() - first;
  if (n_tags != placed.size())
    warnings.push_back(std::to_string(n_tags) + " tags for " + std::to_string(placed.size()) +
                       " trees: tags given in walking order, the " +
                       (n_tags < placed.size() ? "last trees have none" : "last tags are unused"));
  for (size_t k = 0; k < placed.size() && first + k < lines.size(); ++k)
    placed[k]->tag = split(lines[first + k]).front();
  return warnings;
}

SurveyScore ScoreSurvey(const CaptureTruth& truth,
                        const std::vector<TreeRow>& measured_trees,
                        double match_radius_m,
                        const CameraPoseInWorld& truth_from_measured) {
  // The measured positions in the truth's frame.
  std::vector<TreeRow> trees = measured_trees;
  for (TreeRow& t : trees)
    if (HasPosition(t)) {
      const Eigen::Vector3d p =
          truth_from_measured.rotation *
              Eigen::Vector3d(t.position_m[0], t.position_m[1], t.position_m[2]) +
          truth_from_measured.position_m;
      t.position_m = {p.x(), p.y(), p.z()};
    }
  SurveyScore s;
  std::map<TreeId, int> frames_seen;
  for (const FrameTruth& f : truth.frames)
    for (const TreeId& id : f.tree_ids) ++frames_seen[id];
  std::vector<const TreeTruth*> expected;
  for (const TreeTruth& t : truth.trees)
    if (frames_seen[t.tree_id] >= 3 && std::isfinite(t.dbh_centre_m[0])) expected.push_back(&t);
  s.truth_trees = static_cast<int>(expected.size());
  std::map<const TreeTruth*, const TreeRow*> found;
  std::vector<std::pair<const TreeRow*, const TreeTruth*>> pairs;  // in the survey's order
  double pos_sum = 0.0, dbh_sum = 0.0, dbh_tape_sum = 0.0, out_sum = 0.0, med_sum = 0.0,
         out_cal_sum = 0.0;
  for (const TreeRow& t : trees) {
    if (!HasPosition(t) || t.position_frame == "camera") continue;
    ++s.measured;
    const TreeTruth* best = nullptr;
    double best_d = match_radius_m;
    for (const TreeTruth& tt : truth.trees) {
      if (!std::isfinite(tt.dbh_centre_m[0])) continue;
      const double d =
          std::hypot(t.position_m[0] - tt.dbh_centre_m[0], t.position_m[1] - tt.dbh_centre_m[1]);
      if (d < best_d) best_d = d, best = &tt;
    }
    if (!best) {
      ++s.extra;
      continue;
    }
    if (found.count(best)) {
      ++s.duplicates;
      continue;
    }
    found[best] = &t;
    pairs.emplace_back(&t, best);
    pos_sum += best_d;
    s.position_max_m = std::max(s.position_max_m, best_d);
    const double dbh = t.diameter_cm[1].value;
    if (std::isfinite(dbh)) {
      ++s.n_dbh;
      dbh_sum += std::abs(dbh - best->dbh_cm);
      if (std::isfinite(best->tape_cm[1])) dbh_tape_sum += std::abs(dbh - best->tape_cm[1]);
    }
    if (std::isfinite(t.outline_cm[1]) && std::isfinite(best->tape_cm[1]) && std::isfinite(dbh)) {
      ++s.n_outline;
      out_sum += std::abs(t.outline_cm[1] - best->tape_cm[1]);
      out_cal_sum += std::abs(t.outline_cm[1] - best->dbh_cm);
      med_sum += std::abs(dbh - best->tape_cm[1]);
    }
  }
  for (const TreeTruth* t : expected) {
    const auto f = found.find(t);
    if (f != found.end())
      ++s.matched;
    else
      ++s.missed;
    if (t->fork_group == 0) continue;
    ++s.truth_forked;
    if (f != found.end() && f->second->forked) ++s.forked_flagged;
  }
  for (const auto& [t, row] : found)
    if (row->forked && t->fork_group == 0) ++s.false_forks;
  // Walking order: the truth numbers its trees in walking order; the survey's numbers must
  // rise with them.
  for (size_t k = 1; k < pairs.size(); ++k) {
    const auto num = [](const TreeId& id) { return std::atof(id.c_str()); };
    if (num(pairs[k].second->tree_id) < num(pairs[k - 1].second->tree_id)) s.in_order = false;
  }
  if (!pairs.empty()) s.position_mean_m = pos_sum / pairs.size();
  if (s.n_dbh > 0) {
    s.dbh_mae_cm = dbh_sum / s.n_dbh;
    s.dbh_tape_mae_cm = dbh_tape_sum / s.n_dbh;
  }
  if (s.n_outline > 0) {
    s.outline_tape_mae_cm = out_sum / s.n_outline;
    s.outline_caliper_mae_cm = out_cal_sum / s.n_outline;
    s.median_tape_mae_cm = med_sum / s.n_outline;
  }
  // Spacing: each matched tree to its nearest matched neighbour in the same true row.
  double sp_sum = 0.0;
  for (size_t a = 0; a < pairs.size(); ++a) {
    const TreeTruth* ta = pairs[a].second;
    size_t nb = pairs.size();
    double nd = 1e9;
    for (size_t b = 0; b < pairs.size(); ++b) {
      const TreeTruth* tb = pairs[b].second;
      if (b == a || tb->row != ta->row) continue;
      const double d = std::hypot(ta->dbh_centre_m[0] - tb->dbh_centre_m[0],
                                  ta->dbh_centre_m[1] - tb->dbh_centre_m[1]);
      if (d < nd) nd = d, nb = b;
    }
    if (nb == pairs.size() || nb < a) continue;  // each pair once
    const TreeRow* ma = pairs[a].first;
    const TreeRow* mb = pairs[nb].first;
    const double measured =
        std::hypot(ma->position_m[0] - mb->position_m[0], ma->position_m[1] - mb->position_m[1]);
    sp_sum += std::abs(measured - nd);
    ++s.n_spacings;
  }
  if (s.n_spacings > 0) s.spacing_mae_m = sp_sum / s.n_spacings;
  return s;
}

CameraPoseInWorld AlignSurveyToTruth(const std::vector<TreeRow>& trees,
                                     const CaptureTruth& truth,
                                     const CameraPoseInWorld& start) {
  std::vector<Eigen::Vector2d> from, to;
  for (const TreeRow& t : trees) {
    if (!std::isfinite(t.position_m[0])) continue;
    const Eigen::Vector3d p =
        start.rotation * Eigen::Vector3d(t.position_m[0], t.position_m[1], t.position_m[2]) +
        start.position_m;
    from.emplace_back(p.x(), p.y());
  }
  for (const TreeTruth& t : truth.trees)
    if (std::isfinite(t.dbh_centre_m[0])) to.emplace_back(t.dbh_centre_m[0], t.dbh_centre_m[1]);
  Rigid2d motion;
  for (int it = 0; it < 40; ++it) {
    const double radius = std::max(0.5, 3.0 - 0.1 * it);
    std::vector<Eigen::Vector2d> a, b;  // each measured tree and its nearest true one
    for (const Eigen::Vector2d& f : from) {
      const Eigen::Vector2d p = motion.Apply(f);
      const Eigen::Vector2d* best = nullptr;
      double best_d = radius;
      for (const Eigen::Vector2d& q : to)
        if ((q - p).norm() < best_d) best_d = (q - p).norm(), best = &q;
      if (best) a.push_back(f), b.push_back(*best);
    }
    if (a.size() < 2) break;
    motion = FitRigid2d(a, b);
  }
  const Eigen::Matrix2d r = motion.Rotation();
  const Eigen::Vector2d shift = motion.shift_m;
  CameraPoseInWorld align;
  align.rotation.topLeftCorner<2, 2>() = r;
  align.position_m.head<2>() = shift;
  CameraPoseInWorld out;
  out.rotation = align.rotation * start.rotation;
  out.position_m = align.rotation * start.position_m + align.position_m;
  return out;
}

SurveyScore ScoreSurveyPiecewise(const CaptureTruth& truth,
                                 const std::vector<TreeRow>& trees,
                                 const CameraPoseInWorld& start,
                                 int run_trees,
                                 double match_radius_m) {
  // Each run's trees placed on the truth by the run's own motion, then scored as one survey.
  std::vector<TreeRow> placed;
  for (const TreeRow& t : trees)
    if (HasPosition(t)) placed.push_back(t);
  const size_t run = static_cast<size_t>(std::max(2, run_trees));
  CameraPoseInWorld align = start;  // each run starts from the run before it: the drift is slow
  for (size_t first = 0; first < placed.size(); first += run) {
    const auto begin = placed.begin() + static_cast<std::ptrdiff_t>(first);
    const auto end =
        placed.begin() + static_cast<std::ptrdiff_t>(std::min(placed.size(), first + run));
    align = AlignSurveyToTruth(std::vector<TreeRow>(begin, end), truth, align);
    for (auto t = begin; t != end; ++t) {
      const Eigen::Vector3d p =
          align.rotation * Eigen::Vector3d(t->position_m[0], t->position_m[1], t->position_m[2]) +
          align.position_m;
      t->position_m = {p.x(), p.y(), p.z()};
    }
  }
  return ScoreSurvey(truth, placed, match_radius_m);
}

}  // namespace forsense3d
