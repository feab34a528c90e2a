// Rendering a real point cloud (a tree scan) into a virtual depth camera. A point cloud is not
// a surface: each point becomes a small disc (a splat) oriented by its local normal, with a
// radius from the local point spacing, drawn into a z-buffer so that the far side of the stem
// is hidden and no holes show through.
//
// Splat radius rule: r_i = radius_factor x (mean distance from point i to its k nearest
// neighbours), capped at max(max_radius_m, max_radius_relative x the cloud's median radius).
// For points on a regular grid of spacing s, the mean distance to the 8 nearest neighbours is
// (4 s + 4 sqrt(2) s) / 8 = 1.21 s, so the default factor 0.75 gives r = 0.9 s: above
// s / sqrt(2), the radius at which discs on a square grid leave no gaps. The cap keeps
// isolated points small; in a sparse scan (a thinned TLS stem, 6-8 cm apart) it follows the
// typical radius, so that the surface still closes.
//
// Curved splats (the default): a flat disc tangent to a stem of radius R sticks out up to
// r^2 / (2 R) beyond its silhouette (0.7 cm a side for r = 6 cm on a 50 cm stem), so each
// splat is instead the patch of a quadric height field fitted to its 16 nearest neighbours
// (moving least squares; the point moves onto it, its curvatures are bounded by 1 / r) and
// bounded by the disc's radius: it follows the stem round to the silhouette. A point further
// than r / 2 (and 4 residual RMS) off that surface is a stray and is not drawn. Each patch's
// outside is the side its strongest curvature bends away from, where that bending is over three
// times the fit's residual and its neighbours agree; such patches are drawn only from outside, so a
// gap in the scan shows what is behind the stem rather than the inside of its far side.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "forsense3d/core/camera.hpp"
#include "forsense3d/synth/raycast.hpp"

namespace forsense3d::synth {

struct SplatParams {
  int neighbours = 8;                 ///< k for the normal (PCA) and the spacing
  double radius_factor = 0.75;        ///< r = factor x mean k-nearest-neighbour distance
  double max_radius_m = 0.04;         ///< cap for isolated points in a dense scan ...
  double max_radius_relative = 2.0;   ///< ... or this many typical radii in a sparse one
  bool curved = true;                 ///< curved patches (else flat discs)
  int patch_neighbours = 16;          ///< neighbours the patch is fitted to
  double max_offset_factor = 0.5;     ///< curved: points further than this x r (and 4 residual
                                      ///< RMS) off the fitted surface are strays, not drawn
  bool cull_back_faces = true;        ///< curved: patches whose outside is known are one-sided
  double max_curvature_factor = 1.0;  ///< principal curvatures kept within +/- factor / r
  void Check() const;                 ///< throws std::invalid_argument naming the bad field
};

/// The splats: centre, unit normal (sign arbitrary), a unit tangent, radius and curved patch
/// per point.
struct SplatCloud {
  /// Height field over the tangent plane, w = 1/2 q^T H q + g . q with q = (u, v) along
  /// (tangent, normal x tangent) and w along the normal: (H_uu, H_uv, H_vv, g_u, g_v).
  /// Zero for a flat disc.
  using Patch = Eigen::Matrix<double, 5, 1>;
  std::vector<Eigen::Vector3d> centres_m;
  std::vector<Eigen::Vector3d> normals;
  std::vector<Eigen::Vector3d> tangents;
  std::vector<Patch> patches;
  /// +1: the normal points outside, -1: it points inside, 0: unknown (drawn from both sides).
  /// From the sign of each patch's clear curvature (a surface bends away from its outside),
  /// agreed among its neighbours.
  std::vector<int8_t> outside;
  std::vector<double> radii_m;
  double median_spacing_m = 0.0;  ///< median of the mean k-nearest-neighbour distances
  double max_radius_m = 0.0;      ///< the cap used
};

/// Normals from the principal axes of each point's k nearest neighbours, radii by the rule
/// above. Needs at least k + 1 points (throws std::invalid_argument otherwise).
SplatCloud MakeSplats(const std::vector<Eigen::Vector3d>& points_m, const SplatParams& params = {});

/// Z-depth of the visible surface per pixel (0 where none): the nearest splat (the ray's
/// intersection with its patch, or its disc) fixes it, and the splats within a tolerance
/// behind that are blended, weighted 1 - (distance / r)^2 from their
/// centres (surface splatting). The tolerance is the nearest disc's r tan(incidence), kept
/// within [r / 2, 3 r] and at least 5 mm: neighbouring discs of one surface differ in depth by
/// about that much, more at grazing incidence. Seen from `pose` (world frame
/// of the splats) through `intrinsics`; `ground_height_m`, when finite, adds the horizontal
/// plane z = ground_height_m (world) wherever it is nearer than the splats or they miss.
/// Pixel kinds are kStem for splats and kGround for the added plane.
RenderedFrame RenderSplats(const SplatCloud& splats,
                           const CameraPose& pose,
                           const Intrinsics& intrinsics,
                           double max_depth_m,
                           double ground_height_m);

}  // namespace forsense3d::synth
