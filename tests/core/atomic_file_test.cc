#include "core/atomic_file.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/file.h>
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
    EXPECT_EQ(Entries(parent), 2u);  // the staging sibling and its lock only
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

// A rerun into an earlier output that holds a file the user added (or a link) is refused naming
// it, at open and again at publish, and the file is kept.
TEST(OutputDir, ARerunOverAUserAddedFileIsRefusedAndKeepsIt) {
  const fs::path parent = Scratch("user_file");
  const fs::path run = parent / "run";
  auto publish = [&]() -> Status {
    auto out = OutputDir::Open(run);
    if (!out.ok()) return out.error();
    QOCSIM_TRY(out->Write("metrics.json", "{}"));
    QOCSIM_TRY(out->Write("frames/f0.png", "png"));
    return out->Publish();
  };
  ASSERT_TRUE(publish().ok());
  ASSERT_TRUE(publish().ok());  // a rerun over its own files: fine
  std::ofstream(run / "notes.txt") << "mine";
  Status st = publish();
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().where, "--out");
  EXPECT_NE(st.error().message.find("notes.txt"), std::string::npos) << st.error().message;
  EXPECT_EQ(Read(run / "notes.txt"), "mine");
  fs::remove(run / "notes.txt");
  fs::create_directory_symlink(parent, run / "frames" / "link");  // a link is not ours either
  EXPECT_FALSE(publish().ok());
  fs::remove(run / "frames" / "link");
  // A file put into the target while the run works: refused at publish, kept.
  auto out = OutputDir::Open(run);
  ASSERT_TRUE(out.ok());
  ASSERT_TRUE(out->Write("metrics.json", "{\"new\": 1}").ok());
  std::ofstream(run / "frames" / "late.txt") << "mine too";
  st = out->Publish();
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("frames/late.txt"), std::string::npos) << st.error().message;
  EXPECT_EQ(Read(run / "frames" / "late.txt"), "mine too");
  EXPECT_EQ(Read(run / "metrics.json"), "{}");  // the earlier output as it was
  // The refusal at publish names the option that named the target.
  ASSERT_FALSE(OutputDir::Open(run, "--frames").ok());
  fs::remove(run / "frames" / "late.txt");
  auto frames = OutputDir::Open(run, "--frames");
  ASSERT_TRUE(frames.ok()) << frames.error().What();
  std::ofstream(run / "late.txt") << "mine";
  st = frames->Publish();
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().where, "--frames");
  fs::remove_all(parent);
}

// Liveness is a flock, not a PID: a staging directory whose lock is held stays, one whose lock
// is free is litter.
TEST(OutputDir, AStagingDirectoryIsLiveWhileItsLockIsHeld) {
  const fs::path parent = Scratch("locked");
  const fs::path live = parent / ".run.staging.1.00000001", dead = parent / ".run.staging.1.2";
  for (const fs::path& d : {live, dead}) {
    fs::create_directories(d);
    std::ofstream(d.string() + ".lock") << "";
  }
  const int fd = ::open((live.string() + ".lock").c_str(), O_RDONLY);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX), 0);  // another owner, alive (another PID namespace or host)
  {
    auto out = OutputDir::Open(parent / "run");
    ASSERT_TRUE(out.ok());
  }
  EXPECT_TRUE(fs::exists(live));
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_FALSE(fs::exists(dead.string() + ".lock"));
  ::close(fd);
  fs::remove_all(parent);
}

// Without rename-exchange (NFS) publish renames twice; a kill between them leaves the target
// gone and the earlier output under ID.old. The next run puts it back before anything else.
TEST(OutputDir, TheNextRunRepairsAPublishCutBetweenItsTwoRenames) {
  const fs::path parent = Scratch("cut_publish");
  const fs::path run = parent / "run";
  {
    auto first = OutputDir::Open(run);
    ASSERT_TRUE(first.ok());
    ASSERT_TRUE(first->Write("a.txt", "earlier").ok());
    ASSERT_TRUE(first->Publish().ok());
  }
  const std::string id = ".run.staging.77.0badf00d";
  fs::rename(run, parent / (id + ".old"));  // the first rename happened
  fs::create_directories(parent / id);      // the new output, complete but not in place
  std::ofstream(parent / id / "a.txt") << "newer";
  std::ofstream(parent / (id + ".lock")) << "";  // its owner killed: nobody holds the lock
  auto out = OutputDir::Open(run);
  ASSERT_TRUE(out.ok()) << out.error().What();
  EXPECT_EQ(Read(run / "a.txt"), "earlier");
  EXPECT_FALSE(fs::exists(parent / (id + ".old")));
  EXPECT_FALSE(fs::exists(parent / id));
  fs::remove_all(parent);
}

TEST(OutputDir, RefusesADanglingLinkAndAMountPointBeforeAnyWork) {
  const fs::path parent = Scratch("targets");
  fs::create_directory_symlink(parent / "nowhere", parent / "dangling");
  auto dangling = OutputDir::Open(parent / "dangling");
  ASSERT_FALSE(dangling.ok());
  EXPECT_NE(dangling.error().message.find("link"), std::string::npos);
  EXPECT_EQ(dangling.error().code, ErrorCode::kBadInput);
  auto mount = OutputDir::Open("/proc");
  ASSERT_FALSE(mount.ok());
  EXPECT_EQ(mount.error().code, ErrorCode::kBadInput);
  fs::remove_all(parent);
}

TEST(CreateFileExclusively, OnlyTheFirstCreatesAndTheFileIsWhole) {
  const fs::path parent = Scratch("exclusive");
  EXPECT_TRUE(*CreateFileExclusively(parent / "claim", "first"));
  EXPECT_FALSE(*CreateFileExclusively(parent / "claim", "second"));
  EXPECT_EQ(Read(parent / "claim"), "first");
  EXPECT_EQ(Entries(parent), 1u);  // no temporary left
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
