#include "core/cleanup.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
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

void OnInterrupt(int sig) {
  for (auto& c : g_children) {
    const pid_t pid = c.load();
    if (pid > 0) ::kill(pid, SIGTERM);
  }
  for (Slot& s : g_files) {
    if (s.state.load() == 2) ::unlink(s.path);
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
