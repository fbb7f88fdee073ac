// qocsim: physics-based multi-AGV rendezvous over 5G, and the QoC tools behind it.
#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <exception>
#include <map>
#include <new>
#include <stdexcept>
#include <string>

#include "app/commands.h"
#include "core/cleanup.h"
#include "core/input_file.h"
#include "viz/html_report.h"

int main(int argc, char** argv) {
  // A child that stops reading (ffmpeg failing) is an error reported by the write, not a signal.
  std::signal(SIGPIPE, SIG_IGN);
  qocsim::core::InstallInterruptCleanup();  // SIGINT/SIGTERM leave no staged file behind
  std::string command_line = "qocsim";
  for (int i = 1; i < argc; ++i) {
    // Paths and labels go into JSON and HTML, which hold UTF-8 only: refused before any work.
    if (const auto bad = qocsim::core::FirstInvalidUtf8(argv[i])) {
      std::fprintf(stderr,
                   "qocsim: error: argument %d is not UTF-8 (byte %zu): paths and labels must be "
                   "UTF-8\n",
                   i, *bad);
      return 2;
    }
    command_line += std::string(" ") + argv[i];
  }
  qocsim::viz::SetCommandLine(command_line);

  CLI::App app{"qocsim " QOCSIM_VERSION
               ": multi-AGV rendezvous over a 5G edge loop, quality-of-control tables, slot "
               "scheduling and physics"};
  app.set_version_flag("--version", "qocsim " QOCSIM_VERSION);
  app.require_subcommand(1);
  std::map<CLI::App*, qocsim::app::CommandRunner> runners;
  CLI::App* table =
      app.add_subcommand("table", "Monte-Carlo QoC table: AUC vs loop delay and reliability");
  runners[table] = qocsim::app::RegisterTableCommand(*table, command_line);
  CLI::App* stability = app.add_subcommand(
      "stability", "Mean-square stability region in the (delay, reliability) plane, exactly");
  runners[stability] = qocsim::app::RegisterStabilityCommand(*stability, command_line);
  CLI::App* dimension = app.add_subcommand(
      "dimension", "PRBs per robot, slots per period, and the largest fleet a 5G NR cell carries");
  runners[dimension] = qocsim::app::RegisterDimensionCommand(*dimension);
  CLI::App* tbs = app.add_subcommand("tbs", "Transport block size of one allocation (TS 38.214)");
  runners[tbs] = qocsim::app::RegisterTbsCommand(*tbs);
  CLI::App* schedule =
      app.add_subcommand("schedule", "Slot plan of one scheme (the paper's ILP, solved exactly)");
  runners[schedule] = qocsim::app::RegisterScheduleCommand(*schedule, command_line);
  CLI::App* paper = app.add_subcommand(
      "paper", "The paper's whole evaluation: 2 rules x 2 delay laws x 3 patterns x 4 schemes");
  runners[paper] = qocsim::app::RegisterPaperCommand(*paper);
  CLI::App* run = app.add_subcommand(
      "run", "Run a scene: slot plan, then the closed loop with its robot model");
  runners[run] = qocsim::app::RegisterRunCommand(*run);
  CLI::App* validate =
      app.add_subcommand("validate", "Check a scene file (errors name the field and file:line)");
  runners[validate] = qocsim::app::RegisterValidateCommand(*validate);
  CLI::App* ablation =
      app.add_subcommand("ablation", "Physical-effects ablation of a scene over several seeds");
  runners[ablation] = qocsim::app::RegisterAblationCommand(*ablation);
  CLI::App* validity = app.add_subcommand(
      "validity", "Where the QoC table predicts the physical AGVs: a map over gain and spread");
  runners[validity] = qocsim::app::RegisterValidityCommand(*validity);
  CLI::App* render = app.add_subcommand(
      "render", "Render a recorded run again (frames, MP4) without simulating it");
  runners[render] = qocsim::app::RegisterRenderCommand(*render);
  CLI::App* compare = app.add_subcommand(
      "compare", "Variants of a scene on the same seed, rendered side by side and labelled");
  runners[compare] = qocsim::app::RegisterCompareCommand(*compare);
  CLI::App* periods = app.add_subcommand(
      "periods", "A measured link's fleet AUC against the control period, both late policies");
  runners[periods] = qocsim::app::RegisterPeriodsCommand(*periods);
  CLI::App* sweep = app.add_subcommand(
      "sweep", "A sweep spec's points and seeds: locally, one shard, or as a Slurm job array");
  runners[sweep] = qocsim::app::RegisterSweepCommand(*sweep);
  CLI::App* merge =
      app.add_subcommand("merge", "Merge a sweep's shards into the results of one run");
  runners[merge] = qocsim::app::RegisterMergeCommand(*merge);
  CLI::App* benchmark = app.add_subcommand(
      "benchmark", "The benchmark suite against its reference results: one verdict per scene");
  runners[benchmark] = qocsim::app::RegisterBenchmarkCommand(*benchmark);
  CLI::App* columns = app.add_subcommand(
      "columns", "What each column of each table qocsim writes means, with its unit");
  runners[columns] = qocsim::app::RegisterColumnsCommand(*columns);

  const auto known = [&](const std::string& name) {
    for (const auto* sub : app.get_subcommands({})) {
      if (sub->get_name() == name) return true;
    }
    return false;
  };
  if (argc > 1 && argv[1][0] != '-' && !known(argv[1])) {
    std::fprintf(stderr, "qocsim: error: unknown command '%s' (try qocsim --help)\n", argv[1]);
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // The same form as every other error: "qocsim: error: <what>", then where to look.
    std::fprintf(stderr, "qocsim: error: %s\nRun with --help for more information.\n", e.what());
    return 2;  // bad input
  }
  for (auto& [sub, runner] : runners) {
    if (!sub->parsed()) continue;
    // Nothing escapes as an abort: input the checks missed is exit 2, a fault of qocsim exit 1.
    try {
      return runner();
    } catch (const std::bad_alloc&) {
      std::fprintf(stderr,
                   "qocsim %s: error: not enough memory for the work asked for (fewer robots, "
                   "points, runs or a shorter horizon)\n",
                   sub->get_name().c_str());
      return 2;
    } catch (const std::length_error&) {
      std::fprintf(stderr, "qocsim %s: error: the work asked for is too large to hold\n",
                   sub->get_name().c_str());
      return 2;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "qocsim %s: internal error: %s\n", sub->get_name().c_str(), e.what());
      return 1;
    }
  }
  return 2;
}
