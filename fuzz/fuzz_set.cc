// --set key=value overrides on a shipped scene: each NUL-separated part is one override.
#include "fuzz/fuzz_input.h"
#include "sim/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string base =
      qocsim::fuzz::WriteInput("base.yaml", "robots:\n  count: 8\nscheduler:\n  table_runs: 3\n");
  std::vector<std::string> overrides;
  for (auto part : qocsim::fuzz::SplitAtNul(data, size)) overrides.emplace_back(part);
  (void)qocsim::sim::LoadScene(base, overrides);
  return 0;
}
