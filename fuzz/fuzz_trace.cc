// The packet trace (docs/model.md §4b): the fates of 2 robots over 3 periods of 10 ms, or a
// clear error; times never go backwards.
#include <cstdlib>

#include "fuzz/fuzz_input.h"
#include "sim/packet_trace.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = qocsim::fuzz::WriteInput(
      "t.csv", std::string_view(reinterpret_cast<const char*>(data), size));
  auto fates = qocsim::sim::ReadTrace(path, 2, 3, 10'000'000, 0);
  if (fates.ok()) {
    if (fates->size() != 6) std::abort();
    for (const auto& f : *fates) {
      if (f.ul_ns < 0 || f.back_ns < 0 || f.dl_ns < 0) std::abort();
    }
  }
  return 0;
}
