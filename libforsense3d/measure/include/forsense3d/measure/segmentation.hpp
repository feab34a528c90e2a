// Trunk and ground regions from normals against gravity (Xiang et al. 2025, section 2.2). The paper
// segments with SAM from two seed pixels; here the regions grow from the same seeds over the
// organised cloud with depth-continuity and normal criteria.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <vector>

#include "forsense3d/core/pixel_mask.hpp"
#include "forsense3d/lifting/lifting.hpp"
#include "forsense3d/measure/ground_plane.hpp"
#include "forsense3d/measure/normals.hpp"
#include "forsense3d/measure/status.hpp"

namespace forsense3d {

struct SegmentationParams {
  double eps_trunk = 0.3;                        ///< trunk condition |n_g . n| < eps_t (Eq. 4)
  double eps_ground = 0.1;                       ///< ground condition |n_g . n| > 1 - eps_g (Eq. 5)
  double seed_window_fraction = 500.0 / 1440.0;  ///< M_t over the short side (Xiang et al.)
  double ground_grow_eps = 0.3;                  ///< ground region grows over |n_g . n| > 1 - this
  double depth_step_abs_m = 0.02;  ///< neighbours join a region when their depths differ by
  double depth_step_rel = 0.04;    ///< less than max(abs, rel * depth)
  double min_height_m = 0.05;      ///< trunk pixels lie at least this far above the ground plane
  double min_trunk_span_m = 0.4;   ///< a trunk region must span this much height
  double min_trunk_like_fraction = 0.6;  ///< and be twice as tall as wide, or have this share
                                         ///< of its normals meet Eq. 4
  int max_seed_attempts = 8;             ///< trunk seeds tried, nearest first
  int min_region_pixels = 60;
  // Forks (SegmentAllTrunks): a region whose height slabs part into two stems across the view.
  double fork_slab_m = 0.05;     ///< height slabs the region is cut into
  double fork_min_gap_m = 0.03;  ///< an empty gap across a slab, between two stems this wide
  double fork_min_run_m = 0.4;   ///< the two stems seen over at least this height above the
                                 ///< parting
  /// Stems parting below this height are two stems (each a tree, as inventories count them);
  /// above it, one forked stem, cut at the fork.
  double fork_max_split_height_m = 1.3;
  void Check() const;
};

struct PixelSeed {
  bool found = false;
  int u_px = -1;
  int v_px = -1;
};

/// Which normals meet the trunk (Eq. 4) and ground (Eq. 5) conditions: a flag per normal the
/// pixels share (NormalImage::shared_normals_in_camera, in its order; 0 for a NaN normal). A
/// pixel meets a condition where its normal does (TrunkLike, GroundLike; as masks,
/// TrunkLikeMask, GroundLikeMask): each normal is classified once, not each pixel.
struct NormalClasses {
  std::vector<uint8_t> trunk_like_normal;   ///< |n_g . n| < eps_t (Eq. 4)
  std::vector<uint8_t> ground_like_normal;  ///< |n_g . n| > 1 - eps_g (Eq. 5)
  /// The unit gravity n_g they were classified against, and per shared normal |n_g . n| (NaN
  /// for a NaN normal) and whether it is a normal: the segmentations' other conditions on the
  /// same gravity read these rather than take each product again.
  Eigen::Vector3f gravity_down_in_camera =
      Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  std::vector<float> abs_cos_to_gravity;
  std::vector<uint8_t> has_normal;
  bool TrunkLike(const NormalImage& normals, size_t pixel) const {
    return trunk_like_normal[static_cast<size_t>(normals.normal_of_pixel[pixel])] != 0;
  }
  bool GroundLike(const NormalImage& normals, size_t pixel) const {
    return ground_like_normal[static_cast<size_t>(normals.normal_of_pixel[pixel])] != 0;
  }
};
NormalClasses ClassifyNormals(const NormalImage& normals,
                              const Eigen::Vector3d& gravity_down,
                              const SegmentationParams& params = {});
/// The pixels whose normals are trunk-like, and ground-like. These and the segmentations below
/// throw std::invalid_argument where `classes` were not made for `normals` (another count of
/// shared normals).
PixelMask TrunkLikeMask(const NormalImage& normals, const NormalClasses& classes);
PixelMask GroundLikeMask(const NormalImage& normals, const NormalClasses& classes);

struct GroundSegmentation {
  MeasureStatus status = MeasureStatus::kNotRun;  ///< kOk or kNoGround
  PixelSeed seed;  ///< the ground pixel whose depth is closest to the mean ground depth
  PixelMask mask;
  int num_pixels = 0;  ///< the pixels in the mask
  /// The grid the region grew on, in pixels: its nodes are the pixels whose column and row
  /// are the seed's modulo grid_px (short image side / 160, at least 1).
  int grid_px = 1;
  /// The points of the region's nodes, in pixel order: what the plane is fitted to (a
  /// grid_px^2-th of the region's points). MeasureFrame moves them out once it is fitted.
  std::vector<Eigen::Vector3f> points_in_camera;
};

/// Ground seed and region grown from it.
GroundSegmentation SegmentGround(const OrganisedCloud& cloud,
                                 const NormalImage& normals,
                                 const NormalClasses& classes,
                                 const Eigen::Vector3d& gravity_down,
                                 const SegmentationParams& params = {});

struct TrunkSegmentation {
  MeasureStatus status = MeasureStatus::kNotRun;  ///< kOk, kNoTrunk or kTooClose
  PixelSeed seed;  ///< nearest trunk-condition pixel of the central window that grew
  PixelMask mask;
  int attempts = 0;                    ///< seeds tried
  double height_span_m = 0;            ///< of the accepted region above the ground plane
  double centre_valid_fraction = 0.0;  ///< valid depth in the central window
  /// A forked stem (SegmentAllTrunks): where the region parts into two stems, height above the
  /// ground plane (m), where the gap between them closes (RegionSplitResult::fork_height_m);
  /// NaN when it does not. fork_id: the same number for the stems of one fork
  /// in a frame's result (0: not forked); a fork above fork_max_split_height_m has one stem.
  double fork_height_m = std::numeric_limits<double>::quiet_NaN();
  int fork_id = 0;
};

/// Trunk seed and region: grows from the nearest trunk-condition pixel of the central M_t
/// window over depth-continuous pixels that are above the ground plane and not ground-like.
/// A region that spans less than min_trunk_span_m of height (a bush, a stone) is rejected and
/// the next-nearest seed outside it is tried. A central window mostly without depth, whose
/// empty region reaches the image border on the ground side (something unmeasurably close
/// hides everything down to the frame edge), gives kTooClose.
TrunkSegmentation SegmentTrunk(const OrganisedCloud& cloud,
                               const NormalImage& normals,
                               const NormalClasses& classes,
                               const Eigen::Vector3d& gravity_down,
                               const Plane& ground,
                               const SegmentationParams& params = {});

/// Every stem in the view: seeds on a grid over the whole image, nearest first, each grown and
/// kept as SegmentTrunk keeps one (a region grown once is not seeded again), up to `max_trunks`;
/// left to right in the image. Empty when there is none.
/// A region whose upper height slabs part into two across the view (SplitForkedRegion) is
/// split: into two stems above the parting when they meet there and diverge (a fork below
/// fork_max_split_height_m, both flagged) or stand apart (two stems joined low down by
/// undergrowth, not flagged); cut at the fork when it is higher (one stem, flagged).
std::vector<TrunkSegmentation> SegmentAllTrunks(const OrganisedCloud& cloud,
                                                const NormalImage& normals,
                                                const NormalClasses& classes,
                                                const Eigen::Vector3d& gravity_down,
                                                const Plane& ground,
                                                const SegmentationParams& params = {},
                                                int max_trunks = 12);

/// How a region parts into two stems (SplitForkedRegion).
enum class RegionSplit {
  kNone,      ///< one stem
  kFork,      ///< two stems that meet at the parting and diverge above it
  kHighFork,  ///< the same above fork_max_split_height_m: one stem, cut at the fork
  kApart,     ///< two stems that stand apart, joined below the parting (by undergrowth)
};

struct RegionSplitResult {
  RegionSplit kind = RegionSplit::kNone;
  /// kFork, kHighFork: where the two stems meet, height above the ground, the gap's line taken
  /// down to zero (the parts start higher, where the gap is fork_min_gap_m wide); NaN
  /// otherwise.
  double fork_height_m = std::numeric_limits<double>::quiet_NaN();
  std::vector<PixelMask> parts;  ///< kFork, kApart: left and right above the parting;
                                 ///< kHighFork: the stem below it; kNone: empty
};

/// Cuts `region` into height slabs (fork_slab_m, heights above `ground`) and finds in each the
/// widest empty gap across the view (along the horizontal `side_in_camera`): two stems where
/// it and both sides are at least fork_min_gap_m wide. Reading down from the top, the slabs
/// part over a run of at least fork_min_run_m (80% of them parted) that ends where two slabs
/// in a row are one stem: the parting. A straight-line fit of the gap against height there
/// tells the kinds apart: meeting (gap within max(fork_min_gap_m, 0.35 of the stems' mean width)
/// at the parting) and widening by at least fork_min_gap_m over the run is a fork; a gap wider
/// than the stems is two stems apart; anything else (a thin occluder in front of one stem) is
/// left whole. Pixels below the parting are in no part for kFork and kApart.
RegionSplitResult SplitForkedRegion(const OrganisedCloud& cloud,
                                    const PixelMask& region,
                                    const Plane& ground,
                                    const Eigen::Vector3d& side_in_camera,
                                    const SegmentationParams& params = {});

}  // namespace forsense3d
