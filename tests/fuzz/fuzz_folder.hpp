// The recording-folder targets' one input (fuzz_stray.cpp, fuzz_tum.cpp, fuzz_scanner3d.cpp):
// the input's first byte picks which file of an otherwise valid folder it replaces.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "forsense3d/io/capture.hpp"
#include "fuzz_fixtures.hpp"
#include "fuzz_util.hpp"

namespace forsense3d::fuzz {

/// The input's first byte, modulo replaced.size(), picks the file of `replaced` its rest
/// becomes, in a folder of its own (made once from `files()`, but for the files `leave_out(k,
/// path)` names for folder k), so that each input changes only its own file; then
/// OpenRecording as `format` and every frame read.
inline int FuzzFolderInput(const uint8_t* data,
                           size_t size,
                           const std::string& name,
                           const std::vector<std::string>& replaced,
                           std::vector<FolderFile> (*files)(),
                           RecordingFormat format,
                           bool (*leave_out)(size_t k, const std::string& path) = nullptr) {
  const InputHeapBudget heap_budget(size);
  if (size < 1) return 0;
  static std::map<std::string, std::vector<std::string>> made;  // name -> its folders
  std::vector<std::string>& folders = made[name];
  if (folders.empty())
    for (size_t i = 0; i < replaced.size(); ++i) {
      const std::string prefix = name + "-" + std::to_string(i) + "/";
      const std::string dir = ScratchPath(prefix + "x");
      folders.push_back(dir.substr(0, dir.rfind('/')));
      for (const FolderFile& f : files())
        if (!leave_out || !leave_out(i, f.path)) WriteFile(ScratchPath(prefix + f.path), f.bytes);
    }
  const size_t k = data[0] % replaced.size();
  WriteFile(folders[k] + "/" + replaced[k], data + 1, size - 1);
  FuzzOpenRecording(folders[k], format);
  return 0;
}

}  // namespace forsense3d::fuzz
