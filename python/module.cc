// qocsim._qocsim: the library behind the CLI, for Python (the package python/qocsim wraps it).
// Each function fills the request its command fills (api/requests.h), from keyword arguments
// named as the command's flags, so the validation, the messages and the numbers are the CLI's.
#include <fmt/format.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <thread>

#include "api/outputs.h"
#include "api/requests.h"
#include "batch/shard.h"
#include "batch/sweep.h"
#include "control/qoc_table_io.h"
#include "core/resources.h"
#include "python/gil.h"
#include "python/kwargs.h"
#include "python/video_arguments.h"
#include "scheduler/plan_io.h"
#include "sim/experiment.h"
#include "sim/recording.h"
#include "sim/resources.h"
#include "sim/run_io.h"
#include "sim/scene.h"
#include "studies/ablation.h"
#include "studies/paper.h"
#include "viz/compare.h"

namespace qocsim::python {
namespace {

// A numpy array over `values` without a copy: the array owns the vector.
py::array_t<double> Adopt(std::vector<double> values, std::vector<py::ssize_t> shape = {}) {
  auto* owned = new std::vector<double>(std::move(values));
  py::capsule owner(owned, [](void* p) { delete static_cast<std::vector<double>*>(p); });
  if (shape.empty()) shape = {static_cast<py::ssize_t>(owned->size())};
  return py::array_t<double>(shape, owned->data(), owner);
}

// ---- the keyword arguments of each function, from its request's field lists ------------------

KwargsBinder BinderOf(api::TableRequest& r) {
  KwargsBinder b;
  control::Fields(b, r.config);
  return b;
}
template <class Request>  // dimension, tbs: their requests' own field lists
KwargsBinder BinderOf(Request& r) {
  KwargsBinder b;
  api::Fields(b, r);
  return b;
}
KwargsBinder BinderOf(api::ScheduleRequest& r) {
  KwargsBinder b;
  sim::Fields(b, r.config);
  scheduler::Fields(b, r.solve);
  return b;
}
KwargsBinder BinderOf(viz::VideoOptions& v) { return VideoBinder(v); }  // render
KwargsBinder BinderOf(viz::CompareRequest& r) { return VideoBinder(r.video); }
KwargsBinder BinderOf(studies::PaperConfig& c) {
  KwargsBinder b(api::kPaperKeysSwept);
  api::Fields(b, c);
  return b;
}

// `use` of the binder over a default Request (it lives while `use` runs: the binder refers to it).
template <class Request, class F>
auto OverDefault(const F& use) {
  Request r;
  return use(BinderOf(r));
}

// Calls `use` with the keyword-argument binder of `function`, over a default request.
template <class F>
auto WithBinder(const std::string& function, const F& use) {
  if (function == "table") return OverDefault<api::TableRequest>(use);
  if (function == "dimension") return OverDefault<api::DimensionRequest>(use);
  if (function == "tbs") return OverDefault<api::TbsRequest>(use);
  if (function == "schedule") return OverDefault<api::ScheduleRequest>(use);
  if (function == "paper") return OverDefault<studies::PaperConfig>(use);
  if (function == "render") return OverDefault<viz::VideoOptions>(use);
  if (function == "compare") return OverDefault<viz::CompareRequest>(use);
  throw py::value_error("no function '" + function + "' takes field arguments");
}

// The "Keyword arguments" section of a function's docstring.
std::string ArgumentsDoc(const std::string& function) {
  return WithBinder(function, [](const KwargsBinder& b) { return b.Doc(); });
}

// (name, Python type, default text) of each keyword argument, for the .pyi stubs.
py::list Arguments(const std::string& function) {
  return WithBinder(function, [](const KwargsBinder& b) {
    py::list out;
    for (const auto& [name, type, default_text] : b.Arguments()) {
      out.append(py::make_tuple(name, type, default_text));
    }
    return out;
  });
}

// ---- table -------------------------------------------------------------------------------------

// One numpy array per declared column (core::Columns): numbers as float (an empty cell is NaN),
// integers as int64, flags as bool, text as str. Python gives durations in seconds: a column
// NAME_ms becomes NAME, in seconds.
template <class Row, class Rows>
py::dict ColumnArrays(const core::Columns<Row>& columns, const Rows& rows) {
  py::dict out;
  for (const auto& column : columns) {
    std::vector<double> numbers;
    py::list texts;
    for (const Row& row : rows) {
      const core::Cell cell = column.value(row);
      if (const auto* text = std::get_if<std::string>(&cell)) {
        texts.append(*text);
      } else if (const auto* d = std::get_if<double>(&cell)) {
        numbers.push_back(*d);
      } else if (const auto* i = std::get_if<std::int64_t>(&cell)) {
        numbers.push_back(static_cast<double>(*i));
      } else if (const auto* b = std::get_if<bool>(&cell)) {
        numbers.push_back(*b ? 1.0 : 0.0);
      } else {
        numbers.push_back(std::numeric_limits<double>::quiet_NaN());
      }
    }
    std::string name(column.name);
    if (column.unit == "ms" && name.size() > 3 && name.ends_with("_ms")) {
      name.resize(name.size() - 3);
      for (double& v : numbers) v *= 1e-3;
    }
    switch (column.kind) {
      case core::CellKind::kText:
        out[name.c_str()] = py::array(texts);
        break;
      case core::CellKind::kNumber:
        out[name.c_str()] = Adopt(std::move(numbers));
        break;
      case core::CellKind::kInteger:
        out[name.c_str()] = Adopt(std::move(numbers)).attr("astype")("int64");
        break;
      case core::CellKind::kFlag:
        out[name.c_str()] = Adopt(std::move(numbers)).attr("astype")("bool");
        break;
    }
  }
  return out;
}

py::dict Table(std::optional<std::string> scene, std::vector<std::string> overrides, bool force,
               const py::kwargs& kwargs) {
  api::TableRequest request;
  BinderOf(request).Apply(kwargs, "table");
  for (const auto& [key, value] : kwargs) request.fields_given.push_back(key.cast<std::string>());
  request.scene = scene.value_or("");
  request.set = std::move(overrides);
  request.scene_name = "scene", request.set_name = "overrides";
  auto model = api::CompileTable(request);
  if (!model.ok()) Raise(model.error());
  if (auto st = core::CheckResources(sim::EstimateTable(model->config, model->points.size()), force,
                                     core::AtFlag("runs"));
      !st.ok()) {
    Raise(st.error());
  }
  control::QocTable table =
      WithoutGil([&](Interruptible& interrupt) -> core::Result<control::QocTable> {
        return control::ComputeQocTable(*model, interrupt.Progress());
      });
  py::dict result;
  result["columns"] = ColumnArrays(control::TableColumns(), table.rows);
  result["auc_max"] = table.auc_max;
  result["backhaul"] = table.backhaul;
  result["csv"] = control::TableToCsv(table);
  result["json"] = control::TableToJson(table, model->config, "qocsim.table()");
  return result;
}

// ---- dimension, tbs -----------------------------------------------------------------------------

std::string Dimension(std::optional<double> sinr, double target_bler, const py::kwargs& kwargs) {
  api::DimensionRequest request;
  BinderOf(request).Apply(kwargs, "dimension");
  request.sinr_db = sinr;
  request.target_bler = target_bler;
  auto report = api::Dimension(request);
  if (!report.ok()) Raise(report.error());
  return api::ToJson(*report).dump(2);
}

std::string Tbs(const py::kwargs& kwargs) {
  api::TbsRequest request;
  BinderOf(request).Apply(kwargs, "tbs");
  auto report = api::Tbs(request);
  if (!report.ok()) Raise(report.error());
  return api::ToJson(*report).dump(2);
}

// ---- schedule -----------------------------------------------------------------------------------

py::dict Schedule(int scheme, const py::kwargs& kwargs) {
  api::ScheduleRequest request;
  request.scheme = scheme;
  BinderOf(request).Apply(kwargs, "schedule");
  api::ScheduleReport report = WithoutGil([&](Interruptible&) { return api::Schedule(request); });
  const std::size_t n = report.plan.robots.size();
  std::vector<double> d_e2e(n), d_alloc(n), p(n), q(n), ul_prbs(n), dl_prbs(n), e2e(n), alloc(n);
  py::list ul_slots, dl_slots;
  for (std::size_t i = 0; i < n; ++i) {
    const scheduler::RobotPlan& r = report.plan.robots[i];
    d_e2e[i] = core::ToSeconds(r.d_e2e_ns), d_alloc[i] = core::ToSeconds(r.d_alloc_ns);
    p[i] = r.p, q[i] = r.q, e2e[i] = r.e2e_slots, alloc[i] = r.alloc_slots;
    py::list ul, dl;
    for (const auto& a : r.ul) ul.append(a.slot), ul_prbs[i] += a.prbs;
    for (const auto& a : r.dl) dl.append(a.slot), dl_prbs[i] += a.prbs;
    ul_slots.append(ul), dl_slots.append(dl);
  }
  py::dict robots;
  robots["d_e2e"] = Adopt(d_e2e), robots["d_alloc"] = Adopt(d_alloc);
  robots["e2e_slots"] = Adopt(e2e).attr("astype")("int64");
  robots["alloc_slots"] = Adopt(alloc).attr("astype")("int64");
  robots["p"] = Adopt(p), robots["q"] = Adopt(q);
  robots["ul_prbs"] = Adopt(ul_prbs).attr("astype")("int64");
  robots["dl_prbs"] = Adopt(dl_prbs).attr("astype")("int64");
  robots["ul_slots"] = ul_slots, robots["dl_slots"] = dl_slots;
  py::dict result;
  result["robots"] = robots;
  result["json"] = api::PlanJson(report, "qocsim.schedule()");
  return result;
}

// ---- scenes and runs ----------------------------------------------------------------------------

struct Scene {
  sim::SceneConfig config;
  std::string path;
  std::vector<std::string> overrides;  // key.path=value, as --set
};

// `set`: key.path=value, as --set.
Scene LoadScene(const std::string& path, std::vector<std::string> set) {
  auto scene = sim::LoadScene(path, set);
  if (!scene.ok()) Raise(scene.error(), false);  // names the file, the line or the --set
  return Scene{std::move(*scene), path, std::move(set)};
}

struct RunOutput {
  sim::Experiment experiment;
  sim::ClosedLoopResult result;
  std::optional<sim::ClosedLoopResult> reference;
  std::string scene_name;
};

py::dict Run(const Scene& scene, std::optional<std::uint64_t> seed,
             std::optional<std::string> model, bool reference, double frame_interval, bool force) {
  std::vector<std::string> set = scene.overrides;  // then --seed and --model, as the CLI
  if (seed) set.push_back("simulation.seed=" + std::to_string(*seed));
  if (model) {
    if (auto m = sim::ParseRobotModel(*model); !m.ok()) {
      Raise(core::BadInput(m.error().message, core::AtKey("model")));
    }
    set.push_back("robots.model=" + *model);
  }
  sim::SceneConfig config = scene.config;
  if (seed || model) {
    auto reloaded = sim::LoadScene(scene.path, set);
    if (!reloaded.ok()) Raise(reloaded.error(), false);
    config = std::move(*reloaded);
  }
  if (!(frame_interval >= 0.0))
    Raise(core::BadInput("must be >= 0 [s]", core::AtKey("frame_interval")));
  const auto frame_ns = static_cast<core::TimeNs>(std::llround(frame_interval * 1e9));
  auto experiment = sim::CompileExperiment(config, sim::Stage::kModel);
  if (!experiment.ok()) Raise(experiment.error());
  const sim::SceneConfig& s = experiment->scene;
  if (auto st = core::CheckResources(sim::EstimateRun(s, reference ? 2 : 1, frame_ns), force,
                                     s.Where("simulation.horizon"));
      !st.ok()) {
    Raise(st.error());
  }
  auto out = std::make_shared<RunOutput>();
  out->experiment = std::move(*experiment);
  out->scene_name = std::filesystem::path(scene.path).stem().string();
  WithoutGil([&](Interruptible& interrupt) -> core::Status {
    sim::Experiment& e = out->experiment;
    if (auto st = sim::CompileTo(e, sim::Stage::kLoop, interrupt.Progress()); !st.ok()) return st;
    const auto poll = [&interrupt] { interrupt.Poll(); };
    auto runs = sim::RunSceneWithTwin(e, reference, frame_ns, poll);
    if (!runs.ok()) return runs.error();
    out->result = std::move(runs->result);
    out->reference = std::move(runs->perfect_twin);
    return core::Ok{};
  });
  const sim::Experiment& e = out->experiment;
  const sim::ClosedLoopResult& r = out->result;
  py::dict run;
  run["metrics"] =
      sim::MetricsJson(e, r, e.scene.robots.model, out->reference ? &*out->reference : nullptr);
  run["curves_csv"] = sim::CurvesCsv(r, e.scene.per_robot_curves);
  sim::DisagreementCurve curve = sim::DisagreementCurves(r);
  py::dict curves;
  curves["t"] = Adopt(std::move(curve.t)), curves["mean"] = Adopt(std::move(curve.mean));
  curves["p50"] = Adopt(std::move(curve.p50)), curves["p90"] = Adopt(std::move(curve.p90));
  curves["max"] = Adopt(std::move(curve.max));
  run["curves"] = curves;
  const std::size_t samples = r.times.size(), robots = r.delta.size();
  std::vector<double> delta(samples * robots);
  for (std::size_t i = 0; i < robots; ++i) {
    for (std::size_t k = 0; k < samples && k < r.delta[i].size(); ++k) {
      delta[k * robots + i] = r.delta[i][k];
    }
  }
  run["delta"] = Adopt(std::move(delta),
                       {static_cast<py::ssize_t>(samples), static_cast<py::ssize_t>(robots)});
  if (frame_ns > 0) {
    const sim::Recording rec = sim::MakeRecording(e, e.scene.robots.model, r, out->scene_name);
    const std::size_t frames = rec.frames.size();
    std::vector<double> xyy(frames * robots * 3), t(frames);
    for (std::size_t f = 0; f < frames; ++f) {
      t[f] = rec.frames[f].t;
      for (std::size_t i = 0; i < robots; ++i) {
        double* v = &xyy[(f * robots + i) * 3];
        v[0] = rec.frames[f].points[i].x, v[1] = rec.frames[f].points[i].y;
        v[2] = rec.frames[f].yaw[i];
      }
    }
    run["trajectory"] = Adopt(
        std::move(xyy), {static_cast<py::ssize_t>(frames), static_cast<py::ssize_t>(robots), 3});
    run["trajectory_t"] = Adopt(std::move(t));
    run["trajectory_csv"] = sim::TrajectoryCsv(rec);
  }
  return run;
}

// ---- sweep -------------------------------------------------------------------------------------

py::dict Sweep(const std::string& spec_path, int threads, bool yes) {
  auto spec = batch::LoadSweepSpec(spec_path);
  if (!spec.ok()) Raise(spec.error(), false);
  if (threads < 0) throw py::value_error("threads: must be >= 0 (0: one per core)");
  if (auto costs = batch::CheckSweepBudget(*spec, yes, "yes=True"); !costs.ok()) {
    Raise(costs.error(), false);
  }
  const std::map<std::string, std::string> files = WithoutGil([&](Interruptible& interrupt) {
    return batch::RunSweepInMemory(*spec, threads, interrupt.Progress());
  });
  py::dict out;
  for (const auto& [name, content] : files) out[name.c_str()] = py::bytes(content);
  return out;
}

// ---- paper, ablation
// -----------------------------------------------------------------------------

py::dict Paper(const py::kwargs& kwargs) {
  studies::PaperConfig config;
  BinderOf(config).Apply(kwargs, "paper");
  if (auto st = sim::ValidateScenario(config.base); !st.ok()) Raise(st.error());
  studies::PaperResults results = WithoutGil(
      [&](Interruptible& interrupt) { return studies::RunPaper(config, interrupt.Progress()); });
  const std::vector<studies::Claim> claims = studies::EvaluateClaims(results);
  py::dict r;
  r["json"] = studies::PaperCasesJson(results, claims);
  r["csv"] = studies::PaperCasesCsv(results);
  r["report"] = studies::PaperReport(results, claims);
  return r;
}

py::dict Ablation(const Scene& scene, int seeds, bool force) {
  auto experiment = sim::CompileExperiment(scene.config, sim::Stage::kModel);
  if (!experiment.ok()) Raise(experiment.error());
  if (auto st = api::CheckAblation(*experiment, seeds, force, "seeds"); !st.ok()) {
    Raise(st.error(), false);  // the scene's file:line, or the argument as named
  }
  studies::AblationResult result =
      WithoutGil([&](Interruptible& interrupt) -> core::Result<studies::AblationResult> {
        if (auto st = sim::CompileTo(*experiment, sim::Stage::kLoop, interrupt.Progress());
            !st.ok()) {
          return st.error();
        }
        return studies::RunAblation(*experiment, seeds, interrupt.Progress());
      });
  py::dict r;
  r["json"] = studies::AblationJson(result);
  r["csv"] = studies::AblationCsv(result);
  r["markdown"] = studies::AblationMarkdown(result);
  return r;
}

}  // namespace

PYBIND11_MODULE(_qocsim, m) {
  m.doc() = "qocsim's library: QoC tables, 5G NR dimensioning, slot plans and closed-loop runs";
  m.attr("version") = QOCSIM_VERSION;
  // The declared columns of an output (qocsim columns FILE), for the result types' docstrings.
  m.def("output_columns", [](const std::string& file) {
    for (const api::OutputTable& t : api::OutputTables()) {
      if (t.file == file) return t.columns;
    }
    throw py::value_error(file + " is not an output qocsim writes");
  });
  m.def("arguments_doc", &ArgumentsDoc, py::arg("function"));
  m.def("arguments", &Arguments, py::arg("function"));
  m.def("table", &Table, py::arg("scene") = py::none(),
        py::arg("overrides") = std::vector<std::string>{}, py::arg("force") = false);
  m.def("dimension", &Dimension, py::arg("sinr") = py::none(), py::arg("target_bler") = 0.1);
  m.def("tbs", &Tbs);
  m.def("schedule", &Schedule, py::arg("scheme") = 1);
  py::class_<Scene>(m, "Scene")
      .def_property_readonly("path", [](const Scene& s) { return s.path; })
      .def_property_readonly("robots", [](const Scene& s) { return s.config.robots_count(); })
      .def_property_readonly("model",
                             [](const Scene& s) { return sim::ToString(s.config.robots.model); })
      .def_property_readonly("seed", [](const Scene& s) { return s.config.seed(); })
      .def_property_readonly("horizon",
                             [](const Scene& s) { return core::ToSeconds(s.config.horizon_ns()); })
      .def("yaml", [](const Scene& s) { return sim::SceneToYaml(s.config); });
  m.def("load_scene", &LoadScene, py::arg("path"), py::arg("overrides"));
  m.def("paper", &Paper);
  m.def("sweep", &Sweep, py::arg("spec"), py::arg("threads") = 0, py::arg("yes") = false);
  m.def("ablation", &Ablation, py::arg("scene"), py::arg("seeds") = 3, py::arg("force") = false);
  m.def("run", &Run, py::arg("scene"), py::arg("seed") = py::none(), py::arg("model") = py::none(),
        py::arg("reference") = true, py::arg("frame_interval") = 0.0, py::arg("force") = false);
}

}  // namespace qocsim::python
