// Walk-by surveys scored against a synthetic truth: the measured trees matched to the true
// ones, their positions, diameters, order, spacing and forks; the survey placed on the truth
// where its poses were estimated (evaluation, not measuring: the generator's truth.json).
#pragma once

#include <vector>

#include "forsense3d/core/camera.hpp"
#include "forsense3d/io/truth.hpp"
#include "forsense3d/results/results.hpp"

namespace forsense3d {

/// The survey scored against a synthetic truth (truth.json with dbh_centre_m): each measured
/// tree matched to the nearest true tree within `match_radius_m` at breast height.
struct SurveyScore {
  int truth_trees = 0;   ///< trees the truth's frames show in 3 frames or more
  int measured = 0;      ///< point-cloud trees with a position
  int matched = 0;       ///< true trees found once
  int missed = 0;        ///< true trees found by no measured tree
  int duplicates = 0;    ///< measured trees matched to a true tree another already matched
  int extra = 0;         ///< measured trees matched to no true tree
  bool in_order = true;  ///< the measured numbers follow the true walking order
  int n_dbh = 0;
  double dbh_mae_cm = 0.0;       ///< per-frame median DBH against the calipers
  double dbh_tape_mae_cm = 0.0;  ///< per-frame median DBH against the tape
  int n_outline = 0;
  double outline_tape_mae_cm = 0.0;     ///< fused outline against the tape
  double outline_caliper_mae_cm = 0.0;  ///< fused outline against the calipers
  double median_tape_mae_cm = 0.0;      ///< per-frame median against the tape, same trees
  double position_mean_m = 0.0, position_max_m = 0.0;  ///< horizontal, at breast height
  /// Neighbouring matched trees' distance apart, measured against true (mean |error|).
  double spacing_mae_m = 0.0;
  int n_spacings = 0;
  /// Forks: the expected true stems of forked trees (TreeTruth::fork_group), those of them
  /// found and flagged forked, and the found trees flagged forked whose true tree is not.
  int truth_forked = 0;
  int forked_flagged = 0;
  int false_forks = 0;
};
/// `truth_from_measured` turns the measured positions into the truth's frame (a recording
/// written in another world, such as a Stray Scanner folder's y-up one: StrayWriteResult; or
/// poses estimated from the depth frames, whose world is the first frame's camera).
SurveyScore ScoreSurvey(const CaptureTruth& truth,
                        const std::vector<TreeRow>& trees,
                        double match_radius_m = 0.5,
                        const CameraPoseInWorld& truth_from_measured = {});

/// The survey's trees placed on the truth's, for scoring a survey on poses estimated from the
/// depth frames (whose start the depth cannot place): the rigid motion about the vertical (z)
/// that brings the measured breast-height positions, turned by `start` first (the truth's pose
/// of the first frame), onto the nearest true trees, by a 2D ICP whose match radius shrinks
/// from 3 m to 0.5 m (FitRigid2d). `start` itself where fewer than two trees match.
CameraPoseInWorld AlignSurveyToTruth(const std::vector<TreeRow>& trees,
                                     const CaptureTruth& truth,
                                     const CameraPoseInWorld& start);

/// A long survey on estimated poses scored piecewise: its trees, in their order, in runs of
/// `run_trees`, each run placed on the truth by its own AlignSurveyToTruth started from the run
/// before it's (one rigid motion cannot fit a path bent by the heading's drift; the first run
/// starts from `start`); the trees so placed are then scored by ScoreSurvey.
SurveyScore ScoreSurveyPiecewise(const CaptureTruth& truth,
                                 const std::vector<TreeRow>& trees,
                                 const CameraPoseInWorld& start,
                                 int run_trees = 16,
                                 double match_radius_m = 0.5);

}  // namespace forsense3d
