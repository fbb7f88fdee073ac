#pragma once
// Work run without the GIL, so other Python threads go on, and Ctrl-C still stops it.
#include <pybind11/pybind11.h>

#include <chrono>
#include <optional>
#include <thread>

#include "control/monte_carlo.h"
#include "python/kwargs.h"

namespace qocsim::python {

// Ctrl-C while the work runs without the GIL: Python's handler only sets a flag, so the caller's
// thread looks at it between work items (every 20 ms at most) and the work stops by exception.
struct Cancelled {};

class Interruptible {
 public:
  control::ProgressFn Progress() {
    return [this](std::size_t, std::size_t) { Poll(); };
  }
  void Poll() {
    if (std::this_thread::get_id() != caller_) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::milliseconds(20)) return;
    last_ = now;
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw Cancelled{};  // KeyboardInterrupt is now set
  }

 private:
  std::thread::id caller_ = std::this_thread::get_id();
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

// Runs `work(interrupt)` without the GIL; raises KeyboardInterrupt when it was cancelled and the
// work's error as ValueError / RuntimeError.
template <typename F>
auto WithoutGil(F&& work) {
  Interruptible interrupt;
  std::optional<decltype(work(interrupt))> result;
  {
    py::gil_scoped_release release;
    try {
      result.emplace(work(interrupt));
    } catch (const Cancelled&) {
    }
  }
  if (!result) throw py::error_already_set();
  if (!result->ok()) Raise(result->error());
  return std::move(**result);
}

}  // namespace qocsim::python
