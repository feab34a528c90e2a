// Atomic file output: a reader sees the old file or the complete new one, never a partial one.
#pragma once

#include <string>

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

}  // namespace forsense3d
