#pragma once
// An append-only file of records, one per line, each on disk (fdatasync) before Append returns,
// so a process killed at any instant (SIGKILL, power loss) leaves every record it reported
// written whole. A last line cut short by such a kill has no newline; Open drops it.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

#include "core/result.h"

namespace qocsim::core {

class Journal {
 public:
  // Opens `path` for appending, creating it, locked against a second writer; a torn last line
  // is cut off first.
  static Result<Journal> Open(const std::filesystem::path& path);
  Journal(Journal&& o) noexcept : fd_(o.fd_), path_(std::move(o.path_)) { o.fd_ = -1; }
  Journal& operator=(Journal&&) = delete;
  Journal(const Journal&) = delete;
  ~Journal();

  // Appends one record (no newline in it) and makes it durable. Not thread-safe.
  Status Append(std::string_view record);

 private:
  Journal(int fd, std::filesystem::path path) : fd_(fd), path_(std::move(path)) {}
  int fd_;
  std::filesystem::path path_;
};

// Where a record lies in its journal file.
struct RecordSpan {
  std::uint64_t offset = 0, size = 0;
};

// Calls visit(record, span) for every complete line of a journal, in file order, without holding
// the file in memory; a torn last line is skipped. Stops at the first error visit returns.
Status ForEachRecord(const std::filesystem::path& path,
                     const std::function<Status(std::string_view, RecordSpan)>& visit);
// One record read back from its span.
Result<std::string> ReadRecord(const std::filesystem::path& path, RecordSpan span);

}  // namespace qocsim::core
