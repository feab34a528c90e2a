// The version of forsense3d and the source it was built from, for `forsense3d --version` and
// the results files.
#pragma once

#include <string>

namespace forsense3d {

/// The project version, e.g. "0.1.0".
const char* ProjectVersion();
/// The git commit the build was made from (12 hex digits, "-modified" when the working tree
/// had uncommitted changes to tracked files), or "unknown" outside a git checkout.
const char* GitCommit();
/// "forsense3d VERSION (commit COMMIT)".
inline std::string VersionLine() {
  return std::string("forsense3d ") + ProjectVersion() + " (commit " + GitCommit() + ")";
}

}  // namespace forsense3d
