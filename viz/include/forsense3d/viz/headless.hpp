// An X display for VTK's offscreen rendering on machines without one.
#pragma once

#include <string>

namespace forsense3d::viz {

struct DisplayStatus {
  bool ok = false;
  bool started_xvfb = false;  ///< this process started an Xvfb server (stopped at exit)
  std::string display;        ///< the DISPLAY in use, e.g. ":0" or ":97"
  std::string message;        ///< why not, when not ok
};

/// VTK (as Debian builds it) renders through X even offscreen. When DISPLAY is set, it is
/// used as it is; otherwise an Xvfb server (Debian package xvfb) is started on a display number
/// it picks itself (-displayfd), DISPLAY is set for this process, and the server is stopped
/// when the process exits, by a signal too (the server gets SIGTERM when its parent dies).
/// Safe to call more than once; the first result is kept.
DisplayStatus EnsureDisplay();

}  // namespace forsense3d::viz
