#include "forsense3d/viz/headless.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <mutex>
#include <string>

namespace forsense3d::viz {
namespace {

pid_t g_xvfb = -1;

void StopXvfb() {
  if (g_xvfb > 0) {
    kill(g_xvfb, SIGTERM);
    waitpid(g_xvfb, nullptr, 0);
    g_xvfb = -1;
  }
}

std::string FindOnPath(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::string p = path ? path : "/usr/bin:/bin";
  size_t start = 0;
  while (start <= p.size()) {
    const size_t end = p.find(':', start);
    const std::string dir =
        p.substr(start, end == std::string::npos ? std::string::npos : end - start);
    const std::string candidate = (dir.empty() ? "." : dir) + "/" + name;
    if (access(candidate.c_str(), X_OK) == 0) return candidate;
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return "";
}

DisplayStatus Start() {
  DisplayStatus s;
  if (const char* d = std::getenv("DISPLAY"); d && *d) {
    s.ok = true;
    s.display = d;
    return s;
  }
  const std::string xvfb = FindOnPath("Xvfb");
  if (xvfb.empty()) {
    s.message =
        "no DISPLAY and no Xvfb on PATH: install Debian's xvfb (scripts/setup.sh does) or set "
        "DISPLAY";
    return s;
  }
  // Xvfb picks a free display number itself and writes it to the pipe when it is ready
  // (-displayfd), so two processes starting at once cannot take the same one.
  int fds[2];
  if (pipe(fds) != 0) {
    s.message = "could not start Xvfb (pipe failed)";
    return s;
  }
  const std::string fd = std::to_string(fds[1]);  // built before fork: the child only execs
  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]);
    close(fds[1]);
    s.message = "could not start Xvfb (fork failed)";
    return s;
  }
  if (pid == 0) {
    // The child: stop with the parent whatever way it ends (signals included).
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    close(fds[0]);
    const int devnull = open("/dev/null", O_WRONLY);
    if (devnull >= 0) {
      dup2(devnull, 1);
      dup2(devnull, 2);
    }
    // -noreset: an X server resets when its last client disconnects, and a window opened
    // during the reset fails ("bad X server connection"); each VTK window is a client.
    execl(xvfb.c_str(),
          xvfb.c_str(),
          "-displayfd",
          fd.c_str(),
          "-screen",
          "0",
          "1920x1440x24",
          "-nolisten",
          "tcp",
          "-noreset",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  close(fds[1]);
  std::string number;
  bool done = false;
  for (int waited_ms = 0; waited_ms < 15000 && !done;) {
    pollfd p{fds[0], POLLIN, 0};
    const int r = poll(&p, 1, 100);
    waited_ms += 100;
    if (r > 0) {
      char buf[32];
      const ssize_t n = read(fds[0], buf, sizeof(buf));
      if (n <= 0) break;  // Xvfb closed the pipe without a number: it failed
      for (ssize_t i = 0; i < n; ++i) {
        if (buf[i] == '\n')
          done = true;
        else if (!done)
          number += buf[i];
      }
    }
  }
  close(fds[0]);
  if (!done || number.empty()) {
    kill(pid, SIGTERM);
    waitpid(pid, nullptr, 0);
    s.message = "Xvfb did not start (no display number from -displayfd within 15 s)";
    return s;
  }
  g_xvfb = pid;
  std::atexit(StopXvfb);
  const std::string display = ":" + number;
  setenv("DISPLAY", display.c_str(), 1);
  s.ok = true;
  s.started_xvfb = true;
  s.display = display;
  return s;
}

}  // namespace

DisplayStatus EnsureDisplay() {
  static std::once_flag once;
  static DisplayStatus status;
  std::call_once(once, [] { status = Start(); });
  return status;
}

}  // namespace forsense3d::viz
