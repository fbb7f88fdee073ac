// The recording `qocsim render` reads: recording.json, NUL, trajectory.csv.
#include "fuzz/fuzz_input.h"
#include "sim/recording.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto parts = qocsim::fuzz::SplitAtNul(data, size);
  qocsim::fuzz::WriteInput("recording.json", parts[0]);
  qocsim::fuzz::WriteInput("trajectory.csv", parts.size() > 1 ? parts[1] : std::string_view());
  (void)qocsim::sim::LoadRecording(qocsim::fuzz::ScratchDir().string());
  return 0;
}
