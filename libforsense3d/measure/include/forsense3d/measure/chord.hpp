// The chord model of a circular stem section and its lookup table (Xiang, Fei and Zhang,
// "Single Shot High-Accuracy Diameter at Breast Height Measurement with Smartphone Embedded
// Sensors", Sensors 2025, 25, 5060, section 2.4).
//
// Camera at O, circle of diameter d; tangent rays OA, OB; chord AB of length l at depth p = |OD|
// (D the foot of the perpendicular from O to AB). A band of the trunk gives the mean depth p~ of
// its visible arc points and (through its width) l~ = p~ l / p (Eq. 22); the initial estimate is
// d~ = (l~ / (2 p~)) sqrt(l~^2 + 4 p~^2) (Eq. 23). The LUT maps (d~, p~) back to d.
//
// The model and the LUT take centimetres, as the paper's Table 1 does; SolveChord takes and
// gives metres.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace forsense3d {

/// How the visible arc is sampled when computing its mean depth p~ from (d, p).
enum class ChordModel {
  kPaper,  ///< uniformly along the chord coordinate, arc depth above it (Xiang et al. 2025, Eq. 21)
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
  int m1 = 996;        ///< samples of d (Xiang et al. 2025)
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
  /// The LUT for `model` with default ranges, made once per process: loaded from `cache_dir`
  /// where it holds one made with the same parameters, else built (and saved there, when
  /// `cache_dir` is given; an unreadable or mismatching file is rebuilt and replaced). The first
  /// call for a model decides; later calls return the same table.
  static const ChordLut& Default(ChordModel model, const std::string& cache_dir = "");
  /// Where the command line keeps the LUTs between runs: $FORSENSE3D_CACHE_DIR, else
  /// $XDG_CACHE_HOME/forsense3d, else $HOME/.cache/forsense3d; empty when none is set.
  static std::string DefaultCacheDir();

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

/// The chord solution of one section's arc: Eqs. (20)-(23) of Xiang et al. 2025 and the LUT.
struct ChordSolution {
  bool in_range = false;            ///< (d~, p~) lies inside the LUT's domain
  double mean_chord_depth_m = 0.0;  ///< p~ (Eq. 20): mean depth of the arc points used
  double initial_diameter_m = 0.0;  ///< d~ (Eq. 23), from l~ = p~ x width (Eq. 22)
  double diameter_m = 0.0;          ///< d from the LUT; 0 out of its range
  double chord_depth_m = 0.0;       ///< p = p~ d / d~, the depth of the chord AB (p~ out of range)
  double centre_distance_m = 0.0;   ///< camera to the circle's centre (0 out of range)
};

/// Solves the chord of the arc points (x, z) in the section turned to its centre bearing,
/// the points with `keep` set (all when null), for the angular width `width_tan` (the chord
/// AB over its depth, tan b_B - tan b_A).
ChordSolution SolveChord(const std::vector<Eigen::Vector2d>& points_in_section_m,
                         const std::vector<uint8_t>* keep,
                         double width_tan,
                         const ChordLut& lut);

}  // namespace forsense3d
