// Sensor noise models applied to exact rendered depth.
#pragma once

#include "forsense3d/core/camera.hpp"
#include "forsense3d/core/random.hpp"
#include "forsense3d/synth/scene.hpp"
#include "forsense3d/synth/sensors.hpp"

namespace forsense3d::synth {

/// The noise spec with kSensorDefault and zero range limits replaced by the sensor's values.
NoiseSpec ResolveNoise(const NoiseSpec& spec, const SensorPreset& sensor);

/// Stereo depth standard deviation: sigma_z = z^2 sigma_d / (f B) (disparity d = f B / z).
double StereoDepthSigma(double z_m, double focal_px, const NoiseSpec& spec);
/// Time-of-flight standard deviation: tof_sigma_m + tof_sigma_per_m z.
double TimeOfFlightDepthSigma(double z_m, const NoiseSpec& spec);

/// Applies a resolved noise model to exact depth (0 = no data):
///  - range limits: surfaces closer than min_range_m or further than max_range_m give no data;
///  - stereo: a left-occlusion shadow band of width f B (1/z_fg - 1/z_bg) px left of
///    foreground edges, flying pixels (fore/background blends) at depth edges, Gaussian
///    disparity noise of sigma_d px (f = fx, the baseline along the sensor's x axis), holes;
///  - time of flight: blended depths at edges, Gaussian noise smoothed over tof_smooth_px and
///    rescaled so that each pixel's standard deviation is TimeOfFlightDepthSigma, holes.
/// Deterministic for a given `rng` state.
DepthImage ApplySensorNoise(const DepthImage& exact,
                            const Intrinsics& intrinsics,
                            const NoiseSpec& resolved,
                            Random& rng);

}  // namespace forsense3d::synth
