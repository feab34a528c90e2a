#include "forsense3d/io/atomic_write.hpp"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace fs = std::filesystem;

namespace forsense3d {
namespace {

std::string UniqueSuffix() {
  static std::atomic<int> counter{0};  // a batch's workers write at the same time
  return std::to_string(::getpid()) + "-" + std::to_string(++counter);
}

}  // namespace

void WriteFileAtomic(const std::string& path, const std::string& content) {
  const fs::path target(path);
  std::error_code ec;
  if (target.has_parent_path()) fs::create_directories(target.parent_path(), ec);
  const fs::path tmp = target.string() + ".tmp-" + UniqueSuffix();
  // A full disk or a file-size limit fails the write, the flush or the close: each is checked,
  // and the half-written file is removed, so the target is the old file or the whole new one.
  auto fail = [&](const char* what, int err) {
    fs::remove(tmp, ec);
    throw std::runtime_error(path + ": " + what +
                             (err ? std::string(": ") + std::strerror(err) : ""));
  };
  std::FILE* out = std::fopen(tmp.c_str(), "wb");
  if (!out) fail("cannot open for writing", errno);
  errno = 0;
  const size_t written = std::fwrite(content.data(), 1, content.size(), out);
  int err = written == content.size() ? 0 : (errno ? errno : EIO);
  if (std::fflush(out) != 0 && !err) err = errno ? errno : EIO;
  if (std::fclose(out) != 0 && !err) err = errno ? errno : EIO;
  if (err) fail("write failed", err);
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error(path + ": cannot move the finished file into place");
  }
}

StagingDirectory::StagingDirectory(std::string final_dir, bool overwrite)
    : final_(std::move(final_dir)), overwrite_(overwrite) {
  fs::path final_path(final_);
  if (final_path.filename().empty()) final_path = final_path.parent_path();
  final_ = final_path.string();
  std::error_code ec;
  if (fs::exists(final_path, ec) && !overwrite_) {
    if (!fs::is_directory(final_path, ec) || !fs::is_empty(final_path, ec))
      throw std::runtime_error(final_ + ": already exists and is not empty (use --overwrite)");
  }
  const fs::path parent = final_path.has_parent_path() ? final_path.parent_path() : fs::path(".");
  fs::create_directories(parent, ec);
  staging_ =
      (parent / ("." + final_path.filename().string() + ".partial-" + UniqueSuffix())).string();
  fs::create_directories(staging_, ec);
  if (ec) throw std::runtime_error(staging_ + ": cannot create folder: " + ec.message());
}

StagingDirectory::~StagingDirectory() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

void StagingDirectory::Commit() {
  std::error_code ec;
  if (fs::exists(final_, ec)) {
    // Move the old folder aside first so that a failed rename loses nothing.
    const std::string old = staging_ + ".old";
    fs::rename(final_, old, ec);
    if (ec) throw std::runtime_error(final_ + ": cannot replace: " + ec.message());
    fs::rename(staging_, final_, ec);
    if (ec) {
      std::error_code ignore;
      fs::rename(old, final_, ignore);
      throw std::runtime_error(final_ + ": cannot move the finished folder into place");
    }
    fs::remove_all(old, ec);
  } else {
    fs::rename(staging_, final_, ec);
    if (ec) throw std::runtime_error(final_ + ": cannot move the finished folder into place");
  }
  committed_ = true;
}

StagedFiles::StagedFiles(std::string dir) : dir_(std::move(dir)) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec || !fs::is_directory(dir_, ec))
    throw std::runtime_error(dir_ + ": cannot create the output folder" +
                             (ec ? ": " + ec.message() : std::string(": a file is in its way")));
  staging_ = (fs::path(dir_) / (".partial-" + UniqueSuffix())).string();
  fs::create_directory(staging_, ec);
  if (ec) throw std::runtime_error(dir_ + ": cannot write in the output folder: " + ec.message());
}

StagedFiles::~StagedFiles() {
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

std::string StagedFiles::Path(const std::string& name) {
  names_.push_back(name);
  return (fs::path(staging_) / name).string();
}

void StagedFiles::Write(const std::string& name, const std::string& content) {
  const std::string path = Path(name);
  try {
    WriteFileAtomic(path, content);
  } catch (const std::runtime_error& e) {
    // Named where the user looks for it, not in the hidden folder.
    std::string what = e.what();
    if (what.rfind(path, 0) == 0)
      what = (fs::path(dir_) / name).string() + what.substr(path.size());
    throw std::runtime_error(what);
  }
}

void StagedFiles::Commit() {
  for (const std::string& name : names_) {
    std::error_code ec;
    fs::rename(fs::path(staging_) / name, fs::path(dir_) / name, ec);
    if (ec)
      throw std::runtime_error((fs::path(dir_) / name).string() +
                               ": cannot move the finished file into place: " + ec.message());
  }
  committed_ = true;
}

}  // namespace forsense3d
