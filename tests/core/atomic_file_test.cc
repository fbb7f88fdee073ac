#include "core/atomic_file.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include "core/cleanup.h"

namespace qocsim::core {
namespace {
namespace fs = std::filesystem;

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::size_t Entries(const fs::path& dir) {
  return static_cast<std::size_t>(
      std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

// A fresh parent directory per test.
fs::path Scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("qocsim_atomic_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(OutputDir, NothingAppearsBeforePublishAndAnUnpublishedRunLeavesNothing) {
  const fs::path parent = Scratch("unpublished");
  {
    auto out = OutputDir::Open(parent / "run");
    ASSERT_TRUE(out.ok());
    ASSERT_TRUE(out->Write("a.txt", "a").ok());
    ASSERT_TRUE(out->Write("frames/f0.png", "f").ok());
    EXPECT_FALSE(fs::exists(parent / "run"));
    EXPECT_EQ(Entries(parent), 1u);  // the staging sibling only
  }
  EXPECT_EQ(Entries(parent), 0u);
  fs::remove_all(parent);
}

TEST(OutputDir, PublishReplacesAnEarlierRunWholeAndListsItsFiles) {
  const fs::path parent = Scratch("replace");
  {
    auto first = OutputDir::Open(parent / "run");
    ASSERT_TRUE(first.ok());
    ASSERT_TRUE(first->Write("a.txt", "old").ok());
    ASSERT_TRUE(first->Write("frames/f0.png", "stale").ok());
    ASSERT_TRUE(first->Publish().ok());
  }
  EXPECT_EQ(Read(parent / "run" / "a.txt"), "old");
  auto second = OutputDir::Open(parent / "run");
  ASSERT_TRUE(second.ok());
  ASSERT_TRUE(second->Write("a.txt", "new").ok());
  ASSERT_TRUE(second->Write("b.txt", "b").ok());
  EXPECT_EQ(Read(parent / "run" / "a.txt"), "old");  // untouched until published
  ASSERT_TRUE(second->Publish().ok());
  EXPECT_EQ(Read(parent / "run" / "a.txt"), "new");
  EXPECT_FALSE(fs::exists(parent / "run" / "frames"));  // no stale file of the first run
  const std::string marker = Read(parent / "run" / std::string(kOutputMarker));
  EXPECT_NE(marker.find("\na.txt\nb.txt\n"), std::string::npos) << marker;
  EXPECT_EQ(Entries(parent), 1u);  // the earlier run is gone with the staging name
  fs::remove_all(parent);
}

TEST(OutputDir, RefusesADirectoryWithFilesQocsimDidNotWrite) {
  const fs::path parent = Scratch("foreign");
  ASSERT_TRUE(WriteFileAtomically(parent / "thesis.tex", "mine").ok());
  auto out = OutputDir::Open(parent, "--frames");
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.error().where, "--frames");
  EXPECT_NE(out.error().message.find("did not write"), std::string::npos);
  EXPECT_EQ(Read(parent / "thesis.tex"), "mine");
  EXPECT_TRUE(OutputDir::Open(parent / "empty").ok());  // new: fine
  fs::create_directories(parent / "empty");
  EXPECT_TRUE(OutputDir::Open(parent / "empty").ok());  // empty: fine
  fs::remove_all(parent);
}

TEST(OutputDir, FailsOnAFileAnEmptyPathAndTheRoot) {
  const fs::path parent = Scratch("file");
  ASSERT_TRUE(WriteFileAtomically(parent / "f", "x").ok());
  EXPECT_FALSE(OutputDir::Open(parent / "f").ok());
  auto empty = OutputDir::Open("");
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.error().where, "--out");
  EXPECT_FALSE(OutputDir::Open("/").ok());
  EXPECT_EQ(Read(parent / "f"), "x");
  fs::remove_all(parent);
}

// A directory qocsim cannot write into fails at once (before any work), naming it.
TEST(OutputDir, FailsOnADirectoryItCannotWrite) {
  if (::geteuid() == 0) GTEST_SKIP() << "root writes anywhere";
  const fs::path parent = Scratch("readonly");
  fs::permissions(parent, fs::perms::owner_read | fs::perms::owner_exec);
  auto out = OutputDir::Open(parent / "run");
  fs::permissions(parent, fs::perms::owner_all);
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.error().where, parent.string());
  fs::remove_all(parent);
}

TEST(OutputDir, StagesPathsInsideTheTargetOnly) {
  const fs::path parent = Scratch("staged");
  auto out = OutputDir::Open(parent / "run");
  ASSERT_TRUE(out.ok());
  EXPECT_EQ(out->StagedPath(parent / "run" / "v.mp4"), out->staging() / "v.mp4");
  EXPECT_EQ(out->StagedPath(parent / "run" / "x" / ".." / "f"), out->staging() / "f");
  EXPECT_EQ(out->StagedPath(parent / "run"), out->staging());
  EXPECT_TRUE(out->StagedPath(parent / "other.mp4").empty());
  EXPECT_TRUE(out->StagedPath(parent / "runner" / "v.mp4").empty());
  fs::remove_all(parent);
}

TEST(OutputDir, RemovesTheStagingOfAKilledRun) {
  const fs::path parent = Scratch("stale");
  const fs::path stale = parent / ".run.staging.4194305";  // above Linux's pid_max: no such pid
  fs::create_directories(stale / "frames");
  auto out = OutputDir::Open(parent / "run");
  ASSERT_TRUE(out.ok());
  EXPECT_FALSE(fs::exists(stale));
  fs::remove_all(parent);
}

// SIGTERM in the middle of a run: the handler removes the staging tree (files and a frames/
// subdirectory) with system calls only, and the process exits with 143.
TEST(OutputDir, AnInterruptRemovesTheStagingTree) {
  const fs::path parent = Scratch("interrupt");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    InstallInterruptCleanup();
    auto out = OutputDir::Open(parent / "run");
    if (!out.ok()) ::_exit(3);
    for (int f = 0; f < 300; ++f) {
      if (!out->Write("frames/frame_" + std::to_string(f) + ".png", "png").ok()) ::_exit(4);
    }
    (void)out->Write("metrics.json", "{}");
    ::raise(SIGTERM);
    ::_exit(5);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 143);
  EXPECT_EQ(Entries(parent), 0u);
  fs::remove_all(parent);
}

TEST(CheckOutputFile, RefusesADirectoryNamingTheFlag) {
  const fs::path parent = Scratch("check_file");
  auto st = CheckOutputFile(parent, "--video");
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().where, "--video");
  EXPECT_TRUE(CheckOutputFile(parent / "sub" / "v.mp4", "--video").ok());
  fs::remove_all(parent);
}

}  // namespace
}  // namespace qocsim::core
