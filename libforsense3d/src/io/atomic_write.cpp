#include "forsense3d/io/atomic_write.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

namespace fs = std::filesystem;

namespace forsense3d {
namespace {

std::string UniqueSuffix() {
  static int counter = 0;
  return std::to_string(::getpid()) + "-" + std::to_string(++counter);
}

}  // namespace

void WriteFileAtomic(const std::string& path, const std::string& content) {
  const fs::path target(path);
  std::error_code ec;
  if (target.has_parent_path()) fs::create_directories(target.parent_path(), ec);
  const fs::path tmp = target.string() + ".tmp-" + UniqueSuffix();
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(path + ": cannot open for writing");
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) {
      out.close();
      fs::remove(tmp, ec);
      throw std::runtime_error(path + ": write failed");
    }
  }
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

}  // namespace forsense3d
