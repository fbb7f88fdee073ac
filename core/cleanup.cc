#include "core/cleanup.h"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>

namespace qocsim::core {
namespace {

// Fixed slots: the handler may only read plain memory and call async-signal-safe functions.
constexpr int kSlots = 256, kPathMax = 4096;
struct Slot {
  std::atomic<int> state{0};  // 0 free, 1 being written, 2 registered
  char path[kPathMax];
};
Slot g_files[kSlots];
std::atomic<pid_t> g_children[16];

// Removes the tree under directory fd `dir` with system calls only (no allocation): a staging
// directory holds files and a level or two of subdirectories (frames/).
void RemoveTreeAt(int dir, int depth) {
  alignas(8) char buf[4096];
  for (;;) {
    const long n = ::syscall(SYS_getdents64, dir, buf, sizeof buf);
    if (n <= 0) return;
    for (long off = 0; off < n;) {
      const auto* d = reinterpret_cast<const struct dirent64*>(buf + off);
      off += d->d_reclen;
      const char* name = d->d_name;
      if (name[0] == '.' && (name[1] == 0 || (name[1] == '.' && name[2] == 0))) continue;
      if (d->d_type == DT_DIR && depth < 8) {
        const int sub = ::openat(dir, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
        if (sub >= 0) {
          RemoveTreeAt(sub, depth + 1);
          ::close(sub);
        }
        ::unlinkat(dir, name, AT_REMOVEDIR);
      } else {
        ::unlinkat(dir, name, 0);
      }
    }
  }
}

void RemovePath(const char* path) {
  if (::unlink(path) == 0 || (errno != EISDIR && errno != EPERM)) return;
  // A pass may miss entries removed while it reads: a few passes, until the directory goes.
  for (int pass = 0; pass < 3; ++pass) {
    const int dir = ::open(path, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    if (dir < 0) return;
    RemoveTreeAt(dir, 0);
    ::close(dir);
    if (::rmdir(path) == 0) return;
  }
}

void OnInterrupt(int sig) {
  // Children first (ffmpeg must not go on writing into a staging directory), then the files.
  for (auto& c : g_children) {
    const pid_t pid = c.load();
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
  }
  for (Slot& s : g_files) {
    if (s.state.load() == 2) RemovePath(s.path);
  }
  ::_exit(128 + sig);
}

}  // namespace

void InstallInterruptCleanup() {
  struct sigaction sa {};
  sa.sa_handler = OnInterrupt;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool RegisterTemporary(const std::string& path) {
  if (path.size() + 1 > static_cast<std::size_t>(kPathMax)) return false;
  for (Slot& s : g_files) {
    int expected = 0;
    if (s.state.compare_exchange_strong(expected, 1)) {
      std::memcpy(s.path, path.c_str(), path.size() + 1);
      s.state.store(2);
      return true;
    }
  }
  return false;
}

void ReleaseTemporary(const std::string& path) {
  for (Slot& s : g_files) {
    if (s.state.load() == 2 && path == s.path) {
      s.state.store(0);
      return;
    }
  }
}

void RegisterChild(pid_t pid) {
  for (auto& c : g_children) {
    pid_t expected = 0;
    if (c.compare_exchange_strong(expected, pid)) return;
  }
}

void ReleaseChild(pid_t pid) {
  for (auto& c : g_children) {
    pid_t expected = pid;
    if (c.compare_exchange_strong(expected, 0)) return;
  }
}

}  // namespace qocsim::core
