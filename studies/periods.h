#pragma once
// qocsim periods: a measured link's fleet AUC against the control period under both late-command
// policies, the gain scaled to keep kappa N tau, beside a perfect network at each period.
#include <string>
#include <vector>

#include "control/qoc_table.h"
#include "core/columns.h"
#include "core/result.h"
#include "sim/scene.h"

namespace qocsim::studies {

struct PeriodRow {
  core::TimeNs period_ns = 0;
  double product = 0.0;  // kappa N tau
  double kappa = 0.0;
  control::LateCommand late = control::LateCommand::kDrop;
  control::TableRow measured;
  double perfect_auc = 0.0;
};

// The scene's table at one period, gain (kappa N tau = product) and policy: the measured point
// (exact where the method covers it, else Monte-Carlo) and a perfect network's AUC at d = 0.
core::Result<PeriodRow> ComputeRow(const sim::SceneConfig& base, core::TimeNs period,
                                   double product, control::LateCommand late);
// kappa N tau of a scene.
double GainProduct(const sim::SceneConfig& scene);
// What `command` (periods, design) needs of a scene: a measured link drawn from its laws (a trace
// is tied to its period), and a model at every one of `periods`, checked before any work.
core::Status CheckMeasuredScene(const sim::SceneConfig& scene,
                                const std::vector<core::TimeNs>& periods, const char* command);
// periods.csv, a row per (period, policy), in these columns.
const core::Columns<PeriodRow>& PeriodColumns();
// Whether a row's loop is stable: mean-square stable where the radius is known, else its
// Monte-Carlo AUC below `unstable_auc` with no run diverged.
bool Stable(const PeriodRow& row, double unstable_auc);
std::string PeriodsCsv(const std::vector<PeriodRow>& rows);

}  // namespace qocsim::studies
