#include "core/parallel.h"

#include <sched.h>

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <system_error>
#include <thread>
#include <vector>

namespace qocsim::core {

unsigned DefaultThreadCount() {
  // The cores this process may run on (taskset, a Slurm allocation, a container's cpuset), not
  // the machine's: more workers than that only time-slice.
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  if (sched_getaffinity(0, sizeof(allowed), &allowed) == 0) {
    return std::max(1, CPU_COUNT(&allowed));
  }
  return std::max(1u, std::thread::hardware_concurrency());
}

void ParallelFor(std::size_t count, unsigned threads, const std::function<void(std::size_t)>& body,
                 const std::function<void(std::size_t)>& on_done) {
  // More workers than cores never helps CPU-bound work, and results do not depend on it.
  threads = threads == 0 ? DefaultThreadCount() : std::min(threads, DefaultThreadCount());
  threads = static_cast<unsigned>(std::min<std::size_t>(threads, std::max<std::size_t>(count, 1)));
  std::atomic<std::size_t> next{0};
  std::size_t done = 0;
  std::mutex done_mutex;
  std::exception_ptr failure;  // the first; the other workers stop taking indices
  auto worker = [&] {
    try {
      for (std::size_t i = next.fetch_add(1); i < count; i = next.fetch_add(1)) {
        body(i);
        if (on_done) {
          std::lock_guard lock(done_mutex);
          on_done(++done);
        }
      }
    } catch (...) {
      std::lock_guard lock(done_mutex);
      if (!failure) failure = std::current_exception();
      next.store(count);
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) {
    try {
      pool.emplace_back(worker);
    } catch (const std::system_error&) {
      break;  // the system refuses more threads: the ones started take every index
    }
  }
  worker();
  for (auto& th : pool) th.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace qocsim::core
