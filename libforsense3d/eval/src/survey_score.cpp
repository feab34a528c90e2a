#include "forsense3d/eval/survey_score.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <utility>

#include "forsense3d/walkby/survey.hpp"

namespace forsense3d {

namespace {

/// The trees with their positions moved into the truth's frame.
std::vector<TreeRow> InTruthFrame(const std::vector<TreeRow>& measured_trees,
                                  const CameraPoseInWorld& truth_from_measured) {
  std::vector<TreeRow> trees = measured_trees;
  for (TreeRow& t : trees)
    if (t.HasPosition()) {
      const Eigen::Vector3d p =
          truth_from_measured.rotation *
              Eigen::Vector3d(t.position_m[0], t.position_m[1], t.position_m[2]) +
          truth_from_measured.position_m;
      t.position_m = {p.x(), p.y(), p.z()};
    }
  return trees;
}

/// The true trees a survey should find: seen in 3 frames or more, with a position.
std::vector<const TreeTruth*> ExpectedTrees(const CaptureTruth& truth) {
  std::map<TreeId, int> frames_seen;
  for (const FrameTruth& f : truth.frames)
    for (const TreeId& id : f.tree_ids) ++frames_seen[id];
  std::vector<const TreeTruth*> expected;
  for (const TreeTruth& t : truth.trees)
    if (frames_seen[t.tree_id] >= 3 && std::isfinite(t.dbh_centre_m[0])) expected.push_back(&t);
  return expected;
}

/// The survey's trees matched to the true ones, nearest within the radius, and their errors.
struct SurveyMatches {
  std::map<const TreeTruth*, const TreeRow*> found;
  std::vector<std::pair<const TreeRow*, const TreeTruth*>> pairs;  // in the survey's order
  double pos_sum = 0.0, dbh_sum = 0.0, dbh_tape_sum = 0.0, out_sum = 0.0, med_sum = 0.0,
         out_cal_sum = 0.0;
};

/// The true tree nearest `t` within `radius_m`; none otherwise. `*d`: its distance.
const TreeTruth* NearestTrueTree(const CaptureTruth& truth,
                                 const TreeRow& t,
                                 double radius_m,
                                 double* d) {
  const TreeTruth* best = nullptr;
  *d = radius_m;
  for (const TreeTruth& tt : truth.trees) {
    if (!std::isfinite(tt.dbh_centre_m[0])) continue;
    const double dt =
        std::hypot(t.position_m[0] - tt.dbh_centre_m[0], t.position_m[1] - tt.dbh_centre_m[1]);
    if (dt < *d) *d = dt, best = &tt;
  }
  return best;
}

SurveyMatches MatchTrees(const CaptureTruth& truth,
                         const std::vector<TreeRow>& trees,
                         double match_radius_m,
                         SurveyScore* s) {
  SurveyMatches mt;
  for (const TreeRow& t : trees) {
    if (!t.HasPosition() || t.position_frame == PositionFrame::kCamera) continue;
    ++s->measured;
    double best_d = 0.0;
    const TreeTruth* best = NearestTrueTree(truth, t, match_radius_m, &best_d);
    if (!best) {
      ++s->extra;
      continue;
    }
    if (mt.found.count(best)) {
      ++s->duplicates;
      continue;
    }
    mt.found[best] = &t;
    mt.pairs.emplace_back(&t, best);
    mt.pos_sum += best_d;
    s->position_max_m = std::max(s->position_max_m, best_d);
    const double dbh = t.diameter_cm[1].value;
    if (std::isfinite(dbh)) {
      ++s->n_dbh;
      mt.dbh_sum += std::abs(dbh - best->dbh_cm);
      if (std::isfinite(best->tape_cm[1])) mt.dbh_tape_sum += std::abs(dbh - best->tape_cm[1]);
    }
    if (std::isfinite(t.outline_cm[1]) && std::isfinite(best->tape_cm[1]) && std::isfinite(dbh)) {
      ++s->n_outline;
      mt.out_sum += std::abs(t.outline_cm[1] - best->tape_cm[1]);
      mt.out_cal_sum += std::abs(t.outline_cm[1] - best->dbh_cm);
      mt.med_sum += std::abs(dbh - best->tape_cm[1]);
    }
  }
  return mt;
}

/// Matched, missed and forked counts over the expected trees; trees flagged forked that are not.
void CountFound(const std::vector<const TreeTruth*>& expected,
                const SurveyMatches& mt,
                SurveyScore* s) {
  for (const TreeTruth* t : expected) {
    const auto f = mt.found.find(t);
    if (f != mt.found.end())
      ++s->matched;
    else
      ++s->missed;
    if (t->fork_group == 0) continue;
    ++s->truth_forked;
    if (f != mt.found.end() && f->second->forked) ++s->forked_flagged;
  }
  for (const auto& [t, row] : mt.found)
    if (row->forked && t->fork_group == 0) ++s->false_forks;
}

/// Spacing: each matched tree to its nearest matched neighbour in the same true row; the sum
/// of the measured spacings' errors.
double SpacingErrorSum(const SurveyMatches& mt, SurveyScore* s) {
  const auto& pairs = mt.pairs;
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
    ++s->n_spacings;
  }
  return sp_sum;
}

}  // namespace

SurveyScore ScoreSurvey(const CaptureTruth& truth,
                        const std::vector<TreeRow>& measured_trees,
                        double match_radius_m,
                        const CameraPoseInWorld& truth_from_measured) {
  const std::vector<TreeRow> trees = InTruthFrame(measured_trees, truth_from_measured);
  SurveyScore s;
  const std::vector<const TreeTruth*> expected = ExpectedTrees(truth);
  s.truth_trees = static_cast<int>(expected.size());
  const SurveyMatches mt = MatchTrees(truth, trees, match_radius_m, &s);
  CountFound(expected, mt, &s);
  // Walking order: the truth numbers its trees in walking order; the survey's numbers must
  // rise with them.
  const auto num = [](const TreeId& id) { return std::atof(id.c_str()); };
  for (size_t k = 1; k < mt.pairs.size(); ++k)
    if (num(mt.pairs[k].second->tree_id) < num(mt.pairs[k - 1].second->tree_id)) s.in_order = false;
  if (!mt.pairs.empty()) s.position_mean_m = mt.pos_sum / static_cast<double>(mt.pairs.size());
  if (s.n_dbh > 0) {
    s.dbh_mae_cm = mt.dbh_sum / s.n_dbh;
    s.dbh_tape_mae_cm = mt.dbh_tape_sum / s.n_dbh;
  }
  if (s.n_outline > 0) {
    s.outline_tape_mae_cm = mt.out_sum / s.n_outline;
    s.outline_caliper_mae_cm = mt.out_cal_sum / s.n_outline;
    s.median_tape_mae_cm = mt.med_sum / s.n_outline;
  }
  const double sp_sum = SpacingErrorSum(mt, &s);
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
    if (t.HasPosition()) placed.push_back(t);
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
