// qocsim: physics-based multi-AGV rendezvous over 5G, and the QoC tools behind it.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <csignal>
#include <cstdio>
#include <exception>
#include <functional>
#include <map>
#include <new>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/cli_util.h"
#include "app/commands.h"
#include "app/completion.h"
#include "build_id.h"  // QOCSIM_BUILD_ID, generated at every build (cmake/BuildId.cmake)
#include "core/cleanup.h"
#include "core/input_file.h"
#include "viz/html_report.h"

namespace {

using qocsim::app::CommandRunner;

// Every subcommand: its name, its one-line help and the function that registers it.
struct Subcommand {
  const char* name;
  const char* help;
  std::function<CommandRunner(CLI::App&, const std::string& command_line)> add;
};

template <CommandRunner (*Register)(CLI::App&)>
CommandRunner Plain(CLI::App& app, const std::string&) {
  return Register(app);
}

const std::vector<Subcommand>& Subcommands() {
  namespace a = qocsim::app;
  static const std::vector<Subcommand> all = {
      {"table", "QoC table: fleet AUC vs loop delay and reliability (exact, or Monte-Carlo)",
       a::RegisterTableCommand},
      {"stability", "Mean-square stability region in the (delay, reliability) plane, exactly",
       a::RegisterStabilityCommand},
      {"dimension", "PRBs per robot, slots per period, and the largest fleet a 5G NR cell carries",
       Plain<a::RegisterDimensionCommand>},
      {"tbs", "Transport block size of one allocation (TS 38.214)", Plain<a::RegisterTbsCommand>},
      {"schedule", "Slot plan of one scheme (the paper's ILP, solved exactly)",
       a::RegisterScheduleCommand},
      {"paper", "The paper's whole evaluation: 2 rules x 2 delay laws x 3 patterns x 4 schemes",
       Plain<a::RegisterPaperCommand>},
      {"run", "Run a scene: slot plan, then the closed loop with its robot model",
       Plain<a::RegisterRunCommand>},
      {"validate", "Check a scene file (errors name the field and file:line)",
       Plain<a::RegisterValidateCommand>},
      {"ablation", "Physical-effects ablation of a scene over several seeds",
       Plain<a::RegisterAblationCommand>},
      {"validity", "Where the QoC table predicts the physical AGVs: a map over gain and spread",
       Plain<a::RegisterValidityCommand>},
      {"render", "Render a recorded run again (frames, MP4) without simulating it",
       Plain<a::RegisterRenderCommand>},
      {"compare", "Variants of a scene on the same seed: metrics, curves, a side-by-side video",
       Plain<a::RegisterCompareCommand>},
      {"periods", "A measured link's fleet AUC against the control period, both late policies",
       Plain<a::RegisterPeriodsCommand>},
      {"design", "The period, gain and late policy that minimise a measured network's fleet AUC",
       a::RegisterDesignCommand},
      {"sweep", "A sweep spec's points and seeds: locally, one shard, or as a Slurm job array",
       Plain<a::RegisterSweepCommand>},
      {"merge", "Merge a sweep's shards into the results of one run",
       Plain<a::RegisterMergeCommand>},
      {"benchmark", "The benchmark suite against its reference results: one verdict per scene",
       Plain<a::RegisterBenchmarkCommand>},
      {"columns", "What each column of each table qocsim writes means, with its unit",
       Plain<a::RegisterColumnsCommand>},
      {"schema", "The JSON Schema of scene files, for editors (yaml-language-server) and CI",
       Plain<a::RegisterSchemaCommand>},
  };
  return all;
}

// The command line as one string, or the exit code when an argument is not UTF-8.
std::optional<std::string> CommandLine(int argc, char** argv) {
  std::string command_line = "qocsim";
  for (int i = 1; i < argc; ++i) {
    // Paths and labels go into JSON and HTML, which hold UTF-8 only: refused before any work.
    if (const auto bad = qocsim::core::FirstInvalidUtf8(argv[i])) {
      std::fprintf(stderr,
                   "qocsim: error: argument %d is not UTF-8 (byte %zu): paths and labels must be "
                   "UTF-8\n",
                   i, *bad);
      return std::nullopt;
    }
    command_line += std::string(" ") + argv[i];
  }
  return command_line;
}

// Runs the parsed subcommand: nothing escapes as an abort; input the checks missed is exit 2, a
// fault of qocsim exit 1.
int RunParsed(const std::map<CLI::App*, CommandRunner>& runners) {
  for (const auto& [sub, runner] : runners) {
    if (!sub->parsed()) continue;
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

// "did you mean '--sigma'?" for the first --flag the command does not know, if one is near.
std::string FlagSuggestion(CLI::App& app, int argc, char** argv) {
  if (argc < 2) return "";
  CLI::App* sub = nullptr;
  for (auto* s : app.get_subcommands({})) {
    if (s->get_name() == argv[1]) sub = s;
  }
  if (!sub) return "";
  std::vector<std::string> names;
  for (const CLI::Option* opt : sub->get_options()) {
    for (const std::string& n : opt->get_lnames()) names.push_back(n);
  }
  for (int k = 2; k < argc; ++k) {
    const std::string arg = argv[k];
    if (arg.rfind("--", 0) != 0 || arg.size() < 3) continue;
    const std::string name = arg.substr(2, arg.find('=') - 2);
    if (std::find(names.begin(), names.end(), name) != names.end()) continue;
    const std::string near = qocsim::app::NearestName(name, names);
    if (!near.empty()) return "'--" + name + "': did you mean '--" + near + "'?\n";
    return "";
  }
  return "";
}

}  // namespace

int main(int argc, char** argv) {
  // A child that stops reading (ffmpeg failing) is an error reported by the write, not a signal.
  std::signal(SIGPIPE, SIG_IGN);
  qocsim::core::InstallInterruptCleanup();  // SIGINT/SIGTERM leave no staged file behind
  const std::optional<std::string> command_line = CommandLine(argc, argv);
  if (!command_line) return 2;
  qocsim::viz::SetCommandLine(*command_line);

  CLI::App app{"qocsim " QOCSIM_VERSION
               ": multi-AGV rendezvous over a 5G edge loop, quality-of-control tables, slot "
               "scheduling and physics"};
  app.set_version_flag("--version",
                       "qocsim " QOCSIM_VERSION " (built from git " QOCSIM_BUILD_ID ")");
  app.require_subcommand(1);
  app.footer(qocsim::app::kExitCodesHelp);
  std::map<CLI::App*, CommandRunner> runners;
  bool quiet = false;
  for (const Subcommand& c : Subcommands()) {
    CLI::App* sub = app.add_subcommand(c.name, c.help);
    runners[sub] = c.add(*sub, *command_line);
    sub->add_flag("-q,--quiet", quiet, "No progress lines (results and errors are still printed)");
    sub->footer(qocsim::app::kExitCodesHelp);
  }

  // Last, so that it sees every other command and flag.
  std::string shell;
  CLI::App* completion = app.add_subcommand(
      "completion", "Shell completion script: eval \"$(qocsim completion bash)\"");
  completion->add_option("shell", shell, "The shell (bash)")
      ->required()
      ->check(CLI::IsMember({"bash"}));
  runners[completion] = [&] {
    std::fputs(qocsim::app::BashCompletion(app).c_str(), stdout);
    return 0;
  };

  const auto known = [&](const std::string& name) {
    for (const auto* sub : app.get_subcommands({})) {
      if (sub->get_name() == name) return true;
    }
    return false;
  };
  if (argc > 1 && argv[1][0] != '-' && !known(argv[1])) {
    std::vector<std::string> names;
    for (const auto* sub : app.get_subcommands({})) names.push_back(sub->get_name());
    const std::string near = qocsim::app::NearestName(argv[1], names);
    std::fprintf(stderr, "qocsim: error: unknown command '%s'%s (try qocsim --help)\n", argv[1],
                 near.empty() ? "" : (": did you mean '" + near + "'?").c_str());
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
    // The same form as every other error: "qocsim: error: <what>", then where to look, and the
    // flag meant when an unknown one is a typo of it.
    std::fprintf(stderr, "qocsim: error: %s\n%sRun with --help for more information.\n", e.what(),
                 FlagSuggestion(app, argc, argv).c_str());
    return 2;  // bad input
  }
  qocsim::app::SetQuiet(quiet);
  return RunParsed(runners);
}
