// What a frame's heights are measured from: the ground plane, or, with no ground in view, the
// section where the camera's optical axis meets the stem (taken as breast height, as the
// ForSense paper, "Measuring tree stem diameters and straightness with depth-image computer
// vision", and a person aiming a phone at breast height assume).
#pragma once

#include <Eigen/Core>
#include <string>

#include "forsense3d/core/plane.hpp"

namespace forsense3d {

enum class HeightReference {
  kGround,  ///< "ground": heights along the stem axis above the fitted ground plane (Eq. 10)
  kCamera,  ///< "camera": no ground in view; the section the optical axis meets is at the
            ///< breast height and the others are measured from it
};
const char* ToString(HeightReference reference);  ///< "ground", "camera"
/// One of those names; throws std::invalid_argument otherwise.
HeightReference ParseHeightReference(const std::string& name);

/// The point of the line through `point_in_camera` along `axis_in_camera` nearest the camera's
/// optical axis (the camera's +z ray); `point_in_camera` itself when the two are parallel.
Eigen::Vector3d OpticalAxisMeetsLine(const Eigen::Vector3d& point_in_camera,
                                     const Eigen::Vector3d& axis_in_camera);

/// The plane heights are measured from where no ground is in view: normal `up`, placed so that
/// `section_point_in_camera` lies `height_m` up the stem along `axis_in_camera` (Eq. 10 of Xiang
/// et al. 2025: height = plane height / (up . axis)).
Plane CameraReferencePlane(const Eigen::Vector3d& section_point_in_camera,
                           const Eigen::Vector3d& axis_in_camera,
                           const Eigen::Vector3d& up,
                           double height_m);

}  // namespace forsense3d
