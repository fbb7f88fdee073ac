#include "core/atomic_file.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <stdio.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <vector>

#include "core/cleanup.h"

namespace qocsim::core {
namespace fs = std::filesystem;
namespace {

Status WriteAll(const fs::path& path, std::string_view content, const char* mode = "wb") {
  std::FILE* f = std::fopen(path.c_str(), mode);
  if (f == nullptr) {
    return RuntimeFailure(fmt::format("cannot write: {}", std::strerror(errno)), path.string());
  }
  const bool wrote = std::fwrite(content.data(), 1, content.size(), f) == content.size();
  const bool closed = std::fclose(f) == 0;
  if (!wrote || !closed) {
    std::remove(path.c_str());
    return RuntimeFailure("write failed (disk full?)", path.string());
  }
  return Ok{};
}

fs::path Normalised(const fs::path& p) {
  std::error_code ec;
  fs::path n = fs::weakly_canonical(fs::absolute(p), ec);
  return ec ? fs::absolute(p).lexically_normal() : n;
}

Status CheckWritableDirectory(const fs::path& dir, std::string_view what) {
  if (::access(dir.c_str(), W_OK | X_OK) != 0) {
    return BadInput(fmt::format("cannot write into the {}: {}", what, std::strerror(errno)),
                    dir.string());
  }
  return Ok{};
}

Status CreateDirectories(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    return BadInput(fmt::format("cannot create the directory: {}",
                                ec ? ec.message() : "a file of that name exists"),
                    dir.string());
  }
  return Ok{};
}

// Staging directories of runs killed with SIGKILL (their process is gone) are litter: removed.
void RemoveStaleStaging(const fs::path& parent, const std::string& name) {
  const std::string prefix = fmt::format(".{}.staging.", name);
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    const std::string f = e.path().filename().string();
    if (f.rfind(prefix, 0) != 0) continue;
    const std::string pid_text = f.substr(prefix.size());
    if (pid_text.empty() || !std::all_of(pid_text.begin(), pid_text.end(), ::isdigit)) continue;
    const long pid = std::strtol(pid_text.c_str(), nullptr, 10);
    if (pid > 0 && pid != ::getpid() && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) {
      fs::remove_all(e.path(), ec);
    }
  }
}

std::string FileList(const fs::path& dir) {
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(dir, ec)) {
    if (e.is_regular_file()) files.push_back(e.path().lexically_relative(dir).string());
  }
  std::sort(files.begin(), files.end());
  std::string out =
      "# Written whole by qocsim; the next qocsim command with this output replaces it whole.\n";
  for (const auto& f : files) out += f + "\n";
  return out;
}

}  // namespace

Status WriteFileAtomically(const fs::path& path, std::string_view content) {
  const fs::path tmp = path.parent_path() / fmt::format(".{}.tmp.{}", path.filename().string(),
                                                        static_cast<long>(::getpid()));
  RegisterTemporary(tmp.string());  // an interrupt removes it (core/cleanup.h)
  Status st = WriteAll(tmp, content);
  if (st.ok()) {
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) {
      fs::remove(tmp, ec);
      st = RuntimeFailure(fmt::format("cannot rename into place: {}", ec.message()), path.string());
    }
  }
  ReleaseTemporary(tmp.string());
  return st;
}

Status CheckOutputFile(const fs::path& path, std::string_view flag) {
  if (path.empty() || !path.has_filename())
    return BadInput("is not a file path", std::string(flag));
  if (fs::is_directory(path)) {
    return BadInput(fmt::format("'{}' is a directory: give a file path", path.string()),
                    std::string(flag));
  }
  const fs::path dir = Normalised(path).parent_path();
  QOCSIM_TRY(CreateDirectories(dir));
  return CheckWritableDirectory(dir, "directory of " + std::string(flag));
}

Result<OutputDir> OutputDir::Open(const fs::path& target, std::string_view flag) {
  // Every command names its output directory; an empty one would name nothing.
  if (target.empty()) return BadInput("is an empty path: give a directory", std::string(flag));
  const fs::path abs = Normalised(target);
  if (!abs.has_filename() || abs == abs.root_path()) {
    return BadInput(
        fmt::format("'{}' cannot be replaced: give a directory of its own", target.string()),
        std::string(flag));
  }
  std::error_code ec;
  if (fs::exists(abs, ec)) {
    if (!fs::is_directory(abs)) {
      return BadInput(fmt::format("'{}' exists and is not a directory", target.string()),
                      std::string(flag));
    }
    if (!fs::is_empty(abs, ec) && !fs::exists(abs / kOutputMarker)) {
      return BadInput(
          fmt::format("'{}' holds files qocsim did not write (no {} in it); a command replaces "
                      "its output directory whole: give a new or empty directory",
                      target.string(), kOutputMarker),
          std::string(flag));
    }
    QOCSIM_TRY(CheckWritableDirectory(abs, "output directory"));
  }
  const fs::path parent = abs.parent_path();
  QOCSIM_TRY(CreateDirectories(parent));
  QOCSIM_TRY(CheckWritableDirectory(parent, "directory of the output directory"));
  const std::string name = abs.filename().string();
  RemoveStaleStaging(parent, name);
  const fs::path staging =
      parent / fmt::format(".{}.staging.{}", name, static_cast<long>(::getpid()));
  fs::remove_all(staging, ec);
  if (!fs::create_directory(staging, ec) || ec) {
    return RuntimeFailure(fmt::format("cannot create the staging directory: {}", ec.message()),
                          staging.string());
  }
  RegisterTemporary(staging.string());  // an interrupt removes it (core/cleanup.h)
  return OutputDir(abs, staging);
}

OutputDir::OutputDir(OutputDir&& o) noexcept
    : target_(std::move(o.target_)), staging_(std::move(o.staging_)) {
  o.staging_.clear();
}

OutputDir::~OutputDir() {
  if (staging_.empty()) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
  ReleaseTemporary(staging_.string());
}

Status OutputDir::Write(const std::string& name, std::string_view content) const {
  const fs::path path = staging_ / name;
  QOCSIM_TRY(CreateDirectories(path.parent_path()));
  return WriteAll(path, content);
}

Status OutputDir::Append(const std::string& name, std::string_view content) const {
  const fs::path path = staging_ / name;
  QOCSIM_TRY(CreateDirectories(path.parent_path()));
  return WriteAll(path, content, "ab");
}

fs::path OutputDir::StagedPath(const fs::path& user_path) const {
  if (user_path.empty()) return {};
  const fs::path rel = Normalised(user_path).lexically_relative(target_);
  if (rel.empty() || *rel.begin() == "..") return {};
  return rel == "." ? staging_ : (staging_ / rel).lexically_normal();
}

Status OutputDir::Publish() {
  QOCSIM_TRY(WriteAll(staging_ / kOutputMarker, FileList(staging_)));
  std::error_code ec;
  const std::string where = target_.string();
  if (!fs::exists(target_, ec)) {
    fs::rename(staging_, target_, ec);
    if (ec) return RuntimeFailure(fmt::format("cannot move into place: {}", ec.message()), where);
  } else if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) !=
             0) {
    if (errno != EINVAL && errno != ENOSYS) {
      return RuntimeFailure(fmt::format("cannot move into place: {}", std::strerror(errno)), where);
    }
    // A file system without an atomic exchange: two renames, the earlier run kept until then.
    const fs::path old = target_.parent_path() / (staging_.filename().string() + ".old");
    fs::rename(target_, old, ec);
    if (!ec) fs::rename(staging_, target_, ec);
    if (ec) return RuntimeFailure(fmt::format("cannot move into place: {}", ec.message()), where);
    fs::remove_all(old, ec);
  }
  // After an exchange the staging name holds the earlier run: removed with it.
  fs::remove_all(staging_, ec);
  ReleaseTemporary(staging_.string());
  staging_.clear();
  return Ok{};
}

}  // namespace qocsim::core
