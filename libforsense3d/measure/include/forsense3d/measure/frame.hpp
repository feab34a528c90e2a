// The point-cloud stem measurement of one depth frame (Xiang, Fei and Zhang, "Single Shot
// High-Accuracy Diameter at Breast Height Measurement with Smartphone Embedded Sensors",
// Sensors 2025, 25, 5060, and its extensions): every stage in order.
#pragma once

#include <Eigen/Core>
#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "forsense3d/core/camera.hpp"
#include "forsense3d/lifting/lifting.hpp"
#include "forsense3d/measure/grabcut.hpp"
#include "forsense3d/measure/gravity.hpp"
#include "forsense3d/measure/ground_plane.hpp"
#include "forsense3d/measure/height_reference.hpp"
#include "forsense3d/measure/normals.hpp"
#include "forsense3d/measure/orientation.hpp"
#include "forsense3d/measure/scene_gravity.hpp"
#include "forsense3d/measure/section.hpp"
#include "forsense3d/measure/segmentation.hpp"
#include "forsense3d/measure/status.hpp"
#include "forsense3d/measure/stem_form.hpp"
#include "forsense3d/measure/stem_profile.hpp"
#include "forsense3d/measure/stem_taper.hpp"
#include "forsense3d/measure/volume.hpp"

namespace forsense3d {

/// The heights of the three sections, metres along the stem axis from the ground.
inline constexpr std::array<double, 3> kSectionHeightsM = {0.3, 1.4, 2.7};
/// Which of the three sections is breast height (DBH).
inline constexpr size_t kBreastHeightSection = 1;

struct FrameParams {
  DensifyParams densify;         ///< sparse depth filled first (DensifySparseDepth)
  bool upsample_to_rgb = false;  ///< bilinear depth upsampling to the rgb grid first (2.1)
  UpsampleParams upsample;
  NormalParams normals;
  SceneGravityParams scene_gravity;  ///< gravity from the scene when the capture has none
  GroundPlaneParams ground;
  SegmentationParams segmentation;
  bool grabcut = false;  ///< refine the trunk mask with GrabCut when a colour image is given
  GrabCutParams grabcut_params;
  OrientationParams orientation;
  SectionParams section;
  /// Heights of the three sections (metres along the axis); a reference measured at 1.3 m
  /// is compared with {0.3, 1.3, 2.7}.
  std::array<double, 3> section_heights_m = kSectionHeightsM;
  /// Heights a protocol names (an orchard's 0.3 m, a caliper's 1.3 m: `--heights`), measured
  /// beside the three, metres along the axis; each in (0, 30].
  std::vector<double> protocol_heights_m;
  double min_valid_fraction = 0.01;  ///< frames with less valid depth are kNoData
  bool stem_profile = true;          ///< the stem profile and its form (3D straightness) as well
  StemProfileParams profile;         ///< its arc takes section.arc's band and edge window
  StemFormParams form;
  StemTaperParams taper;  ///< the profile as volume sees it
  VolumeParams volume;
  void Check() const;
};

/// Wall-clock time of each stage (milliseconds).
struct FrameTimings {
  double lift_ms = 0, normals_ms = 0, gravity_ms = 0, ground_ms = 0, trunk_ms = 0,
         orientation_ms = 0, sections_ms = 0, profile_ms = 0, total_ms = 0;
};

struct FrameMeasurement {
  MeasureStatus status = MeasureStatus::kNotRun;  ///< the DBH section's status, or the first
                                                  ///< failing stage's
  std::string status_detail;                      ///< one line explaining a non-ok status
  Intrinsics intrinsics;                          ///< of the grid measured (rgb when upsampled)
  GravityEstimate gravity;
  SceneGravityResult scene_gravity;  ///< how it was found when the capture gave none
  ScanAxis scan_axis = ScanAxis::kRows;
  GroundSegmentation ground_region;
  GroundPlaneResult ground;  ///< status kNoGround when no ground is in view (height_reference
                             ///< is then kCamera)
  HeightReference height_reference = HeightReference::kGround;
  /// The plane heights are measured from: the ground plane; with no ground in view,
  /// CameraReferencePlane (the section the optical axis meets at the breast height).
  Plane height_plane;
  TrunkSegmentation trunk;  ///< after the GrabCut refinement when it ran
  GrabCutResult grabcut;    ///< ran = false when not asked for or no colour image
  OrientationResult orientation;
  std::vector<ScanRun> trunk_runs;        ///< the trunk mask's run on each scan line (TrunkRuns)
  std::array<SectionResult, 3> sections;  ///< at FrameParams::section_heights_m
  std::vector<SectionResult> protocol_sections;  ///< at FrameParams::protocol_heights_m
  StemProfile profile;    ///< sections every few cm along the axis (when asked for)
  StemForm form;          ///< 3D straightness and sweep from the profile's centre line
  StemTaper taper;        ///< the profile's diameters and centres, gaps bridged (volume, bucking)
  StemVolume volume;      ///< gross volume over the taper, harvestable volume over 0.3-2.7 m
  double lean_deg = 0.0;  ///< the axis o from the vertical; NaN when gravity came from the
                          ///< stem's own axis
  /// Where o leans, seen from the camera (0 towards, 90 right, 180 away, 270 left); NaN when
  /// upright.
  double lean_azimuth_deg = std::numeric_limits<double>::quiet_NaN();
  double distance_m = 0.0;  ///< camera to the stem axis (at breast height)
  FrameTimings timings;
  const SectionResult& breast_height() const { return sections[kBreastHeightSection]; }
};

/// Segments and measures one lifted frame (LiftFrame; with params.upsample_to_rgb, lifted on
/// the rgb grid). `gravity_down` is the capture's gravity (camera frame, pointing down) when
/// it has one; `rgb` the rgb intrinsics and `rgb_image` the frame's colour image (for GrabCut)
/// when there are. timings.lift_ms is 0: the lifting was the caller's.
FrameMeasurement MeasureFrame(const LiftedFrame& frame,
                              const std::optional<Eigen::Vector3d>& gravity_down,
                              const FrameParams& params = {},
                              const std::optional<Intrinsics>& rgb = std::nullopt,
                              const RgbImage* rgb_image = nullptr);

/// Every stem in the frame (SegmentAllTrunks, left to right, up to `max_trees`), each measured
/// as MeasureFrame measures the central one; the stages before the trunk run once. A stem cut
/// by the image border or hidden behind another at a section gets that status (kStemCutByEdge,
/// kOccluded), never a number. A frame without any stem gives one measurement with kNoTrunk
/// (or the status of the stage that failed before it).
std::vector<FrameMeasurement> MeasureFrameTrees(const LiftedFrame& frame,
                                                const std::optional<Eigen::Vector3d>& gravity_down,
                                                const FrameParams& params = {},
                                                int max_trees = 12,
                                                const std::optional<Intrinsics>& rgb = std::nullopt,
                                                const RgbImage* rgb_image = nullptr);

/// The frame lifted as `params` say (LiftFrameFor), then measured: the same as above, with the
/// lifting timed. The frame is copied into the lifted frame, or moved in where the caller needs
/// it no more (a decoded frame: the copy's time is not spent).
FrameMeasurement MeasureFrame(const DepthImage& depth,
                              const Intrinsics& depth_intrinsics,
                              const std::optional<Eigen::Vector3d>& gravity_down,
                              const FrameParams& params = {},
                              const std::optional<Intrinsics>& rgb = std::nullopt,
                              const RgbImage* rgb_image = nullptr);
FrameMeasurement MeasureFrame(DepthImage&& depth,
                              const Intrinsics& depth_intrinsics,
                              const std::optional<Eigen::Vector3d>& gravity_down,
                              const FrameParams& params = {},
                              const std::optional<Intrinsics>& rgb = std::nullopt,
                              const RgbImage* rgb_image = nullptr);

/// The lifted frame MeasureFrame measures: on the rgb grid when params.upsample_to_rgb and
/// there is one, else on the depth grid. `depth` is kept in it: copied, or moved in where the
/// caller needs it no more.
LiftedFrame LiftFrameFor(const DepthImage& depth,
                         const Intrinsics& depth_intrinsics,
                         const FrameParams& params,
                         const std::optional<Intrinsics>& rgb);
LiftedFrame LiftFrameFor(DepthImage&& depth,
                         const Intrinsics& depth_intrinsics,
                         const FrameParams& params,
                         const std::optional<Intrinsics>& rgb);

}  // namespace forsense3d
