#pragma once
// Fuzz targets feed qocsim's readers through the files they read: the input is written to a
// file of this process (a FIFO or /dev/zero are tested in tests/app, not here).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace qocsim::fuzz {

// A directory of this process under the temporary directory.
inline const std::filesystem::path& ScratchDir() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() /
             ("qocsim_fuzz_" + std::to_string(static_cast<long>(::getpid())));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline std::string WriteInput(const std::string& name, std::string_view data) {
  const std::string path = (ScratchDir() / name).string();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f) {
    std::fwrite(data.data(), 1, data.size(), f);
    std::fclose(f);
  }
  return path;
}

// The input cut at NUL bytes: several texts from one input (a recording's two files, --set lines).
inline std::vector<std::string_view> SplitAtNul(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string_view> parts;
  std::string_view all(reinterpret_cast<const char*>(data), size);
  for (std::size_t start = 0;;) {
    const std::size_t nul = all.find('\0', start);
    parts.push_back(all.substr(start, nul == all.npos ? all.npos : nul - start));
    if (nul == all.npos) break;
    start = nul + 1;
  }
  return parts;
}

}  // namespace qocsim::fuzz
