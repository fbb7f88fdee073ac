#include "core/atomic_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

namespace qocsim::core {
namespace {
namespace fs = std::filesystem;

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(OutputSet, FilesAppearOnlyOnCommit) {
  const fs::path dir = fs::temp_directory_path() / "qocsim_atomic_test";
  fs::remove_all(dir);
  ASSERT_TRUE(EnsureDirectory(dir).ok());
  ASSERT_TRUE(WriteFileAtomically(dir / "a.txt", "old").ok());
  {
    OutputSet set(dir);
    ASSERT_TRUE(set.Stage("a.txt", "new").ok());
    ASSERT_TRUE(set.Stage("b.txt", "b").ok());
    EXPECT_EQ(Read(dir / "a.txt"), "old");
    EXPECT_FALSE(fs::exists(dir / "b.txt"));
    // Destroyed without Commit: nothing changes and no temporary is left behind.
  }
  EXPECT_EQ(Read(dir / "a.txt"), "old");
  EXPECT_FALSE(fs::exists(dir / "b.txt"));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  OutputSet set(dir);
  ASSERT_TRUE(set.Stage("a.txt", "new").ok());
  ASSERT_TRUE(set.Commit().ok());
  EXPECT_EQ(Read(dir / "a.txt"), "new");
  fs::remove_all(dir);
}

TEST(EnsureDirectory, FailsOnAFile) {
  const fs::path file = fs::temp_directory_path() / "qocsim_atomic_test_file";
  ASSERT_TRUE(WriteFileAtomically(file, "x").ok());
  EXPECT_FALSE(EnsureDirectory(file).ok());
  fs::remove(file);
}

// A directory qocsim cannot write into fails at once (before any work), naming it.
TEST(EnsureDirectory, FailsOnADirectoryItCannotWrite) {
  if (::geteuid() == 0) GTEST_SKIP() << "root writes anywhere";
  const fs::path dir = fs::temp_directory_path() / "qocsim_atomic_test_readonly";
  fs::create_directories(dir);
  fs::permissions(dir, fs::perms::owner_read | fs::perms::owner_exec);
  const Status st = EnsureDirectory(dir);
  fs::permissions(dir, fs::perms::owner_all);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().where, dir.string());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace qocsim::core
