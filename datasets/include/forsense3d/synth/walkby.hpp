// Synthetic walk-by surveys (`forsense3d synth --walkby`): one or two planted rows of trees and
// a surveyor walking past them with a hand-held depth camera, as a single scene of many stems.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "forsense3d/synth/scene.hpp"

namespace forsense3d::synth {

struct WalkbyParams {
  std::string name = "walkby";
  uint64_t seed = 2027;
  std::string sensor = "d455-848x480";  ///< a name from synth/sensors.hpp
  bool portrait = true;
  int rows = 1;                ///< planted rows, parallel to the walk (1 or 2)
  int positions_per_row = 10;  ///< planting positions of each row
  double min_spacing_m = 2.0;  ///< each row's spacing is drawn in [min, max]
  double max_spacing_m = 4.0;
  double row_spacing_m = 3.0;  ///< between the rows (the second behind the first)
  double gap_fraction = 0.1;   ///< chance a planting position is empty (never the row's ends)
  /// Chance a planting position holds a forked tree (never the row's ends): two stems from
  /// one base, parting at 0.4-1.0 m (below breast height, so each is measured as a tree).
  double fork_fraction = 0.0;
  double min_distance_m = 1.5;  ///< surveyor to the first row, drawn in [min, max] per walk
  double max_distance_m = 4.0;
  double speed_m_s = 1.2;
  double fps = 30.0;
  double max_ovality = 0.12;  ///< (D_max - D_min) / D_mean of a section, drawn in [0, max]
  double max_bark_m = 0.005;  ///< bark ridge relief, drawn in [0.5 mm, max]
  bool vegetation = true;     ///< undergrowth at the stems' feet and bushes along the rows
  double jitter_deg = 1.0;    ///< hand wobble (WalkSpec)
  double bob_m = 0.02;
  void Check() const;  ///< throws std::invalid_argument naming the bad field
};

/// The walk-by as one scene. Rows run along +x from x = 0, the first at y = 0 and the second
/// at y = row_spacing_m (its positions offset by half a spacing, so that its trees show
/// between the first row's and pass behind them as the surveyor walks); planting positions
/// jitter by 10 cm. Stems follow a two-species size mix (a larger, rougher-barked one and a
/// smaller, smoother one), with elliptical sections up to max_ovality at a random azimuth,
/// bark ridges, lean up to 3 degrees and some bows. The surveyor walks along -y = distance at
/// speed_m_s in +x, the camera at 1.3-1.5 m looking across the rows (heading within 8 degrees
/// of +y), from before the first tree enters the view until the last has left it, with hand
/// wobble and bobbing. Trees are numbered in walking order (by the x of their axes at breast
/// height, where a survey places them); empty positions are the
/// scene's gaps. A forked position's two stems (ForkStems) are two trees of one fork group.
Scene WalkbyScene(const WalkbyParams& params);

/// The two stems of a tree forked at `fork_height_m`, at `parent`'s planting position (its
/// other fields copied, its sweeps dropped): of the given DBHs, their bases 0.3 of their
/// summed radii apart along `part_azimuth_deg`, each leaning away from the other so that
/// their mean sections touch at the fork height (r1(h) + r2(h) = s0 + 2 h tan(lean)); both
/// in fork group `group`.
std::array<StemSpec, 2> ForkedStems(const StemSpec& parent,
                                    double fork_height_m,
                                    double part_azimuth_deg,
                                    const std::array<double, 2>& dbh_m,
                                    int group);

}  // namespace forsense3d::synth
