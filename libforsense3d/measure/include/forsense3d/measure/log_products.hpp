// The log products file: the bucking parameters as JSON (docs/outputs.md shows the format).
#pragma once

#include <string>

#include "forsense3d/measure/bucking.hpp"

namespace forsense3d {

/// The JSON text of `params` (products, kerf, trim, grid, volume formula and section length).
std::string BuckingParamsToJson(const BuckingParams& params);

/// Reads a products file. Missing fields take BuckingParams' and LogProduct's defaults; a
/// file without "products" keeps the default products. Throws CaptureError (io/capture.hpp)
/// naming the file and the field when it is malformed, std::invalid_argument when a value is
/// out of range.
BuckingParams ReadBuckingParams(const std::string& path);

}  // namespace forsense3d
