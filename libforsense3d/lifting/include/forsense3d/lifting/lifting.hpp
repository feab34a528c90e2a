// Lifting depth frames to organised point clouds (Xiang, Fei and Zhang, "Single Shot
// High-Accuracy Diameter at Breast Height Measurement with Smartphone Embedded Sensors",
// Sensors 2025, 25, 5060, section 2.1).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "forsense3d/core/camera.hpp"

namespace forsense3d {

/// A point per pixel in the camera frame (metres), row-major; NaN where the depth has no data.
struct OrganisedCloud {
  int width_px = 0;
  int height_px = 0;
  std::vector<Eigen::Vector3f> points_in_camera;

  const Eigen::Vector3f& at(int u, int v) const {
    return points_in_camera[static_cast<size_t>(v) * width_px + u];
  }
  bool valid(int u, int v) const { return at(u, v).z() == at(u, v).z(); }  // not NaN
};

/// Deprojects every pixel with depth (pinhole model, Eq. 1 of Xiang et al. 2025): x = (u - cx) z /
/// fx, y = (v - cy) z / fy. Pixels without data become NaN points. Throws std::invalid_argument
/// when the image and intrinsics sizes differ.
OrganisedCloud LiftToCloud(const DepthImage& depth, const Intrinsics& intrinsics);

struct UpsampleParams {
  /// When > 0, a target pixel whose four source neighbours' depths spread by more than this
  /// fraction of their mean gets no data instead of a blend across a depth edge. 0 = the
  /// paper's plain bilinear interpolation.
  double max_relative_step = 0.0;
  /// Least total bilinear weight of valid neighbours for a target pixel to get a value.
  double min_valid_weight = 0.5;
  void Check() const;
};

/// Bilinear interpolation of depth at every pixel of a higher-resolution stream that shares the
/// depth stream's viewpoint (Xiang et al. 2025, section 2.1: depth at each RGB pixel). A target
/// pixel (u', v') maps to the source at u = cx + fx (u' - cx') / fx', likewise v. Neighbours
/// without data are left out and the remaining weights renormalised. The result has target's size.
DepthImage UpsampleDepthBilinear(const DepthImage& depth,
                                 const Intrinsics& depth_intrinsics,
                                 const Intrinsics& target_intrinsics,
                                 const UpsampleParams& params = {});

/// Depth that holds scattered samples rather than surfaces with holes (LiDAR depth projected
/// into a colour view: 15-25% of the pixels) is filled before it is lifted, so that regions
/// grow over 4-neighbours and normals find their tangents.
struct DensifyParams {
  bool enabled = true;
  /// Sparse: fewer than this share of the valid pixels have all four neighbours valid (a dense
  /// frame's surfaces have most; scattered samples almost none).
  double max_connected_fraction = 0.5;
  int radius_px = 3;    ///< the largest window an empty pixel is filled from (a square)
  int min_samples = 3;  ///< samples that window must hold
  /// Samples within max(abs, rel x depth) of each other's depth lie on one surface.
  double max_spread_abs_m = 0.03;
  double max_spread_rel = 0.03;
  int min_surface_samples = 2;  ///< and the nearest sample's surface has at least this many
  void Check() const;
};

struct DensifyResult {
  DepthImage depth;  ///< the input itself when it is not sparse
  bool densified = false;
  double connected_fraction = 0.0;  ///< of the input's valid pixels
  int num_filled = 0;
};

/// Fills each empty pixel of a sparse frame (DensifyParams) from the valid samples around it,
/// in the smallest square window (radius 1, 2, ... radius_px) that fills it. The window must
/// hold min_samples that surround the pixel (it lies in their convex hull), so a surface does
/// not grow past its samples into an empty background (the sky beside a stem). The pixel takes
/// the depth of its nearest sample's surface (the samples within max(abs, rel x depth) of that
/// sample's depth, at least min_surface_samples of them): their inverse-squared-distance mean.
/// Between a stem and the background behind it each side is filled up to half-way between
/// their last samples. Outside the hull a pixel beside a sample (4-neighbours) takes its
/// depth: the hull of scattered samples ends short of the surface's edge (about 0.7 px at 20%
/// sampling), and this puts the edge back out to within about 0.1 px of it on average. One
/// pass: the filled pixels do not fill others. A frame that is not sparse is not copied
/// (densified false, depth empty): measure the input itself.
DensifyResult DensifySparseDepth(const DepthImage& depth, const DensifyParams& params = {});

/// A frame ready for measuring: the depth on the grid measured (the depth stream's, or the
/// rgb stream's when upsampled), that grid's intrinsics and the cloud lifted from it. Made once
/// per frame (LiftFrame) and shared by the measurement, the pictures and the diagnostics.
struct LiftedFrame {
  DepthImage depth;
  Intrinsics intrinsics;
  OrganisedCloud cloud;
  bool densified = false;  ///< the depth was sparse and filled first (DensifySparseDepth)
  /// depth.NumValid(), counted as the frame was lifted; -1 where not counted (a frame put
  /// together otherwise than by LiftFrame): then ValidPixels counts it.
  int num_valid_px = -1;
  int ValidPixels() const { return num_valid_px >= 0 ? num_valid_px : depth.NumValid(); }
};

/// Lifts `depth` (with `depth_intrinsics`); with `upsample_to`, first upsamples it to that
/// grid (UpsampleDepthBilinear), as Xiang et al. 2025 (section 2.1) do to the rgb stream.
LiftedFrame LiftFrame(DepthImage depth,
                      const Intrinsics& depth_intrinsics,
                      const std::optional<Intrinsics>& upsample_to = std::nullopt,
                      const UpsampleParams& upsample = {});

}  // namespace forsense3d
