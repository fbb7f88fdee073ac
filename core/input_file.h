#pragma once
// Every file qocsim reads goes through here: a regular file only (a FIFO would block forever, a
// device like /dev/zero never ends, a directory is not data), no larger than the caller's cap.
#include <cstdint>
#include <string>

#include "core/result.h"

namespace qocsim::core {

// The whole file. `what` names it in errors ("histogram file"); an error's `where` is the path.
Result<std::string> ReadInputFile(const std::string& path, std::uintmax_t max_bytes,
                                  const char* what);

inline constexpr std::uintmax_t kMiB = 1024 * 1024;

}  // namespace qocsim::core
