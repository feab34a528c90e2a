// Reading a JSON file with errors that name it (private to the library).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "forsense3d/core/tree_id.hpp"
#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/text.hpp"

namespace forsense3d::detail {

/// The parsed file (read whole, within kMaxTextFileBytes); throws CaptureError(path, ...) when
/// it cannot be read or is not JSON.
inline nlohmann::json ReadJsonFile(const std::string& path) {
  const std::string text = ReadFileWhole(path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw CaptureError(path, std::string("not valid JSON: ") + e.what());
  }
}

/// A tree id in JSON: a number when the tag is one (as synthetic captures number their trees),
/// else a string; read back as the same text.
inline nlohmann::json TreeIdToJson(const TreeId& id) {
  return IsNumericTreeId(id) ? nlohmann::json(std::stoi(id)) : nlohmann::json(id);
}
/// The tree id in `v`: an integer or a non-empty string; nullopt otherwise.
inline std::optional<TreeId> TreeIdFromJson(const nlohmann::json& v) {
  if (v.is_number_integer()) return std::to_string(v.get<long long>());
  if (v.is_string() && !v.get<std::string>().empty()) return v.get<std::string>();
  return std::nullopt;
}

}  // namespace forsense3d::detail
