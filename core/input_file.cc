#include "core/input_file.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>

namespace qocsim::core {

Result<std::string> ReadInputFile(const std::string& path, std::uintmax_t max_bytes,
                                  const char* what) {
  // O_NONBLOCK: opening a FIFO must not wait for a writer; the type is checked on the open file.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int failure = errno;
    Error e =
        BadInput(fmt::format("cannot open {}: {}", what, std::strerror(failure)), AtFile(path));
    e.os_error = failure;
    return e;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return BadInput(fmt::format("the {} is not a regular file", what), AtFile(path));
  }
  if (static_cast<std::uintmax_t>(st.st_size) > max_bytes) {
    ::close(fd);
    return BadInput(fmt::format("the {} is {} bytes, over the limit of {} MiB", what, st.st_size,
                                max_bytes / kMiB),
                    AtFile(path));
  }
  std::string data(static_cast<std::size_t>(st.st_size), '\0');
  std::size_t got = 0;
  while (got < data.size()) {
    const ssize_t n = ::read(fd, data.data() + got, data.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    got += static_cast<std::size_t>(n);
  }
  ::close(fd);
  data.resize(got);  // a file that shrank while read
  return data;
}

std::optional<std::size_t> FirstInvalidUtf8(std::string_view text) {
  const auto* b = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned c = b[i];
    if (c < 0x80) {
      ++i;
      continue;
    }
    std::size_t len = 0;
    unsigned lo = 0x80, hi = 0xBF;  // the allowed range of the second byte
    if (c >= 0xC2 && c <= 0xDF) {
      len = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
      len = 3;
      if (c == 0xE0) lo = 0xA0;  // overlong
      if (c == 0xED) hi = 0x9F;  // surrogates
    } else if (c >= 0xF0 && c <= 0xF4) {
      len = 4;
      if (c == 0xF0) lo = 0x90;  // overlong
      if (c == 0xF4) hi = 0x8F;  // above U+10FFFF
    } else {
      return i;
    }
    if (i + len > n || b[i + 1] < lo || b[i + 1] > hi) return i;
    for (std::size_t k = 2; k < len; ++k) {
      if (b[i + k] < 0x80 || b[i + k] > 0xBF) return i;
    }
    i += len;
  }
  return std::nullopt;
}

Result<std::string> ReadYamlFile(const std::string& path, std::uintmax_t max_bytes,
                                 const char* what) {
  auto text = ReadInputFile(path, max_bytes, what);
  if (!text.ok()) return text.error();
  if (const auto bad = FirstInvalidUtf8(*text)) {
    const auto line = 1 + std::count(text->begin(), text->begin() + static_cast<long>(*bad), '\n');
    return BadInput(
        fmt::format("the {} is not UTF-8 (byte {} is not part of a character)", what, *bad),
        AtFile(fmt::format("{}:{}", path, line)));
  }
  return text;
}

std::optional<std::vector<double>> ParseCsvNumbers(std::string_view line, std::size_t count) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  std::vector<double> values;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    std::string_view cell =
        line.substr(start, comma == std::string_view::npos ? line.npos : comma - start);
    while (!cell.empty() && cell.front() == ' ') cell.remove_prefix(1);
    while (!cell.empty() && cell.back() == ' ') cell.remove_suffix(1);
    double v = 0;
    const auto [ptr, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
    if (cell.empty() || ec != std::errc() || ptr != cell.data() + cell.size() || !std::isfinite(v))
      return std::nullopt;
    values.push_back(v);
    if (values.size() > count) return std::nullopt;
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (values.size() != count) return std::nullopt;
  return values;
}

}  // namespace qocsim::core
