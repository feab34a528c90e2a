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
std::array<int, 3> LogColour(const std::vector<BuckedLog>& logs, double h) {
  static constexpr std::array<std::array<int, 3>, 6> kPalette = {{{31, 119, 180},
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

std::string StemModelPly(const StemTaper& t,
                         const Eigen::Matrix3d& camera_from_stem,
                         const std::vector<BuckedLog>& logs,
                         const StemModelParams& p) {
  p.Check();
  if (t.status != MeasureStatus::kOk) return "";
  const int n = p.ring_vertices;
  const size_t rings = t.heights_m.size();
  std::ostringstream s;
  s << "ply\nformat ascii 1.0\ncomment forsense3d stem model: one ring per profile section, "
       "coloured by log\n"
    << "element vertex " << rings * static_cast<size_t>(n) << "\n"
    << "property float x\nproperty float y\nproperty float z\n"
    << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
    << "element face " << (rings - 1) * static_cast<size_t>(n) * 2 << "\n"
    << "property list uchar int vertex_indices\nend_header\n";
  char buf[128];
  for (size_t k = 0; k < rings; ++k) {
    const Eigen::Vector3d& c = t.centres_in_stem[k];
    const double r = 0.5 * t.diameters_m[k];
    const std::array<int, 3> colour = LogColour(logs, t.heights_m[k]);
    for (int j = 0; j < n; ++j) {
      const double a = 2.0 * M_PI * j / n;
      // Around the axis (stem y), in the section plane x-z.
      const Eigen::Vector3d q =
          camera_from_stem * (c + Eigen::Vector3d(r * std::cos(a), 0.0, r * std::sin(a)));
      std::snprintf(buf,
                    sizeof(buf),
                    "%.5f %.5f %.5f %d %d %d\n",
                    q.x(),
                    q.y(),
                    q.z(),
                    colour[0],
                    colour[1],
                    colour[2]);
      s << buf;
    }
  }
  for (size_t k = 0; k + 1 < rings; ++k)
    for (int j = 0; j < n; ++j) {
      const size_t a = k * n + j, b = k * n + (j + 1) % n, c = a + n, d = b + n;
      s << "3 " << a << ' ' << b << ' ' << d << "\n3 " << a << ' ' << d << ' ' << c << '\n';
    }
  return s.str();
}

}  // namespace forsense3d
