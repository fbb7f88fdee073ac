#pragma once
// Output files are written to a temporary name beside the target and renamed into place, so an
// interrupted or failed run never leaves a half-written file or clobbers an earlier good one.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "core/result.h"

namespace qocsim::core {

Status WriteFileAtomically(const std::filesystem::path& path, std::string_view content);

// Creates the directory (and parents) and checks that it can be written, or says why not.
Status EnsureDirectory(const std::filesystem::path& dir);

// A set of files that appear together or not at all: each is staged under a temporary name and
// all are renamed in Commit(). Destroyed before Commit(), it removes what it staged.
class OutputSet {
 public:
  explicit OutputSet(std::filesystem::path dir) : dir_(std::move(dir)) {}
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  Status Stage(const std::string& name, std::string_view content);
  Status Commit();
  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path dir_;
  std::vector<std::pair<std::filesystem::path, std::filesystem::path>> staged_;  // tmp, final
};

}  // namespace qocsim::core
