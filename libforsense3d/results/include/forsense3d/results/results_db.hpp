// The results database (SQLite, Debian's libsqlite3): one file that gathers the measurements of
// many recordings. Tables (docs/database.md):
//   meta         schema version, and the software version that wrote it last
//   recordings   one row per recording: its path (the key), format, frames, when it was
//                measured, the software version, the parameters (JSON), and its row counts
//   frames       the recording's frames: name, time, gravity, camera pose
//   measurements frames.csv's rows;  trees: trees.csv's;  profiles: profiles.csv's;
//   logs         logs.csv's; each with recording_id first
//   units        each measurement column's unit (from its name's suffix)
// A recording is written in one transaction that first removes its earlier rows: re-running it
// replaces them, and a process killed mid-write leaves the database as it was before.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "forsense3d/io/capture.hpp"
#include "forsense3d/results/results.hpp"

namespace forsense3d {

/// A database that cannot be opened, read or written: says which file and why (locked,
/// read-only, full, not a forsense3d database).
class DbError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ResultsDbParams {
  int busy_timeout_ms = 10000;  ///< wait this long for another writer's lock before failing
  void Check() const;           ///< throws std::invalid_argument naming the bad field
};

/// What a recording's rows in the database are.
struct DbRecording {
  std::string path;
  std::string format;
  int num_frames = 0;
  int num_measurements = 0, num_trees = 0, num_profiles = 0, num_logs = 0;
};

class ResultsDb {
 public:
  /// Opens (creating it and its tables when missing) the database at `path`. Throws DbError.
  static ResultsDb Open(const std::string& path, const ResultsDbParams& params = {});

  /// Replaces the recording `recording_path`'s rows with `m`'s, in one transaction;
  /// `parameters_json` is what it was measured with (OptionsToJson, walkby/measure_capture.hpp).
  /// Throws DbError (the database unchanged).
  void WriteRecording(const std::string& recording_path,
                      const Capture& capture,
                      const CaptureMeasurement& m,
                      const std::string& parameters_json);

  /// The same in parts, for a recording measured as a stream (MeasureCapture's rows_out):
  /// BeginRecording opens the recording's transaction (its earlier rows deleted, its frames
  /// written), AddRows adds measurement, profile and log rows, CommitRecording adds the last
  /// rows and the trees, the frames' gravity (read from `capture` then, which must stay alive
  /// until the commit or the abort: a bag's accelerometer samples lie in its depth frames'
  /// chunks, which the measuring reads in the meantime) and commits. Nothing is visible to readers
  /// before the commit; a failure (DbError) or AbortRecording rolls the recording back, and so does
  /// a killed process.
  void BeginRecording(const std::string& recording_path,
                      const Capture& capture,
                      const std::string& parameters_json);
  void AddRows(const CaptureMeasurement& part);
  void CommitRecording(const CaptureMeasurement& rest);
  void AbortRecording();

  /// Copies every recording of the database at `other_path` into this one, each replacing the
  /// rows of a recording with the same path (the shards of one survey). Throws DbError.
  void Merge(const std::string& other_path);
  /// Deletes the recording stored under `path` (as Recordings() names it) and all its rows, in
  /// one transaction; false when there is none. Throws DbError (the database unchanged).
  bool RemoveRecording(const std::string& path);

  std::vector<DbRecording> Recordings() const;
  /// The recording `recording_path`'s rows of `table` (measurements, trees, profiles, logs,
  /// survey or frames) as CSV, with the columns of the file `measure --out` writes for it (the
  /// table's, but recording_id; NULL as an empty field). Throws DbError when there is no such
  /// table or recording.
  std::string TableCsv(const std::string& table, const std::string& recording_path) const;
  /// Whether every recording's rows number what its recordings row says and SQLite's integrity
  /// check passes; `why` says what is wrong otherwise.
  bool Consistent(std::string* why = nullptr) const;
  const std::string& path() const;

  ResultsDb(ResultsDb&&) noexcept;
  ResultsDb& operator=(ResultsDb&&) noexcept;
  ~ResultsDb();

 private:
  struct Impl;
  explicit ResultsDb(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace forsense3d
