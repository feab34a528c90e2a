// How long the command line takes to start: each command run as a child process, many times,
// alternating with a baseline executable (another build, e.g. the code before a change) when
// one is given, so that both see the same machine. Prints each command's median wall time, its
// CPU time, its peak memory and the ratio to the baseline. Target: `--version` and `info` on a
// small capture in at most 30 ms each (`info` decodes every depth frame for its statistics:
// CAPTURE is 3 D455 frames of 848x480, SMALL 2 iPhone frames of 256x192). `lut --query` builds its
// table; `measure` (no pictures) also reads and measures the capture's frames: its startup is
// `--version`'s, the same libraries loaded.
//
//   build/benchmarks/startup [--cli build/tools/forsense3d] [--baseline OTHER/forsense3d]
//       [--capture datasets/examples/d455-single] [--small datasets/examples/iphone-single]
//       [--runs 30]
//
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace {

struct Run {
  double wall_ms = 0.0;
  double cpu_ms = 0.0;
  double peak_mb = 0.0;
  int status = 0;
};

/// Runs `argv` with its output thrown away; wall time, CPU time and peak memory from wait4.
Run RunOnce(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  std::fflush(nullptr);  // nothing of this process's buffered output in the child
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    const int null = open("/dev/null", O_WRONLY);
    dup2(null, STDOUT_FILENO);
    dup2(null, STDERR_FILENO);
    execv(args[0], args.data());
    _exit(127);
  }
  Run r;
  rusage usage{};
  wait4(pid, &r.status, 0, &usage);
  r.wall_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  auto ms = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_usec) / 1e3;
  };
  r.cpu_ms = ms(usage.ru_utime) + ms(usage.ru_stime);
  r.peak_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;
  return r;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

struct Summary {
  double wall_ms, cpu_ms, peak_mb;
  bool ok;
};

Summary Summarise(const std::vector<Run>& runs) {
  std::vector<double> wall, cpu, peak;
  bool ok = true;
  for (const Run& r : runs) {
    wall.push_back(r.wall_ms);
    cpu.push_back(r.cpu_ms);
    peak.push_back(r.peak_mb);
    ok = ok && WIFEXITED(r.status) && WEXITSTATUS(r.status) == 0;
  }
  return {Median(wall), Median(cpu), Median(peak), ok};
}

}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  CLI::App app{"Startup time of the forsense3d command line"};
  std::string cli = FORSENSE3D_CLI, baseline;
  const std::string examples = std::string(FORSENSE3D_SOURCE_DIR) + "/datasets/examples/";
  std::string capture = examples + "d455-single", small = examples + "iphone-single";
  int runs = 30;
  app.add_option("--cli", cli, "The command line to time");
  app.add_option("--baseline", baseline, "Another build's command line, timed alternately");
  app.add_option("--capture", capture, "A capture for info and measure (3 D455 frames)");
  app.add_option("--small", small, "A smaller capture for info (2 iPhone frames)");
  app.add_option("--runs", runs, "Runs of each command (the median is printed)")
      ->check(CLI::Range(3, 10000));
  CLI11_PARSE(app, argc, argv);
  const fs::path out =
      fs::temp_directory_path() / ("forsense3d-startup-" + std::to_string(getpid()));
  fs::create_directories(out);

  struct Command {
    std::string label;
    std::vector<std::string> args;
  };
  const std::vector<Command> commands = {
      {"--version", {"--version"}},
      {"info CAPTURE", {"info", capture}},
      {"info SMALL", {"info", small}},
      {"lut --query 30 10", {"lut", "--query", "30", "10"}},
      {"measure CAPTURE", {"measure", capture, "--out", (out / "measured").string(), "--quiet"}},
  };
  std::printf("startup: %d runs each, median; %s%s%s\n",
              runs,
              cli.c_str(),
              baseline.empty() ? "" : " against ",
              baseline.c_str());
  std::printf("%-28s %10s %10s %10s", "command", "wall ms", "cpu ms", "peak MB");
  if (!baseline.empty()) std::printf(" %12s %10s %8s", "base wall ms", "base MB", "speedup");
  std::printf("\n");
  bool all_ok = true;
  for (const Command& c : commands) {
    std::vector<std::string> mine = {cli}, theirs = {baseline};
    mine.insert(mine.end(), c.args.begin(), c.args.end());
    theirs.insert(theirs.end(), c.args.begin(), c.args.end());
    std::vector<Run> a, b;
    RunOnce(mine);  // the files in the page cache for both
    if (!baseline.empty()) RunOnce(theirs);
    for (int i = 0; i < runs; ++i) {
      a.push_back(RunOnce(mine));
      if (!baseline.empty()) b.push_back(RunOnce(theirs));
    }
    const Summary s = Summarise(a);
    all_ok = all_ok && s.ok;
    std::printf("%-28s %10.1f %10.1f %10.1f", c.label.c_str(), s.wall_ms, s.cpu_ms, s.peak_mb);
    if (!baseline.empty()) {
      const Summary t = Summarise(b);
      std::printf(" %12.1f %10.1f %7.1fx", t.wall_ms, t.peak_mb, t.wall_ms / s.wall_ms);
    }
    std::printf("%s\n", s.ok ? "" : "  (FAILED: a run exited non-zero)");
  }
  std::error_code ec;
  fs::remove_all(out, ec);
  return all_ok ? 0 : 1;
}
