// Reading a JSON file with errors that name it (private to the library).
#pragma once

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "forsense3d/io/capture.hpp"

namespace forsense3d::detail {

/// The parsed file; throws CaptureError(path, ...) when it cannot be read or is not JSON.
inline nlohmann::json ReadJsonFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw CaptureError(path, "cannot be read");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw CaptureError(path, std::string("not valid JSON: ") + e.what());
  }
}

}  // namespace forsense3d::detail
