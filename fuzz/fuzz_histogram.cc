// The measured-delay files, every format by auto-detection (docs/model.md §4b): a law or a
// clear error; a law's draws and quantiles are never negative.
#include <cstdlib>

#include "core/random.h"
#include "fuzz/fuzz_input.h"
#include "network/delay_law.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  qocsim::network::DelayLawConfig config;
  config.kind = qocsim::network::DelayLawKind::kEmpirical;
  config.histogram_csv = qocsim::fuzz::WriteInput(
      "h.csv", std::string_view(reinterpret_cast<const char*>(data), size));
  config.unit = qocsim::network::TimeUnit::kMs;  // for the formats that carry none
  if (size > 0 && data[0] == '<') config.unit = qocsim::network::TimeUnit::kUnset;  // XML's own
  auto law = qocsim::network::MakeDelayLaw(config);
  if (law.ok()) {
    qocsim::core::RandomStream rng(1, {2});
    for (int k = 0; k < 16; ++k) {
      if ((*law)->Sample(rng) < 0) std::abort();  // a delay is never negative
    }
    if (!((*law)->Quantile(0.5) >= 0.0)) std::abort();
  }
  return 0;
}
