// A stem model a user can open in CloudCompare or MeshLab: the measured taper as a mesh of
// rings (one per profile section, its measured diameter around its centre), coloured by the
// log of a bucking plan each part falls in; a survey's stems together in one stand model.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "forsense3d/measure/bucking.hpp"
#include "forsense3d/measure/stem_taper.hpp"

namespace forsense3d {

struct StemModelParams {
  int ring_vertices = 24;  ///< vertices around each section
  void Check() const;      ///< throws std::invalid_argument naming the bad field
};

/// A triangle mesh with a colour per vertex, in metres.
struct StemMesh {
  std::vector<Eigen::Vector3f> vertices_m;
  std::vector<std::array<uint8_t, 3>> colours;  ///< red, green, blue per vertex
  std::vector<std::array<int, 3>> faces;        ///< vertex indices
  bool empty() const { return vertices_m.empty(); }
};

/// One ring per taper sample around its centre, perpendicular to the stem axis, in the frame
/// `frame_from_stem` and `stem_origin_in_frame_m` map the stem frame to (p = R c + t: the
/// camera's, with R = camera_from_stem and t = 0; or a survey's world); triangles between
/// neighbouring rings. Each vertex is coloured by its log of `logs` (in order), grey where no
/// log lies. Empty for a taper that is not ok.
StemMesh StemModelMesh(const StemTaper& taper,
                       const Eigen::Matrix3d& frame_from_stem,
                       const Eigen::Vector3d& stem_origin_in_frame_m,
                       const std::vector<BuckedLog>& logs,
                       const StemModelParams& params = {});

/// The meshes as one (a stand's stems together).
StemMesh MergeMeshes(const std::vector<const StemMesh*>& meshes);

/// ASCII PLY (format 1.0) of `mesh`: x, y, z, red, green, blue per vertex, triangles;
/// `comment` (one line) says what it is and in which frame.
std::string PlyText(const StemMesh& mesh, const std::string& comment);

/// PlyText of StemModelMesh in the camera frame (`camera_from_stem`); empty text for a taper
/// that is not ok.
std::string StemModelPly(const StemTaper& taper,
                         const Eigen::Matrix3d& camera_from_stem,
                         const std::vector<BuckedLog>& logs,
                         const StemModelParams& params = {});

}  // namespace forsense3d
