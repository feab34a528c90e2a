#include "forsense3d/viz/headless.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>

extern char** environ;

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
  namespace fs = std::filesystem;
  for (int n = 90 + static_cast<int>(getpid() % 50); n < 400; ++n) {
    const std::string lock = "/tmp/.X" + std::to_string(n) + "-lock";
    const std::string socket = "/tmp/.X11-unix/X" + std::to_string(n);
    std::error_code ec;
    if (fs::exists(lock, ec) || fs::exists(socket, ec)) continue;
    const std::string display = ":" + std::to_string(n);
    std::string a0 = xvfb, a1 = display, a2 = "-screen", a3 = "0", a4 = "1920x1440x24",
                a5 = "-nolisten", a6 = "tcp";
    char* argv[] = {
        a0.data(), a1.data(), a2.data(), a3.data(), a4.data(), a5.data(), a6.data(), nullptr};
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
    pid_t pid = -1;
    const int rc = posix_spawn(&pid, xvfb.c_str(), &actions, nullptr, argv, environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) {
      s.message = "could not start " + xvfb;
      return s;
    }
    // Wait for its socket (up to 10 s); a server that exits lost the race for this number.
    bool up = false, exited = false;
    for (int i = 0; i < 200 && !up && !exited; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      up = fs::exists(socket, ec);
      exited = waitpid(pid, nullptr, WNOHANG) == pid;
    }
    if (!up) {
      if (!exited) {
        kill(pid, SIGTERM);
        waitpid(pid, nullptr, 0);
      }
      continue;
    }
    g_xvfb = pid;
    std::atexit(StopXvfb);
    setenv("DISPLAY", display.c_str(), 1);
    s.ok = true;
    s.started_xvfb = true;
    s.display = display;
    return s;
  }
  s.message = "could not start Xvfb on any display number";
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
