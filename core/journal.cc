#include "core/journal.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <boost/crc.hpp>
#include <cerrno>
#include <cstring>
#include <vector>

namespace qocsim::core {
namespace {

Error SystemError(const std::filesystem::path& path, const char* what) {
  return RuntimeFailure(fmt::format("cannot {}: {}", what, std::strerror(errno)),
                        AtFile(path.string()));
}

// The length of the file up to and including its last newline.
Result<std::uint64_t> CompleteLength(int fd, const std::filesystem::path& path) {
  struct stat st {};
  if (::fstat(fd, &st) != 0) return SystemError(path, "stat");
  if (!S_ISREG(st.st_mode))
    return BadInput("a journal must be a regular file", AtFile(path.string()));
  std::uint64_t end = static_cast<std::uint64_t>(st.st_size);
  char buffer[4096];
  while (end > 0) {
    const std::uint64_t from = end > sizeof buffer ? end - sizeof buffer : 0;
    const auto n = static_cast<std::size_t>(end - from);
    if (::pread(fd, buffer, n, static_cast<off_t>(from)) != static_cast<ssize_t>(n)) {
      return SystemError(path, "read");
    }
    for (std::size_t i = n; i > 0; --i) {
      if (buffer[i - 1] == '\n') return from + i;
    }
    end = from;
  }
  return std::uint64_t{0};
}

// A line is the record, a tab and the record's CRC32C in 8 hex digits.
constexpr std::size_t kChecksumSize = 9;

std::string Checksum(std::string_view record) {
  boost::crc_optimal<32, 0x1EDC6F41, 0xFFFFFFFF, 0xFFFFFFFF, true, true> crc;  // CRC32C
  crc.process_bytes(record.data(), record.size());
  return fmt::format("\t{:08x}", crc.checksum());
}

// The record of a whole line (without its newline), or an error when its checksum does not hold.
Result<std::string_view> Verified(std::string_view line, const std::filesystem::path& path,
                                  const std::string& where) {
  if (line.size() >= kChecksumSize && line[line.size() - kChecksumSize] == '\t') {
    const std::string_view record = line.substr(0, line.size() - kChecksumSize);
    if (line.substr(record.size()) == Checksum(record)) return record;
  }
  return BadInput(
      "a journal record is damaged (its checksum does not match); it is not used: "
      "delete that line to redo its item",
      AtFile(fmt::format("{}:{}", path.string(), where)));
}

}  // namespace

namespace {
double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

Result<Journal> Journal::Open(const std::filesystem::path& path, double sync_interval_s) {
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return SystemError(path, "open the journal");
  Journal journal(fd, path, sync_interval_s);
  journal.last_sync_ = Now();
  // Two processes appending to one journal would each skip the other's work: the second is refused.
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    return BadInput("another process is writing this journal (the same sweep or shard is running)",
                    AtFile(path.string()));
  }
  auto complete = CompleteLength(fd, path);
  if (!complete.ok()) return complete.error();
  if (::ftruncate(fd, static_cast<off_t>(*complete)) != 0 || ::fsync(fd) != 0) {
    return SystemError(path, "cut the torn last record");
  }
  if (::lseek(fd, 0, SEEK_END) < 0) return SystemError(path, "seek");
  journal.size_ = *complete;
  // The directory entry of a new journal must be durable too.
  const int dir = ::open(path.parent_path().empty() ? "." : path.parent_path().c_str(),
                         O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
  return journal;
}

Journal::~Journal() {
  if (fd_ < 0) return;
  if (unsynced_) ::fdatasync(fd_);
  ::close(fd_);
}

Status Journal::Sync() {
  if (unsynced_ && ::fdatasync(fd_) != 0) return SystemError(path_, "sync the journal");
  unsynced_ = false;
  last_sync_ = Now();
  return Ok{};
}

Result<RecordSpan> Journal::Append(std::string_view record) {
  if (record.find('\n') != std::string_view::npos) {
    return RuntimeFailure("a journal record holds a newline", AtFile(path_.string()));
  }
  std::string line(record);
  line += Checksum(record);
  line += '\n';
  for (std::size_t done = 0; done < line.size();) {
    const ssize_t n = ::write(fd_, line.data() + done, line.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return SystemError(path_, "append to the journal");
    done += static_cast<std::size_t>(n);
  }
  const RecordSpan span{size_, record.size()};
  size_ += line.size();
  unsynced_ = true;
  if (Now() - last_sync_ >= interval_) QOCSIM_TRY(Sync());
  return span;
}

Status ForEachRecord(const std::filesystem::path& path,
                     const std::function<Status(std::string_view, RecordSpan)>& visit) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0)
    return BadInput(fmt::format("cannot open: {}", std::strerror(errno)), AtFile(path.string()));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    return BadInput("a journal must be a regular file", AtFile(path.string()));
  }
  std::vector<char> buffer(1 << 20);
  std::string pending;  // the start of a line that continues in the next block
  std::uint64_t line_start = 0, offset = 0, line_number = 0;
  for (;;) {
    const ssize_t n = ::read(fd, buffer.data(), buffer.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return SystemError(path, "read the journal");
    if (n == 0) return Ok{};  // what is pending is a torn last line
    std::size_t from = 0;
    for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
      if (buffer[i] != '\n') continue;
      pending.append(buffer.data() + from, i - from);
      auto record = Verified(pending, path, std::to_string(++line_number));
      if (!record.ok()) return record.error();
      const RecordSpan span{line_start, record->size()};
      if (auto st2 = visit(*record, span); !st2.ok()) return st2;
      line_start = offset + i + 1;
      pending.clear();
      from = i + 1;
    }
    pending.append(buffer.data() + from, static_cast<std::size_t>(n) - from);
    offset += static_cast<std::uint64_t>(n);
  }
}

Result<std::string> ReadRecord(const std::filesystem::path& path, RecordSpan span) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0)
    return BadInput(fmt::format("cannot open: {}", std::strerror(errno)), AtFile(path.string()));
  std::string line(span.size + kChecksumSize, '\0');
  const ssize_t n = ::pread(fd, line.data(), line.size(), static_cast<off_t>(span.offset));
  ::close(fd);
  if (n != static_cast<ssize_t>(line.size())) return SystemError(path, "read a journal record");
  auto record = Verified(line, path, fmt::format("byte {}", span.offset));
  if (!record.ok()) return record.error();
  return std::string(*record);
}

}  // namespace qocsim::core
