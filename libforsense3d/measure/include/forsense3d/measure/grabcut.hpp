// Optional colour refinement of the trunk mask: OpenCV GrabCut seeded by the depth-grown mask
// (the paper segments with SAM on the RGB image; this is the colour step available here).
#pragma once

#include "forsense3d/core/camera.hpp"
#include "forsense3d/measure/scanlines.hpp"
#include "forsense3d/measure/segmentation.hpp"

namespace forsense3d {

struct GrabCutParams {
  int iterations = 3;
  int max_side_px = 640;  ///< the colour image is downscaled to at most this for GrabCut
  int band_px = 12;       ///< depth pixels within this of the mask start as probable background;
                          ///< beyond, sure background
  void Check() const;
};

struct GrabCutResult {
  bool ran = false;    ///< false when the colour image or the mask was unusable
  PixelMask trunk;     ///< the refined trunk mask on the depth grid
  int removed_px = 0;  ///< depth-grid trunk pixels GrabCut called background
};

/// Keeps the trunk pixels whose colour GrabCut assigns to the trunk. GrabCut starts from: sure
/// trunk = the middle half of the stem around a robust line through the scan-line runs'
/// centres; probable trunk = the rest of the mask within the stem's usual width; probable
/// background = mask pixels beyond that width (a leak) and a band around the mask; sure
/// background = everything else. The colour stream must be registered to the depth view (same
/// optical centre), as capture.json's rgb intrinsics are: depth pixel (u, v) is seen at
/// u' = cx' + fx' (u - cx) / fx, likewise v.
GrabCutResult RefineTrunkWithGrabCut(const PixelMask& trunk,
                                     ScanAxis scan_axis,
                                     const Intrinsics& depth_intrinsics,
                                     const RgbImage& rgb,
                                     const Intrinsics& rgb_intrinsics,
                                     const GrabCutParams& params = {});

}  // namespace forsense3d
