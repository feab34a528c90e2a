// The chord model of a circular stem section and its lookup table (seed 001, section 2.4).
//
// Camera at O, circle of diameter d; tangent rays OA, OB; chord AB of length l at depth p = |OD|
// (D the foot of the perpendicular from O to AB). A band of the trunk gives the mean depth p~ of
// its visible arc points and (through its width) l~ = p~ l / p (Eq. 22); the initial estimate is
// d~ = (l~ / (2 p~)) sqrt(l~^2 + 4 p~^2) (Eq. 23). The LUT maps (d~, p~) back to d.
//
// All lengths here are in centimetres, as in the paper's Table 1.
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace forsense3d {

/// How the visible arc is sampled when computing its mean depth p~ from (d, p).
enum class ChordModel {
  kPaper,     ///< uniformly along the chord coordinate, arc depth above it (seed 001, Eq. 21)
  kRayExact,  ///< by rays from O uniform in the tangent of their angle, as a camera's pixels do
};
const char* ToString(ChordModel model);
/// "paper" or "ray"; throws std::invalid_argument otherwise.
ChordModel ParseChordModel(const std::string& name);

/// Eq. (19): d = (l / (2p)) sqrt(l^2 + 4 p^2).
double ChordDiameter(double l, double p);
/// Distance from O to the circle centre: (p + sqrt(p^2 + d^2)) / 2.
double CentreDistance(double d, double p);
/// Mean depth p~ of the visible arc for a circle (d, p) under `model` (Eq. 21 for kPaper;
/// a closed-form integral over rays for kRayExact, see docs/measurement.md).
double MeanArcDepth(double d, double p, ChordModel model);

/// The forward map (d, p) -> (d~, p~) of Eqs. (19), (21)-(23).
struct ChordObservation {
  double d_tilde = 0.0;
  double p_tilde = 0.0;
};
ChordObservation ForwardChord(double d, double p, ChordModel model);

/// Exact inversion (d~, p~) -> (d, p): d~ / p~ fixes the angular half-width T = l / (2p) through
/// d~ = 2 p~ T sqrt(1 + T^2); the ratio p~ / p depends on T alone; then d = d~ p / p~.
ChordObservation InvertChordExact(double d_tilde, double p_tilde, ChordModel model);

struct ChordLutParams {
  ChordModel model = ChordModel::kRayExact;
  double d_min_cm = 3.0;  ///< range of true diameters sampled
  double d_max_cm = 200.0;
  double p_min_cm = 10.0;  ///< range of true chord depths sampled
  double p_max_cm = 1000.0;
  int m1 = 996;        ///< samples of d (seed 001)
  int n1 = 4996;       ///< samples of p
  int m2 = 500;        ///< LUT rows (d~)
  int n2 = 1000;       ///< LUT columns (p~)
  void Check() const;  ///< throws std::invalid_argument naming the bad field
};

struct ChordLutQuery {
  bool in_range = false;  ///< false: (d~, p~) lies outside the tabulated domain
  double d_cm = 0.0;
};

/// The precomputed LUT from (d~, p~) to d: forward samples on an m1 x n1 grid of (d, p),
/// barycentric interpolation of d onto an m2 x n2 grid of (d~, p~), bilinear lookup.
class ChordLut {
 public:
  static ChordLut Build(const ChordLutParams& params = {});
  /// The LUT for `model` with default ranges, built once per process (and, after
  /// EnableDiskCache, loaded from or saved to the cache folder).
  static const ChordLut& Default(ChordModel model);
  /// Makes Default() keep its tables in `dir` (created when missing). Call before the first
  /// Default(); an unreadable or mismatching cache file is rebuilt and replaced.
  static void EnableDiskCache(const std::string& dir);

  /// Binary file with the parameters and the table; Load returns false when the file is
  /// missing, malformed or made with other parameters.
  void Save(const std::string& path) const;
  static bool Load(const std::string& path, const ChordLutParams& params, ChordLut* out);

  ChordLutQuery Query(double d_tilde_cm, double p_tilde_cm) const;
  const ChordLutParams& params() const { return params_; }
  double d_tilde_min() const { return dt_min_; }
  double d_tilde_max() const { return dt_max_; }
  double p_tilde_min() const { return pt_min_; }
  double p_tilde_max() const { return pt_max_; }
  /// Value stored at node (i, j); NaN where the node is outside the forward map's image.
  double Node(int i, int j) const { return table_[static_cast<size_t>(i) * params_.n2 + j]; }

 private:
  ChordLutParams params_;
  double dt_min_ = 0.0, dt_max_ = 0.0, pt_min_ = 0.0, pt_max_ = 0.0;
  std::vector<float> table_;
};

}  // namespace forsense3d
