// The point-cloud stem measurement of one depth frame (seed 001): every stage in order.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "forsense3d/core/camera.hpp"
#include "forsense3d/lifting/lifting.hpp"
#include "forsense3d/measure/grabcut.hpp"
#include "forsense3d/measure/gravity.hpp"
#include "forsense3d/measure/ground_plane.hpp"
#include "forsense3d/measure/normals.hpp"
#include "forsense3d/measure/orientation.hpp"
#include "forsense3d/measure/section.hpp"
#include "forsense3d/measure/segmentation.hpp"
#include "forsense3d/measure/status.hpp"

namespace forsense3d {

/// The heights of the three sections, metres along the stem axis from the ground.
inline constexpr std::array<double, 3> kSectionHeightsM = {0.3, 1.4, 2.7};

struct FrameParams {
  bool upsample_to_rgb = false;  ///< bilinear depth upsampling to the rgb grid first (2.1)
  UpsampleParams upsample;
  NormalParams normals;
  GroundPlaneParams ground;
  SegmentationParams segmentation;
  bool grabcut = false;  ///< refine the trunk mask with GrabCut when a colour image is given
  GrabCutParams grabcut_params;
  OrientationParams orientation;
  SectionParams section;
  /// Heights of the three sections (metres along the axis); a reference measured at 1.3 m
  /// is compared with {0.3, 1.3, 2.7}.
  std::array<double, 3> section_heights_m = kSectionHeightsM;
  double min_valid_fraction = 0.01;  ///< frames with less valid depth are kNoData
  void Check() const;
};

/// Wall-clock time of each stage (milliseconds).
struct FrameTimings {
  double lift_ms = 0, normals_ms = 0, gravity_ms = 0, ground_ms = 0, trunk_ms = 0,
         orientation_ms = 0, sections_ms = 0, total_ms = 0;
};

struct FrameMeasurement {
  MeasureStatus status = MeasureStatus::kNotRun;  ///< the DBH section's status, or the first
                                                  ///< failing stage's
  std::string status_detail;                      ///< one line explaining a non-ok status
  Intrinsics intrinsics;                          ///< of the grid measured (rgb when upsampled)
  GravityEstimate gravity;
  ScanAxis scan_axis = ScanAxis::kRows;
  GroundSegmentation ground_region;
  GroundPlaneResult ground;
  TrunkSegmentation trunk;  ///< after the GrabCut refinement when it ran
  GrabCutResult grabcut;    ///< ran = false when not asked for or no colour image
  OrientationResult orientation;
  std::array<SectionResult, 3> sections;  ///< at kSectionHeightsM
  double lean_deg = 0.0;
  double distance_m = 0.0;  ///< camera to the stem axis (at breast height)
  FrameTimings timings;
};

/// Lifts, segments and measures one frame. `gravity_down` is the capture's gravity (camera
/// frame, pointing down) when it has one; `rgb` the rgb intrinsics (for upsampling and
/// GrabCut) and `rgb_image` the frame's colour image (for GrabCut) when there are.
FrameMeasurement MeasureFrame(const DepthImage& depth,
                              const Intrinsics& depth_intrinsics,
                              const std::optional<Eigen::Vector3d>& gravity_down,
                              const FrameParams& params = {},
                              const std::optional<Intrinsics>& rgb = std::nullopt,
                              const RgbImage* rgb_image = nullptr);

}  // namespace forsense3d
