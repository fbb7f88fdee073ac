#pragma once
// Outputs appear whole or not at all. A single file is written to a temporary name beside it and
// renamed into place. A command's output directory is written whole into a staging sibling and
// published with one rename, so an interrupted or failed run never leaves a half-written result,
// never mixes new files with an earlier run's, and never clobbers an earlier good one.
#include <filesystem>
#include <string>
#include <string_view>

#include "core/result.h"

namespace qocsim::core {

Status WriteFileAtomically(const std::filesystem::path& path, std::string_view content);

// Creates `path` whole with `content` unless it exists: true when this call created it, false
// when it was there (or another process created it first). Written to a temporary name and
// linked into place, so the file is never seen half-written.
Result<bool> CreateFileExclusively(const std::filesystem::path& path, std::string_view content);

// "PID.RANDOM": unique among processes, also of other PID namespaces sharing a file system.
std::string UniqueSuffix();
// A temporary name beside `path` (".NAME.tmp.PID.RANDOM.EXT": the extension kept for tools
// that read the format from it).
std::filesystem::path TemporarySibling(const std::filesystem::path& path);

// Checks before any work that `path` can be written as a file: not a directory, its directory
// present (or creatable) and writable. `flag` names the option in the error.
Status CheckOutputFile(const std::filesystem::path& path, std::string_view flag);

// The name of the marker every published output directory holds (its file list): a directory
// holding it is an earlier qocsim output that a rerun may replace.
inline constexpr std::string_view kOutputMarker = ".qocsim-output";

// A command's output directory. Open() checks the target before any work: it must be new, empty,
// or an earlier qocsim output holding exactly what its kOutputMarker lists; anything else (a
// foreign directory, a file the user added) is refused naming it, so a rerun never deletes files
// qocsim did not write. Every output (frames and video included) is written into the staging
// sibling `.NAME.staging.PID.RANDOM`, whose owner holds a flock on `.NAME.staging.PID.RANDOM.lock`
// (how another run tells live staging from litter). Publish() checks the target again, writes the
// marker and puts the staging directory in place with one rename (an exchange with the earlier
// run's directory, which is then removed). Destroyed unpublished, or on SIGINT/SIGTERM, the staging
// directory is removed and the target is as it was.
class OutputDir {
 public:
  static Result<OutputDir> Open(const std::filesystem::path& target,
                                std::string_view flag = "--out");
  OutputDir(OutputDir&& o) noexcept;
  OutputDir& operator=(OutputDir&&) = delete;
  OutputDir(const OutputDir&) = delete;
  ~OutputDir();

  // Writes one file of the output (name relative to the directory, subdirectories created).
  Status Write(const std::string& name, std::string_view content) const;
  // Appends to one file of the output (created if new): a long file written as it is made.
  Status Append(const std::string& name, std::string_view content) const;
  // Where a path the user gave (e.g. --video inside --out) is staged; nullopt-like empty path
  // when it lies outside the target.
  std::filesystem::path StagedPath(const std::filesystem::path& user_path) const;
  Status Publish();

  const std::filesystem::path& target() const { return target_; }
  const std::filesystem::path& staging() const { return staging_; }

 private:
  OutputDir(std::filesystem::path target, std::filesystem::path staging, std::filesystem::path lock,
            int lock_fd, std::string_view flag)
      : target_(std::move(target)),
        staging_(std::move(staging)),
        lock_(std::move(lock)),
        lock_fd_(lock_fd),
        flag_(flag) {}
  void Release();                                  // removes the staging directory, then the lock
  std::filesystem::path target_, staging_, lock_;  // absolute, normalised
  int lock_fd_ = -1;                               // holds the flock on lock_
  std::string flag_;                               // the option that named the target, in errors
};

}  // namespace qocsim::core
