// Atomic file output: a reader sees the old file or the complete new one, never a partial one.
#pragma once

#include <string>
#include <vector>

namespace forsense3d {

/// Writes `content` to a temporary file beside `path`, flushes it and renames it over `path`.
/// Creates missing parent folders. Throws std::runtime_error naming the path on failure.
void WriteFileAtomic(const std::string& path, const std::string& content);

/// A temporary folder beside `final_dir` that Commit() renames to `final_dir` (replacing an
/// existing one when `overwrite`); removed on destruction when not committed.
class StagingDirectory {
 public:
  /// Throws std::runtime_error when `final_dir` exists, is not empty and `overwrite` is false.
  StagingDirectory(std::string final_dir, bool overwrite);
  ~StagingDirectory();
  StagingDirectory(const StagingDirectory&) = delete;
  StagingDirectory& operator=(const StagingDirectory&) = delete;

  const std::string& path() const { return staging_; }
  const std::string& final_path() const { return final_; }
  void Commit();

 private:
  std::string final_;
  std::string staging_;
  bool overwrite_ = false;
  bool committed_ = false;
};

/// Files written together into an existing or new folder `dir`: each is written whole into a
/// hidden folder inside `dir` (`.partial-PID-N`), and Commit() moves them all into `dir` once
/// every one was written. A failed write (a full disk, a file-size limit) leaves `dir` as it
/// was; the hidden folder is removed on destruction.
class StagedFiles {
 public:
  /// Throws std::runtime_error naming `dir` when it cannot be created.
  explicit StagedFiles(std::string dir);
  ~StagedFiles();
  StagedFiles(const StagedFiles&) = delete;
  StagedFiles& operator=(const StagedFiles&) = delete;

  /// Where to write `name` now (for writers that take a path); Commit() moves it.
  std::string Path(const std::string& name);
  /// Writes `content` as `name` (WriteFileAtomic's checks).
  void Write(const std::string& name, const std::string& content);
  /// Moves every file named so far into `dir`.
  void Commit();

 private:
  std::string dir_;
  std::string staging_;
  std::vector<std::string> names_;
  bool committed_ = false;
};

}  // namespace forsense3d
