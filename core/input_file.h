#pragma once
// Every file qocsim reads goes through here: a regular file only (a FIFO would block forever, a
// device like /dev/zero never ends, a directory is not data), no larger than the caller's cap.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/result.h"

namespace qocsim::core {

// The whole file. `what` names it in errors ("histogram file"); an error's `where` is the path.
Result<std::string> ReadInputFile(const std::string& path, std::uintmax_t max_bytes,
                                  const char* what);

inline constexpr std::uintmax_t kMiB = 1024 * 1024;

// The offset of the first byte that is not part of well-formed UTF-8 (RFC 3629: no overlong
// forms, no surrogates, nothing above U+10FFFF), or nullopt when all of `text` is.
std::optional<std::size_t> FirstInvalidUtf8(std::string_view text);

// A YAML input file (scene, sweep spec, suite) whole: it must be UTF-8, as YAML is; an error
// names the file and the line of the first bad byte.
Result<std::string> ReadYamlFile(const std::string& path, std::uintmax_t max_bytes,
                                 const char* what);

// One CSV line of exactly `count` finite numbers separated by commas (spaces around them and a
// trailing '\r' allowed); nullopt for anything else: a missing or extra column, text, NaN, inf.
std::optional<std::vector<double>> ParseCsvNumbers(std::string_view line, std::size_t count);

}  // namespace qocsim::core
