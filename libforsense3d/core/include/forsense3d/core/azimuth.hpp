// Directions seen from the camera: the convention the lean, the sweep and their truth share.
#pragma once

#include <Eigen/Core>

namespace forsense3d {

/// The direction of `v_in_camera`'s horizontal part seen from the camera, degrees from above:
/// 0 towards the camera, 90 to its right, 180 away, 270 to its left (camera frame: x right,
/// y down, z forward; `down_in_camera` is gravity). NaN when v is vertical or the camera looks
/// straight up or down.
double AzimuthSeenFromCamera(const Eigen::Vector3d& v_in_camera,
                             const Eigen::Vector3d& down_in_camera);

}  // namespace forsense3d
