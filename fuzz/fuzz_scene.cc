// The scene reader and the model compile behind `qocsim validate`: any text is a scene or a
// clear error, never a crash, a hang or a leak.
#include "fuzz/fuzz_input.h"
#include "sim/experiment.h"
#include "sim/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = qocsim::fuzz::WriteInput(
      "scene.yaml", std::string_view(reinterpret_cast<const char*>(data), size));
  auto scene = qocsim::sim::LoadScene(path);
  // The compile is checked for fleets a fuzz run can afford (the layout is O(N^2) in overlaps).
  if (scene.ok() && scene->robots_count() <= 200) {
    (void)qocsim::sim::CompileExperiment(*scene, qocsim::sim::Stage::kModel);
  }
  return 0;
}
