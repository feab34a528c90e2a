// libforsense3d.so: every layer's static library linked in whole (cmake/install.cmake); this
// file only gives the shared library a source of its own.
#include "forsense3d/core/version.hpp"

namespace forsense3d {
/// The installed library's version line, as `forsense3d --version` prints it.
std::string InstalledLibraryVersion() { return VersionLine(); }
}  // namespace forsense3d
