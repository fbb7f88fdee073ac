#include "core/atomic_file.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "core/cleanup.h"

namespace qocsim::core {
namespace fs = std::filesystem;
namespace {

fs::path TempNameFor(const fs::path& path) {
  return path.parent_path() /
         fmt::format(".{}.tmp.{}", path.filename().string(), static_cast<long>(::getpid()));
}

Status WriteAll(const fs::path& path, std::string_view content) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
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

}  // namespace

Status EnsureDirectory(const fs::path& dir) {
  // Every command names its output directory --out; an empty one would name nothing.
  if (dir.empty()) return BadInput("is an empty path: give a directory", "--out");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    return BadInput(fmt::format("cannot create output directory: {}",
                                ec ? ec.message() : "a file of that name exists"),
                    dir.string());
  }
  // Pre-flight: a directory we cannot write to fails now, not after the whole computation.
  if (::access(dir.c_str(), W_OK | X_OK) != 0) {
    return BadInput(fmt::format("cannot write into the output directory: {}", std::strerror(errno)),
                    dir.string());
  }
  return Ok{};
}

Status WriteFileAtomically(const fs::path& path, std::string_view content) {
  OutputSet set(path.parent_path().empty() ? fs::path(".") : path.parent_path());
  QOCSIM_TRY(set.Stage(path.filename().string(), content));
  return set.Commit();
}

OutputSet::~OutputSet() {
  std::error_code ec;
  for (const auto& [tmp, final_path] : staged_) {
    fs::remove(tmp, ec);
    ReleaseTemporary(tmp.string());
  }
}

Status OutputSet::Stage(const std::string& name, std::string_view content) {
  const fs::path final_path = dir_ / name;
  const fs::path tmp = TempNameFor(final_path);
  RegisterTemporary(tmp.string());  // an interrupt removes it (core/cleanup.h)
  if (auto st = WriteAll(tmp, content); !st.ok()) {
    ReleaseTemporary(tmp.string());
    return st;
  }
  staged_.emplace_back(tmp, final_path);
  return Ok{};
}

Status OutputSet::Commit() {
  for (const auto& [tmp, final_path] : staged_) {
    std::error_code ec;
    fs::rename(tmp, final_path, ec);
    ReleaseTemporary(tmp.string());
    if (ec) {
      return RuntimeFailure(fmt::format("cannot rename into place: {}", ec.message()),
                            final_path.string());
    }
  }
  staged_.clear();
  return Ok{};
}

}  // namespace qocsim::core
