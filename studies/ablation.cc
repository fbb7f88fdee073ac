#include "studies/ablation.h"

#include <fmt/format.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "core/columns.h"
#include "core/json.h"
#include "sim/resources.h"
#include "sim/run_io.h"

namespace qocsim::studies {
namespace {

using nlohmann::ordered_json;

struct SeedRun {
  core::Result<sim::ClosedLoopResult> result = core::RuntimeFailure("not run");
};

}  // namespace

const std::vector<AblationLevel>& AblationLevels() {
  static const std::vector<AblationLevel> levels{
      {"ideal", sim::RobotModel::kIdeal, false, false},
      {"+limits", sim::RobotModel::kLimited, false, false},
      {"+rigid body", sim::RobotModel::kRigid, false, false},
      {"+wheels", sim::RobotModel::kWheeled, false, false},
      {"+collisions", sim::RobotModel::kWheeled, true, false},
      {"+safety", sim::RobotModel::kWheeled, true, true}};
  return levels;
}

core::Result<AblationResult> RunAblation(const sim::Experiment& experiment, int seeds,
                                         const control::ProgressFn& progress, bool fixed_layout) {
  if (seeds < 2)
    return core::BadInput(fmt::format("must be >= 2, got {}", seeds), core::AtKey("seeds"));
  const std::vector<AblationLevel>& levels = AblationLevels();
  const std::uint64_t seed = experiment.scene.seed();
  // Seed k's own headings and layout (the same at every level), drawn before any run.
  std::vector<sim::Experiment> layouts;
  for (int k = 0; k < seeds; ++k) {
    if (fixed_layout || k == 0) {
      layouts.push_back(experiment);
      continue;
    }
    auto drawn = sim::WithLayoutOf(experiment, seed + k);
    if (!drawn.ok()) return drawn.error();
    layouts.push_back(std::move(*drawn));
  }
  // Work item (level, 2 k + perfect): seed k with the scene's network, then with a perfect one.
  const std::vector<SeedRun> runs = control::RunMonteCarlo<SeedRun>(
      levels.size(), 2 * static_cast<std::size_t>(seeds), 0,
      [&](std::size_t l, std::size_t k) {
        sim::Experiment level = layouts[k / 2];
        level.loop.agv.collisions = levels[l].collisions;
        agv::SafetyParams& safety = level.loop.safety;
        if (!levels[l].safety) {
          safety.mode = agv::SafetyMode::kOff;
        } else if (safety.mode == agv::SafetyMode::kOff) {
          safety.mode = agv::SafetyMode::kBarrier;
        }
        return SeedRun{sim::RunExperiment(level, levels[l].model, seed + k / 2, 0, k % 2 == 1)};
      },
      progress);
  AblationResult out;
  out.scene = experiment.scene.source;
  out.robots = experiment.scene.robots_count();
  out.seeds = seeds;
  const double horizon = core::ToSeconds(experiment.scene.horizon_ns());
  for (std::size_t l = 0; l < levels.size(); ++l) {
    LevelResult lr;
    lr.level = levels[l];
    std::vector<double> auc, q, energy, achieved, settling, fleet, perfect, q_net;
    for (int k = 0; k < seeds; ++k) {
      const auto& r = runs[l * 2 * seeds + 2 * k].result;
      const auto& p = runs[l * 2 * seeds + 2 * k + 1].result;
      if (!r.ok()) return r.error();
      if (!p.ok()) return p.error();
      const sim::FleetSummary f = Summarise(*r);
      auc.push_back(f.auc), q.push_back(f.qoc), energy.push_back(f.energy);
      achieved.push_back(f.achieved_energy);
      settling.push_back(f.settling);
      fleet.push_back(sim::FleetAuc(*r));
      perfect.push_back(sim::FleetAuc(*p));
      q_net.push_back(perfect.back() / fleet.back());
      lr.contact_episodes_mean += static_cast<double>(r->contacts.size());
      lr.deadlocks_mean += static_cast<double>(f.deadlocks);
      lr.real_time_factor += horizon / std::max(r->wall_s, 1e-9);
      lr.physical_faults += !r->physical_fault.empty() + !p->physical_fault.empty();
      lr.diverged += r->diverged + p->diverged;
    }
    lr.auc = control::EstimateMean(auc);
    lr.qoc = control::EstimateMean(q);
    lr.energy = control::EstimateMean(energy);
    lr.achieved_energy = control::EstimateMean(achieved);
    lr.settling = control::EstimateMean(settling);
    lr.fleet_auc = control::EstimateMean(fleet);
    lr.fleet_auc_perfect = control::EstimateMean(perfect);
    lr.q_net = control::EstimateMean(q_net);
    lr.contact_episodes_mean /= seeds;
    lr.deadlocks_mean /= seeds;
    lr.real_time_factor /= seeds;
    lr.first_seed = *runs[l * 2 * seeds].result;
    out.levels.push_back(std::move(lr));
  }
  return out;
}

const core::Columns<LevelResult>& AblationColumns() {
  using core::Cell, core::CellKind;
  static const core::Columns<LevelResult> columns = {
      {"level", "", CellKind::kText, "the physical-effects level",
       [](const LevelResult& l) { return Cell(std::string(l.level.name)); }},
      {"auc_mean", "s", CellKind::kNumber, "mean robot AUC, mean over seeds",
       [](const LevelResult& l) { return Cell(l.auc.mean); }},
      {"auc_ci95", "s", CellKind::kNumber, "95% CI half-width of auc_mean",
       [](const LevelResult& l) { return Cell(l.auc.ci95); }},
      {"qoc_mean", "", CellKind::kNumber, "QoC, mean over seeds",
       [](const LevelResult& l) { return Cell(l.qoc.mean); }},
      {"qoc_ci95", "", CellKind::kNumber, "95% CI half-width of qoc_mean",
       [](const LevelResult& l) { return Cell(l.qoc.ci95); }},
      {"control_effort_mean", "m^2/s", CellKind::kNumber,
       "commanded control effort, integral |u|^2, mean over seeds",
       [](const LevelResult& l) { return Cell(l.energy.mean); }},
      {"control_effort_ci95", "m^2/s", CellKind::kNumber,
       "95% CI half-width of control_effort_mean",
       [](const LevelResult& l) { return Cell(l.energy.ci95); }},
      {"settling_s", "s", CellKind::kNumber, "settling time, mean over seeds",
       [](const LevelResult& l) { return Cell(l.settling.mean); }},
      {"contact_episodes_mean", "", CellKind::kNumber,
       "robot-robot contact episodes per run, mean over seeds",
       [](const LevelResult& l) { return Cell(l.contact_episodes_mean); }},
      {"deadlocks_mean", "", CellKind::kNumber,
       "deadlocks the safety layer detected per run, mean over seeds",
       [](const LevelResult& l) { return Cell(l.deadlocks_mean); }},
      {"real_time_factor", "", CellKind::kNumber, "simulated time / wall time, mean over seeds",
       [](const LevelResult& l) { return Cell(l.real_time_factor); }},
      {"achieved_control_effort_mean", "m^2/s", CellKind::kNumber,
       "achieved control effort, integral |v|^2, mean over seeds",
       [](const LevelResult& l) { return Cell(l.achieved_energy.mean); }},
      {"fleet_auc_mean", "s", CellKind::kNumber,
       "fleet AUC with the scene's network, mean over seeds",
       [](const LevelResult& l) { return Cell(l.fleet_auc.mean); }},
      {"fleet_auc_ci95", "s", CellKind::kNumber, "95% CI half-width of fleet_auc_mean",
       [](const LevelResult& l) { return Cell(l.fleet_auc.ci95); }},
      {"fleet_auc_perfect_mean", "s", CellKind::kNumber,
       "fleet AUC with a perfect network, mean over seeds",
       [](const LevelResult& l) { return Cell(l.fleet_auc_perfect.mean); }},
      {"fleet_auc_perfect_ci95", "s", CellKind::kNumber,
       "95% CI half-width of fleet_auc_perfect_mean",
       [](const LevelResult& l) { return Cell(l.fleet_auc_perfect.ci95); }},
      {"q_net_mean", "", CellKind::kNumber, "Q_net = perfect / scene's network, mean over seeds",
       [](const LevelResult& l) { return Cell(l.q_net.mean); }},
      {"q_net_ci95", "", CellKind::kNumber, "95% CI half-width of q_net_mean",
       [](const LevelResult& l) { return Cell(l.q_net.ci95); }},
      {"physical_faults", "", CellKind::kInteger, "runs in which a body left the floor",
       [](const LevelResult& l) { return core::Integer(l.physical_faults); }},
      {"diverged_runs", "", CellKind::kInteger, "runs that diverged",
       [](const LevelResult& l) { return core::Integer(l.diverged); }},
  };
  return columns;
}

std::string AblationCsv(const AblationResult& r) { return core::Csv(AblationColumns(), r.levels); }

std::string AblationMarkdown(const AblationResult& r) {
  std::string md = fmt::format(
      "# Physical-effects ablation: {}\n\n{} robots, {} seeds per level, the same packet "
      "trace at every level.\n\n| level | AUC [s] | QoC | control effort [m^2/s] | settling [s] | "
      "contact episodes | deadlocks | x real time |\n|---|---|---|---|---|---|---|---|\n",
      r.scene, r.robots, r.seeds);
  for (const LevelResult& l : r.levels) {
    md += fmt::format(
        "| {} | {:.5g} ± {:.2g} | {:.4f} ± {:.2g} | {:.5g} ± {:.2g} | {:.3f} | {:.1f} | {:.1f} | "
        "{:.1f} |\n",
        l.level.name, l.auc.mean, l.auc.ci95, l.qoc.mean, l.qoc.ci95, l.energy.mean, l.energy.ci95,
        l.settling.mean, l.contact_episodes_mean, l.deadlocks_mean, l.real_time_factor);
  }
  md +=
      "\n## What the network costs at each level\n\nThe fleet AUC (sum_i J_i / sum_i "
      "|delta_i(0)|^2) with the scene's network and with a perfect one (no delay, no loss) on the "
      "same physics and seeds; Q_net = perfect / actual per seed (1: the network costs "
      "nothing).\n\n| level | fleet AUC, perfect network [s] | fleet AUC, scene's network [s] | "
      "Q_net | achieved control effort [m^2/s] | faults | diverged "
      "|\n|---|---|---|---|---|---|---|\n";
  for (const LevelResult& l : r.levels) {
    md += fmt::format(
        "| {} | {:.5g} ± {:.2g} | {:.5g} ± {:.2g} | {:.4f} ± {:.2g} | {:.5g} | {} | {} |\n",
        l.level.name, l.fleet_auc_perfect.mean, l.fleet_auc_perfect.ci95, l.fleet_auc.mean,
        l.fleet_auc.ci95, l.q_net.mean, l.q_net.ci95, l.achieved_energy.mean, l.physical_faults,
        l.diverged);
  }
  return md;
}

std::string AblationJson(const AblationResult& r) {
  const ordered_json levels = core::JsonArray(AblationColumns(), r.levels);
  return ordered_json{{"scene", r.scene}, {"seeds", r.seeds}, {"levels", levels}}.dump(2) + "\n";
}

core::WorkEstimate EstimateAblation(const sim::SceneConfig& scene, int seeds) {
  const std::size_t runs = 2 * static_cast<std::size_t>(std::max(seeds, 0));
  const std::size_t levels = AblationLevels().size();
  core::WorkEstimate e;
  for (const AblationLevel& level : AblationLevels()) {
    e.seconds += sim::EstimateClosedLoops(scene, level.model, runs, 0).seconds;
  }
  // Every run's result is held until the levels' statistics are taken.
  e.bytes = sim::EstimateClosedLoops(scene, sim::RobotModel::kIdeal, 1, 0, levels * runs).bytes;
  e.what = fmt::format("{} levels x {} seeds x 2 (perfect network) runs of {} robots", levels,
                       seeds, scene.robots_count());
  e.field = "--seeds";
  return e;
}

}  // namespace qocsim::studies
