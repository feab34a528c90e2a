#include "forsense3d/results/stem_model.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace forsense3d {

void StemModelParams::Check() const {
  if (ring_vertices < 3) throw std::invalid_argument("StemModelParams: ring_vertices must be >= 3");
}

namespace {

/// Distinct colours for logs in turn; grey outside every log.
std::array<uint8_t, 3> LogColour(const std::vector<BuckedLog>& logs, double h) {
  static constexpr std::array<std::array<uint8_t, 3>, 6> kPalette = {{{31, 119, 180},
                                                                      {255, 127, 14},
                                                                      {44, 160, 44},
                                                                      {214, 39, 40},
                                                                      {148, 103, 189},
                                                                      {140, 86, 75}}};
  for (size_t i = 0; i < logs.size(); ++i)
    if (h >= logs[i].from_m - 1e-9 && h <= logs[i].to_m + 1e-9)
      return kPalette[i % kPalette.size()];
  return {170, 170, 170};
}

}  // namespace

StemMesh StemModelMesh(const StemTaper& t,
                       const Eigen::Matrix3d& frame_from_stem,
                       const Eigen::Vector3d& stem_origin_in_frame_m,
                       const std::vector<BuckedLog>& logs,
                       const StemModelParams& p) {
  p.Check();
  StemMesh mesh;
  if (t.status != MeasureStatus::kOk) return mesh;
  const int n = p.ring_vertices;
  const size_t rings = t.heights_m.size();
  for (size_t k = 0; k < rings; ++k) {
    const Eigen::Vector3d& c = t.centres_in_stem[k];
    const double r = 0.5 * t.diameters_m[k];
    const std::array<uint8_t, 3> colour = LogColour(logs, t.heights_m[k]);
    for (int j = 0; j < n; ++j) {
      const double a = 2.0 * M_PI * j / n;
      // Around the axis (stem y), in the section plane x-z.
      const Eigen::Vector3d q =
          frame_from_stem * (c + Eigen::Vector3d(r * std::cos(a), 0.0, r * std::sin(a))) +
          stem_origin_in_frame_m;
      mesh.vertices_m.push_back(q.cast<float>());
      mesh.colours.push_back(colour);
    }
  }
  for (size_t k = 0; k + 1 < rings; ++k)
    for (int j = 0; j < n; ++j) {
      const int a = static_cast<int>(k) * n + j, b = static_cast<int>(k) * n + (j + 1) % n;
      const int c = a + n, d = b + n;
      mesh.faces.push_back({a, b, d});
      mesh.faces.push_back({a, d, c});
    }
  return mesh;
}

StemMesh MergeMeshes(const std::vector<const StemMesh*>& meshes) {
  StemMesh out;
  for (const StemMesh* m : meshes) {
    const int offset = static_cast<int>(out.vertices_m.size());
    out.vertices_m.insert(out.vertices_m.end(), m->vertices_m.begin(), m->vertices_m.end());
    out.colours.insert(out.colours.end(), m->colours.begin(), m->colours.end());
    for (const std::array<int, 3>& f : m->faces)
      out.faces.push_back({f[0] + offset, f[1] + offset, f[2] + offset});
  }
  return out;
}

std::string PlyText(const StemMesh& mesh, const std::string& comment) {
  std::ostringstream s;
  s << "ply\nformat ascii 1.0\ncomment " << comment << "\n"
    << "element vertex " << mesh.vertices_m.size() << "\n"
    << "property float x\nproperty float y\nproperty float z\n"
    << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
    << "element face " << mesh.faces.size() << "\n"
    << "property list uchar int vertex_indices\nend_header\n";
  char buf[128];
  for (size_t v = 0; v < mesh.vertices_m.size(); ++v) {
    const Eigen::Vector3f& q = mesh.vertices_m[v];
    std::snprintf(buf,
                  sizeof(buf),
                  "%.5f %.5f %.5f %d %d %d\n",
                  q.x(),
                  q.y(),
                  q.z(),
                  mesh.colours[v][0],
                  mesh.colours[v][1],
                  mesh.colours[v][2]);
    s << buf;
  }
  for (const std::array<int, 3>& f : mesh.faces)
    s << "3 " << f[0] << ' ' << f[1] << ' ' << f[2] << '\n';
  return s.str();
}

std::string StemModelPly(const StemTaper& taper,
                         const Eigen::Matrix3d& camera_from_stem,
                         const std::vector<BuckedLog>& logs,
                         const StemModelParams& params) {
  const StemMesh mesh =
      StemModelMesh(taper, camera_from_stem, Eigen::Vector3d::Zero(), logs, params);
  if (mesh.empty()) return "";
  return PlyText(mesh,
                 "forsense3d stem model: one ring per profile section, coloured by log; the "
                 "camera's frame (x right, y down, z forward)");
}

}  // namespace forsense3d
