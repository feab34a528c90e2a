// A stem model a user can open in CloudCompare or MeshLab: the measured taper as a mesh of
// rings (one per profile section, its measured diameter around its centre), coloured by the
// log of a bucking plan each part falls in.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "forsense3d/measure/bucking.hpp"
#include "forsense3d/measure/stem_taper.hpp"

namespace forsense3d {

struct StemModelParams {
  int ring_vertices = 24;  ///< vertices around each section
  void Check() const;      ///< throws std::invalid_argument naming the bad field
};

/// ASCII PLY (format 1.0): one ring per taper sample around its centre, perpendicular to the
/// stem axis, in the frame `camera_from_stem` maps to (the camera's; or the world's, given
/// world_from_stem); triangles between neighbouring rings. Each vertex carries red, green,
/// blue: a colour per log of `logs` (in order), grey where no log lies. Empty text for a
/// taper that is not ok.
std::string StemModelPly(const StemTaper& taper,
                         const Eigen::Matrix3d& camera_from_stem,
                         const std::vector<BuckedLog>& logs,
                         const StemModelParams& params = {});

}  // namespace forsense3d
