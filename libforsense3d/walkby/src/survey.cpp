#include "forsense3d/walkby/survey.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>

#include "forsense3d/core/robust_stats.hpp"
#include "forsense3d/io/text.hpp"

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

/// The placed trees' positions on the ground, in a horizontal basis (e1, e2) of the position
/// frame, and their heights.
struct PlacedTrees {
  Eigen::Vector3d up, e1, e2;
  std::vector<size_t> index;  ///< into the trees
  std::vector<Eigen::Vector2d> xy;
  std::vector<double> heights;
  Eigen::Vector3d World(const Eigen::Vector2d& at, double h) const {
    return at.x() * e1 + at.y() * e2 + h * up;
  }
};

PlacedTrees PlacedOf(const std::vector<TreeRow>& trees, const Eigen::Vector3d& up_in_world) {
  PlacedTrees p;
  p.up = up_in_world.normalized();
  HorizontalBasis(p.up, &p.e1, &p.e2);
  for (size_t i = 0; i < trees.size(); ++i) {
    if (!trees[i].HasPosition()) continue;
    const Eigen::Vector3d q(trees[i].position_m[0], trees[i].position_m[1], trees[i].position_m[2]);
    p.index.push_back(i);
    p.xy.emplace_back(q.dot(p.e1), q.dot(p.e2));
    p.heights.push_back(q.dot(p.up));
  }
  return p;
}

/// The walking direction: the principal direction of the positions (rows run along it),
/// pointing from the first tree (in the survey's numbering) on.
Eigen::Vector2d WalkingDirection(const std::vector<Eigen::Vector2d>& xy) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : xy) mean += p / xy.size();
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const Eigen::Vector2d& p : xy) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  Eigen::Vector2d along = eig.eigenvectors().col(1);
  if ((xy.back() - xy.front()).dot(along) < 0.0) along = -along;
  return along;
}

/// Rows: the placed trees (indices into PlacedTrees) sorted by their offset across the walk,
/// split where offsets part by more than the row width; each row along the walk.
std::vector<std::vector<size_t>> PlantedRowsOf(const std::vector<Eigen::Vector2d>& xy,
                                               const Eigen::Vector2d& along,
                                               double row_width_m) {
  const Eigen::Vector2d across(-along.y(), along.x());
  std::vector<size_t> order(xy.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return xy[a].dot(across) < xy[b].dot(across);
  });
  std::vector<std::vector<size_t>> rows(1);
  for (size_t k = 0; k < order.size(); ++k) {
    if (k > 0 && xy[order[k]].dot(across) - xy[order[k - 1]].dot(across) > row_width_m)
      rows.emplace_back();
    rows.back().push_back(order[k]);
  }
  for (std::vector<size_t>& members : rows)
    std::sort(members.begin(), members.end(), [&](size_t a, size_t b) {
      return xy[a].dot(along) < xy[b].dot(along);
    });
  return rows;
}

/// Gaps: where neighbours stand much farther apart than the row's spacing, the positions the
/// missing trees should stand at.
void AddGaps(const PlacedTrees& p,
             const std::vector<size_t>& members,
             const std::vector<double>& spacings,
             double gap_factor,
             PlantedRow* row) {
  if (spacings.size() < 2 || !(row->spacing_m > 0.0)) return;
  for (size_t k = 1; k < members.size(); ++k) {
    const double s = spacings[k - 1];
    if (s <= gap_factor * row->spacing_m) continue;
    const int missing = std::max(1, static_cast<int>(std::lround(s / row->spacing_m)) - 1);
    const Eigen::Vector2d a = p.xy[members[k - 1]], b = p.xy[members[k]];
    for (int g = 1; g <= missing; ++g) {
      const Eigen::Vector2d at = a + (b - a) * (static_cast<double>(g) / (missing + 1));
      const double h = 0.5 * (p.heights[members[k - 1]] + p.heights[members[k]]);
      const Eigen::Vector3d w = p.World(at, h);
      row->gaps_m.push_back({w.x(), w.y(), w.z()});
    }
  }
}

/// Row `number`'s stems, DBH, basal area, forks, spacing and gaps; its trees take its number.
PlantedRow RowOf(const PlacedTrees& p,
                 const std::vector<size_t>& members,
                 int number,
                 const Eigen::Vector2d& along,
                 double gap_factor,
                 std::vector<TreeRow>& trees) {
  PlantedRow row;
  row.number = number;
  row.stems = static_cast<int>(members.size());
  double row_d2 = 0.0;
  for (size_t m : members) {
    trees[p.index[m]].planted_row = row.number;
    const double d = DbhOf(trees[p.index[m]]);
    if (!std::isfinite(d)) continue;
    ++row.stems_with_dbh;
    row_d2 += d * d;
    row.basal_area_m2 += M_PI / 4.0 * (d / 100.0) * (d / 100.0);
  }
  if (row.stems_with_dbh > 0) row.qmd_cm = std::sqrt(row_d2 / row.stems_with_dbh);
  CountForks(
      trees, members, [&](size_t m) { return p.index[m]; }, &row.forked_stems, &row.forked_trees);
  std::vector<double> spacings;
  for (size_t k = 1; k < members.size(); ++k)
    spacings.push_back((p.xy[members[k]] - p.xy[members[k - 1]]).dot(along));
  if (!spacings.empty()) row.spacing_m = MedianOfFinite(spacings);
  AddGaps(p, members, spacings, gap_factor, &row);
  return row;
}

}  // namespace

SurveyStats ComputeSurveyStats(std::vector<TreeRow>& trees,
                               const Eigen::Vector3d& up_in_world,
                               const SurveyParams& params) {
  params.Check();
  SurveyStats out;
  const PlacedTrees placed = PlacedOf(trees, up_in_world);
  out.stems = static_cast<int>(placed.index.size());
  out.area_ha = params.area_ha;
  if (!placed.index.empty()) out.position_frame = trees[placed.index.front()].position_frame;
  double sum_d2 = 0.0;
  for (size_t i : placed.index) {
    const double d = DbhOf(trees[i]);
    if (!std::isfinite(d)) continue;
    ++out.stems_with_dbh;
    sum_d2 += d * d;
    out.basal_area_m2 += M_PI / 4.0 * (d / 100.0) * (d / 100.0);
  }
  if (out.stems_with_dbh > 0) out.qmd_cm = std::sqrt(sum_d2 / out.stems_with_dbh);
  CountForks(
      trees, placed.index, [](size_t i) { return i; }, &out.forked_stems, &out.forked_trees);
  if (std::isfinite(params.area_ha)) {
    out.stems_per_ha = out.stems / params.area_ha;
    out.basal_area_m2_per_ha = out.basal_area_m2 / params.area_ha;
  }
  if (placed.index.size() < 2) return out;
  const Eigen::Vector2d along = WalkingDirection(placed.xy);
  // Rows numbered by their offset across the walk, from its right-hand side to its left.
  const std::vector<std::vector<size_t>> rows = PlantedRowsOf(placed.xy, along, params.row_width_m);
  for (size_t r = 0; r < rows.size(); ++r)
    out.planted_rows.push_back(
        RowOf(placed, rows[r], static_cast<int>(r) + 1, along, params.gap_factor, trees));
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
    if (!t.HasPosition()) continue;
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
  const std::vector<std::vector<std::string>> records = ParseCsv(csv_text);
  if (records.empty()) throw std::invalid_argument("GPS track: empty (no header)");
  int t_col = -1, lat_col = -1, lon_col = -1;
  for (int k = 0; k < static_cast<int>(records[0].size()); ++k) {
    const std::string name = Trim(records[0][k]);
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
    if (ok) {
      const std::optional<double> t = ParseNumber(c[t_col]), lat = ParseNumber(c[lat_col]),
                                  lon = ParseNumber(c[lon_col]);
      ok = t && lat && lon;
      if (ok) f.timestamp_s = *t, f.latitude_deg = *lat, f.longitude_deg = *lon;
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
  // The file's CSV records, each field trimmed; blank lines and lines starting with # left out.
  std::vector<std::vector<std::string>> lines;
  for (std::vector<std::string>& record : ParseCsv(text)) {
    for (std::string& field : record) field = Trim(field);
    if (record.front().rfind('#', 0) == 0) continue;
    if (record.size() == 1 && record.front().empty()) continue;
    lines.push_back(std::move(record));
  }
  std::vector<TreeRow*> placed;
  for (TreeRow& t : trees)
    if (t.HasPosition()) placed.push_back(&t);
  if (lines.empty()) return {"the tag list is empty"};
  const std::vector<std::string>& header = lines.front();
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
        const std::vector<std::string>& cells = lines[k];
        if (static_cast<int>(cells.size()) <= std::max({c_tag, c_x, c_y})) {
          if (t == placed.front())
            warnings.push_back("tag line " + std::to_string(k + 1) + " has too few columns");
          continue;
        }
        const std::optional<double> x = ParseNumber(cells[c_x]), y = ParseNumber(cells[c_y]);
        if (!x || !y) {
          if (t == placed.front())
            warnings.push_back("tag line " + std::to_string(k + 1) +
                               ": x_m or y_m is not a number");
          continue;
        }
        const double d = std::hypot(t->position_m[0] - *x, t->position_m[1] - *y);
        if (d < best_d) best_d = d, best = static_cast<int>(k);
      }
      if (best < 0) {
        warnings.push_back("tree " + t->tree_id + " has no tag within " +
                           std::to_string(radius_m).substr(0, 4) + " m");
        continue;
      }
      t->tag = lines[best][c_tag];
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
    placed[k]->tag = lines[first + k].front();
  return warnings;
}

}  // namespace forsense3d
