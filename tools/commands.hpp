// Subcommands of the forsense3d command line; one file each.
#pragma once

#include <functional>
#include <string>
#include <utility>

namespace CLI {
class App;
}

namespace forsense3d {
struct MeasureOptions;
struct Capture;
}  // namespace forsense3d

namespace forsense3d::tools {

void AddInfoCommand(CLI::App& app);
void AddSynthCommand(CLI::App& app);
void AddMeasureCommand(CLI::App& app);
void AddLutCommand(CLI::App& app);
void AddCompareCommand(CLI::App& app);
void AddRenderCommand(CLI::App& app);
void AddConvertCommand(CLI::App& app);
void AddDbCommand(CLI::App& app);
void AddReportCommand(CLI::App& app);

/// The method choices `measure` and `compare` share.
struct MethodCliOptions {
  explicit MethodCliOptions(std::string default_method) : method(std::move(default_method)) {}
  std::string method;
  std::string model = "ray";
  int max_gap_2d_px = 0;
  bool reject_cut_2d = false;
  double dbh_height_m = 1.4;
  std::string heights;  ///< --heights H1,H2,...
};
/// Adds --model, --dbh-height, --2d-max-gap-px and --2d-reject-cut (the caller adds --method).
void AddMethodOptions(CLI::App* cmd, MethodCliOptions* opt);
/// Applies them to `options`; prints the error and returns false on a bad --method.
bool ApplyMethodOptions(const std::string& command,
                        const MethodCliOptions& opt,
                        MeasureOptions* options);

/// Measures the middle section (DBH) at `height_m` with both methods.
void SetDbhHeight(double height_m, MeasureOptions* options);

/// Prints "WHAT DONE/TOTAL" to stderr: rewritten in place on a terminal (ending the line
/// after the last), one line each when stderr is a file or a pipe (a log).
void PrintProgress(const char* what, long done, long total);

/// Prints "forsense3d: error: MESSAGE" to stderr.
void PrintError(const std::string& message);
/// Prints "forsense3d: warning: MESSAGE" to stderr (the run goes on).
void PrintWarning(const std::string& message);

/// The whole of the text file `path` into `text`; false, with "WHAT: cannot be read" printed
/// (PrintError), where it cannot be opened.
bool ReadTextFile(const std::string& path, const std::string& what, std::string* text);

/// How a command opens its input: --format, --frames A:B, --every N (io/recording.hpp).
struct RecordingCliOptions {
  std::string format;  ///< empty: detected
  std::string frames;  ///< "A:B"; empty: all
  int every = 1;
  bool keep_low_confidence = false;
  double max_decompressed_gib = 0.0;  ///< 0: the reader's default (64 x the file + 1 GiB)
  uint64_t max_messages = 0;          ///< 0: the reader's default (50 million)
  double colour_within_ms = 20.0;     ///< ROS recordings: colour within this of a depth frame
  std::string intrinsics;  ///< "fx,fy,cx,cy" for the depth stream; empty: the recording's
};
void AddRecordingOptions(CLI::App* cmd, RecordingCliOptions* opt);

/// Opens the capture folder or recording `path` into `*cap` (io/recording.hpp OpenRecording)
/// and prints what the recording's reader skipped as warnings; prints the error and returns
/// false when it cannot be opened.
bool OpenRecordingOrSay(const std::string& path, const RecordingCliOptions& opt, Capture* cap);

/// Makes `cmd` run `run` when chosen; a non-zero return becomes the process's exit code.
void OnRun(CLI::App* cmd, std::function<int()> run);

}  // namespace forsense3d::tools
