// qocsim._render: the functions that draw (qocsim.render, qocsim.compare), in a module of their
// own so that `import qocsim` does not load the GL, font, mesh and video libraries; the package
// imports this one on the first call that draws.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>
#include <vector>

#include "python/gil.h"
#include "python/kwargs.h"
#include "python/video_arguments.h"
#include "viz/compare.h"
#include "viz/video_output.h"

namespace qocsim::python {
namespace {

// qocsim render DIR: returns the number of frames drawn.
std::size_t Render(const std::string& dir, bool force, const py::kwargs& kwargs) {
  viz::VideoOptions video;
  VideoBinder(video).Apply(kwargs, "render");
  video.force = force;
  return WithoutGil([&](Interruptible& interrupt) {
    return viz::RenderRunDirectory(dir, video, interrupt.Progress());  // Ctrl-C between frames
  });
}

// qocsim compare SCENE --panel ...: returns compare.json.
std::string Compare(const std::string& scene, std::vector<std::string> panels,
                    const std::string& out, std::optional<std::uint64_t> seed, bool force,
                    const py::kwargs& kwargs) {
  viz::CompareRequest request;
  VideoBinder(request.video).Apply(kwargs, "compare");
  request.scene = scene;
  request.panels = std::move(panels);
  request.panels_name = "panels";
  request.out = out;
  request.force = force;
  if (seed) request.set.push_back("simulation.seed=" + std::to_string(*seed));
  const nlohmann::ordered_json doc = WithoutGil([&](Interruptible& interrupt) {
    return viz::RunCompare(
        request, [](const std::string&) {}, interrupt.Progress());
  });
  return doc.dump(2);
}

}  // namespace

PYBIND11_MODULE(_render, m) {
  m.doc() = "qocsim's drawing functions (frames, videos): loaded on the first call that draws";
  m.def("render", &Render, py::arg("run_dir"), py::arg("force") = false);
  m.def("compare", &Compare, py::arg("scene"), py::arg("panels"), py::arg("out") = "out/compare",
        py::arg("seed") = py::none(), py::arg("force") = false);
}

}  // namespace qocsim::python
