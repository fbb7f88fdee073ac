#pragma once
// An append-only file of records, one per line. A record is in the kernel when Append returns
// (a process killed at any instant, SIGKILL included, loses none) and on disk (fdatasync) within
// `sync_interval` of it, or at Sync() and on destruction (group commit: one sync for the records
// of an interval, not one each). A power loss can lose the records of the last interval: a
// sweep redoes them when resumed. A last line cut short has no newline; Open drops it. Each line
// carries its record's CRC32C: a record changed on disk is an error naming its line, never read.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

#include "core/result.h"

namespace qocsim::core {

// Where a record lies in its journal file (its checksum follows it).
struct RecordSpan {
  std::uint64_t offset = 0, size = 0;
};

class Journal {
 public:
  // Opens `path` for appending, creating it, locked against a second writer; a torn last line
  // is cut off first.
  static Result<Journal> Open(const std::filesystem::path& path, double sync_interval_s = 1.0);
  Journal(Journal&& o) noexcept
      : fd_(o.fd_),
        path_(std::move(o.path_)),
        interval_(o.interval_),
        last_sync_(o.last_sync_),
        unsynced_(o.unsynced_),
        size_(o.size_) {
    o.fd_ = -1;
  }
  Journal& operator=(Journal&&) = delete;
  Journal(const Journal&) = delete;
  ~Journal();

  // Appends one record (no newline in it): where it lies in the file. Not thread-safe.
  Result<RecordSpan> Append(std::string_view record);
  // Every record appended so far on disk.
  Status Sync();

 private:
  Journal(int fd, std::filesystem::path path, double interval)
      : fd_(fd), path_(std::move(path)), interval_(interval) {}
  int fd_;
  std::filesystem::path path_;
  double interval_;       // [s]; 0: every record synced before Append returns
  double last_sync_ = 0;  // steady clock [s]
  bool unsynced_ = false;
  std::uint64_t size_ = 0;  // of the file: where the next record goes
};

// Calls visit(record, span) for every complete line of a journal, in file order, without holding
// the file in memory; a torn last line is skipped. Stops at the first error visit returns.
Status ForEachRecord(const std::filesystem::path& path,
                     const std::function<Status(std::string_view, RecordSpan)>& visit);
// One record read back from its span.
Result<std::string> ReadRecord(const std::filesystem::path& path, RecordSpan span);

}  // namespace qocsim::core
