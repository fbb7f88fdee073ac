#include "core/atomic_file.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <stdio.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <optional>
#include <random>
#include <set>
#include <vector>

#include "core/cleanup.h"

namespace qocsim::core {
namespace fs = std::filesystem;
namespace {

Status WriteAll(const fs::path& path, std::string_view content, const char* mode = "wb") {
  std::FILE* f = std::fopen(path.c_str(), mode);
  if (f == nullptr) {
    return RuntimeFailure(fmt::format("cannot write: {}", std::strerror(errno)),
                          AtFile(path.string()));
  }
  const bool wrote = std::fwrite(content.data(), 1, content.size(), f) == content.size();
  const bool closed = std::fclose(f) == 0;
  if (!wrote || !closed) {
    std::remove(path.c_str());
    return RuntimeFailure("write failed (disk full?)", AtFile(path.string()));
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
                    AtFile(dir.string()));
  }
  return Ok{};
}

Status CreateDirectories(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    return BadInput(fmt::format("cannot create the directory: {}",
                                ec ? ec.message() : "a file of that name exists"),
                    AtFile(dir.string()));
  }
  return Ok{};
}

// A staging directory ID has its lock ID.lock (created as ID.lock.new, then renamed) and, in a
// publish cut between its two renames, the earlier output under ID.old.
constexpr std::string_view kLockSuffix = ".lock", kNewLockSuffix = ".lock.new", kOldSuffix = ".old";

bool EndsWith(std::string_view s, std::string_view tail) {
  return s.size() >= tail.size() && s.substr(s.size() - tail.size()) == tail;
}

// True when some process holds the lock file's flock: its staging directory is alive. flock
// works across PID namespaces and, on NFS, across hosts, where a PID says nothing.
bool LockHeld(const fs::path& lock) {
  const int fd = ::open(lock.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
  if (fd < 0) return false;
  const bool held = ::flock(fd, LOCK_EX | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);
  return held;
}

// Staging litter of runs that died (SIGKILL, power loss) is removed, and the one state the
// two-rename publish (file systems without an exchange) can be cut in is repaired: the target
// gone and the earlier run under ID.old, which is put back, as a failed run leaves it.
void RecoverStaleStaging(const fs::path& parent, const fs::path& target, const std::string& name) {
  const std::string prefix = fmt::format(".{}.staging.", name);
  std::set<std::string> ids;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    std::string f = e.path().filename().string();
    if (f.rfind(prefix, 0) != 0) continue;
    for (std::string_view tail : {kNewLockSuffix, kLockSuffix, kOldSuffix}) {
      if (EndsWith(f, tail)) {
        f.resize(f.size() - tail.size());
        break;
      }
    }
    ids.insert(f);
  }
  for (const std::string& id : ids) {
    const fs::path staging = parent / id, lock = parent / (id + std::string(kLockSuffix)),
                   new_lock = parent / (id + std::string(kNewLockSuffix)),
                   old = parent / (id + std::string(kOldSuffix));
    const std::string owner = id.substr(prefix.size());
    const bool legacy = !owner.empty() && std::all_of(owner.begin(), owner.end(), ::isdigit);
    if (LockHeld(lock) || LockHeld(new_lock)) continue;
    if (legacy && !fs::exists(lock, ec)) {  // a staging name of an older qocsim: PID only
      const long pid = std::strtol(owner.c_str(), nullptr, 10);
      if (pid == ::getpid() || ::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
    }
    if (fs::exists(old, ec)) {
      if (!fs::exists(target, ec)) fs::rename(old, target, ec);
      fs::remove_all(old, ec);
    }
    fs::remove_all(staging, ec);
    fs::remove(lock, ec);
    fs::remove(new_lock, ec);
  }
}

// The files a published output lists in its marker, or nullopt when it has none.
std::optional<std::set<std::string>> ListedFiles(const fs::path& dir) {
  std::ifstream in(dir / kOutputMarker);
  if (!in) return std::nullopt;
  std::set<std::string> files;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line[0] != '#') files.insert(line);
  }
  return files;
}

// The target must hold only what its marker lists (regular files and their directories): a file
// the user added, or a link, is named and refused, never deleted by the replacement.
Status CheckOnlyListedFiles(const fs::path& dir, const fs::path& shown, std::string_view flag) {
  std::error_code ec;
  const fs::file_status status = fs::symlink_status(dir, ec);
  if (status.type() == fs::file_type::not_found) return Ok{};
  if (!fs::is_directory(status)) {  // a live link was resolved by Normalised: this one dangles
    return BadInput(fmt::format("'{}' exists and is not a directory ({})", shown.string(),
                                fs::is_symlink(status) ? "a link to nothing" : "a file"),
                    AtFlag(std::string(flag)));
  }
  struct stat here {
  }, above{};
  if (::stat(dir.c_str(), &here) == 0 && ::stat(dir.parent_path().c_str(), &above) == 0 &&
      here.st_dev != above.st_dev) {
    return BadInput(fmt::format("'{}' is a mount point, which cannot be replaced: give a "
                                "directory inside it",
                                shown.string()),
                    AtFlag(std::string(flag)));
  }
  if (fs::is_empty(dir, ec)) return Ok{};
  const auto listed = ListedFiles(dir);
  if (!listed) {
    return BadInput(
        fmt::format("'{}' holds files qocsim did not write (no {} in it); a command replaces "
                    "its output directory whole: give a new or empty directory",
                    shown.string(), kOutputMarker),
        AtFlag(std::string(flag)));
  }
  std::set<std::string> dirs;
  for (const auto& f : *listed) {
    for (fs::path p = fs::path(f).parent_path(); !p.empty(); p = p.parent_path()) {
      dirs.insert(p.string());
    }
  }
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::end(it);
       it.increment(ec)) {
    const std::string rel = it->path().lexically_relative(dir).string();
    const fs::file_status st = it->symlink_status(ec);
    const bool ours = rel == kOutputMarker || (fs::is_regular_file(st) && listed->count(rel)) ||
                      (fs::is_directory(st) && dirs.count(rel));
    if (!ours) {
      return BadInput(fmt::format("'{}' holds {}, which the earlier qocsim output there did not "
                                  "write; move it out (a rerun replaces the directory whole)",
                                  shown.string(), rel),
                      AtFlag(std::string(flag)));
    }
  }
  if (ec)
    return RuntimeFailure(fmt::format("cannot list: {}", ec.message()), AtFile(shown.string()));
  return Ok{};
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

std::string UniqueSuffix() {
  std::random_device device;
  return fmt::format("{}.{:08x}", static_cast<long>(::getpid()), device());
}

fs::path TemporarySibling(const fs::path& path) {
  return path.parent_path() / fmt::format(".{}.tmp.{}{}", path.filename().string(), UniqueSuffix(),
                                          path.extension().string());
}

Status WriteFileAtomically(const fs::path& path, std::string_view content) {
  const fs::path tmp = TemporarySibling(path);
  RegisterTemporary(tmp.string());  // an interrupt removes it (core/cleanup.h)
  Status st = WriteAll(tmp, content);
  if (st.ok()) {
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) {
      fs::remove(tmp, ec);
      st = RuntimeFailure(fmt::format("cannot rename into place: {}", ec.message()),
                          AtFile(path.string()));
    }
  }
  ReleaseTemporary(tmp.string());
  return st;
}

Result<bool> CreateFileExclusively(const fs::path& path, std::string_view content) {
  const fs::path tmp = TemporarySibling(path);
  RegisterTemporary(tmp.string());
  Status st = WriteAll(tmp, content);
  bool created = false;
  if (st.ok()) {
    if (::link(tmp.c_str(), path.c_str()) == 0) {
      created = true;
    } else if (errno != EEXIST) {
      st = RuntimeFailure(fmt::format("cannot create: {}", std::strerror(errno)),
                          AtFile(path.string()));
    }
  }
  std::error_code ec;
  fs::remove(tmp, ec);
  ReleaseTemporary(tmp.string());
  if (!st.ok()) return st.error();
  return created;
}

Status CheckOutputFile(const fs::path& path, std::string_view flag) {
  if (path.empty() || !path.has_filename())
    return BadInput("is not a file path", AtFlag(std::string(flag)));
  if (fs::is_directory(path)) {
    return BadInput(fmt::format("'{}' is a directory: give a file path", path.string()),
                    AtFlag(std::string(flag)));
  }
  const fs::path dir = Normalised(path).parent_path();
  QOCSIM_TRY(CreateDirectories(dir));
  return CheckWritableDirectory(dir, "directory of " + std::string(flag));
}

Result<OutputDir> OutputDir::Open(const fs::path& target, std::string_view flag) {
  // Every command names its output directory; an empty one would name nothing.
  if (target.empty())
    return BadInput("is an empty path: give a directory", AtFlag(std::string(flag)));
  const fs::path abs = Normalised(target);
  if (!abs.has_filename() || abs == abs.root_path()) {
    return BadInput(
        fmt::format("'{}' cannot be replaced: give a directory of its own", target.string()),
        AtFlag(std::string(flag)));
  }
  std::error_code ec;
  const fs::path parent = abs.parent_path();
  QOCSIM_TRY(CreateDirectories(parent));
  QOCSIM_TRY(CheckWritableDirectory(parent, "directory of the output directory"));
  const std::string name = abs.filename().string();
  RecoverStaleStaging(parent, abs, name);
  QOCSIM_TRY(CheckOnlyListedFiles(abs, target, flag));
  if (fs::exists(abs, ec)) QOCSIM_TRY(CheckWritableDirectory(abs, "output directory"));
  // The lock first, as ID.lock.new, locked, then renamed: no other process sees ID.lock unlocked
  // while its owner lives, nor a staging directory without its lock. A sweeper may remove the new
  // lock in the instant between its creation and its flock: then this takes another ID.
  std::string id;
  fs::path lock, staging;
  int fd = -1;
  for (int attempt = 0; attempt < 4 && fd < 0; ++attempt) {
    id = fmt::format(".{}.staging.{}", name, UniqueSuffix());
    lock = parent / (id + std::string(kLockSuffix));
    staging = parent / id;
    const fs::path new_lock = parent / (id + std::string(kNewLockSuffix));
    RegisterTemporary(new_lock.string());  // an interrupt removes it (core/cleanup.h)
    fd = ::open(new_lock.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    const bool locked = fd >= 0 && ::flock(fd, LOCK_EX | LOCK_NB) == 0 &&
                        ::rename(new_lock.c_str(), lock.c_str()) == 0;
    const int error = errno;
    ReleaseTemporary(new_lock.string());
    if (!locked) {
      if (fd >= 0) ::close(fd);
      fd = -1;
      ::unlink(new_lock.c_str());
      if (error == ENOENT) continue;  // swept away before its flock: another ID
      return BadInput(fmt::format("cannot stage the output beside it in {}: {}", parent.string(),
                                  std::strerror(error)),
                      AtFlag(std::string(flag)));
    }
  }
  if (fd < 0) {
    return BadInput(fmt::format("cannot stage the output beside it in {}", parent.string()),
                    AtFlag(std::string(flag)));
  }
  OutputDir out(abs, staging, lock, fd, flag);
  if (!fs::create_directory(staging, ec) || ec) {
    return BadInput(
        fmt::format("cannot stage the output beside it in {}: {}", parent.string(), ec.message()),
        AtFlag(std::string(flag)));
  }
  // An interrupt removes both (core/cleanup.h), in this order: the lock last.
  RegisterTemporary(staging.string());
  RegisterTemporary(lock.string());
  return out;
}

OutputDir::OutputDir(OutputDir&& o) noexcept
    : target_(std::move(o.target_)),
      staging_(std::move(o.staging_)),
      lock_(std::move(o.lock_)),
      lock_fd_(o.lock_fd_),
      flag_(std::move(o.flag_)) {
  o.staging_.clear();
  o.lock_.clear();
  o.lock_fd_ = -1;
}

OutputDir::~OutputDir() { Release(); }

void OutputDir::Release() {
  std::error_code ec;
  if (!staging_.empty()) {
    fs::remove_all(staging_, ec);
    ReleaseTemporary(staging_.string());
    staging_.clear();
  }
  if (!lock_.empty()) {
    fs::remove(lock_, ec);
    ReleaseTemporary(lock_.string());
    lock_.clear();
  }
  if (lock_fd_ >= 0) ::close(lock_fd_);
  lock_fd_ = -1;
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
  // Again, just before replacing it: a file put into the target while the run worked is kept.
  QOCSIM_TRY(CheckOnlyListedFiles(target_, target_, flag_));
  QOCSIM_TRY(WriteAll(staging_ / kOutputMarker, FileList(staging_)));
  std::error_code ec;
  const std::string where = target_.string();
  if (!fs::exists(target_, ec)) {
    fs::rename(staging_, target_, ec);
    if (ec)
      return RuntimeFailure(fmt::format("cannot move into place: {}", ec.message()), AtFile(where));
  } else if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) !=
             0) {
    if (errno != EINVAL && errno != ENOSYS) {
      return RuntimeFailure(fmt::format("cannot move into place: {}", std::strerror(errno)),
                            AtFile(where));
    }
    // A file system without an atomic exchange: two renames, the earlier run kept until then
    // (a kill between them is repaired by the next Open: RecoverStaleStaging).
    const fs::path old =
        target_.parent_path() / (staging_.filename().string() + std::string(kOldSuffix));
    fs::rename(target_, old, ec);
    if (!ec) fs::rename(staging_, target_, ec);
    if (ec)
      return RuntimeFailure(fmt::format("cannot move into place: {}", ec.message()), AtFile(where));
    fs::remove_all(old, ec);
  }
  // After an exchange the staging name holds the earlier run: removed with it, then the lock.
  Release();
  return Ok{};
}

}  // namespace qocsim::core
