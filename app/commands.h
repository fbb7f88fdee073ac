#pragma once
// Each subcommand registers its options on the CLI11 app and returns the function that runs it;
// the function returns the process exit code.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace qocsim::app {

using CommandRunner = std::function<int()>;

CommandRunner RegisterTableCommand(CLI::App& app, const std::string& command_line);
CommandRunner RegisterStabilityCommand(CLI::App& app, const std::string& command_line);
CommandRunner RegisterDimensionCommand(CLI::App& app);
CommandRunner RegisterTbsCommand(CLI::App& app);
CommandRunner RegisterScheduleCommand(CLI::App& app, const std::string& command_line);
CommandRunner RegisterPaperCommand(CLI::App& app);
CommandRunner RegisterRunCommand(CLI::App& app);
CommandRunner RegisterValidateCommand(CLI::App& app);
CommandRunner RegisterAblationCommand(CLI::App& app);
CommandRunner RegisterValidityCommand(CLI::App& app);
CommandRunner RegisterRenderCommand(CLI::App& app);
CommandRunner RegisterCompareCommand(CLI::App& app);
CommandRunner RegisterPeriodsCommand(CLI::App& app);
CommandRunner RegisterDesignCommand(CLI::App& app, const std::string& command_line);
CommandRunner RegisterSweepCommand(CLI::App& app);
CommandRunner RegisterMergeCommand(CLI::App& app);
CommandRunner RegisterBenchmarkCommand(CLI::App& app);
CommandRunner RegisterColumnsCommand(CLI::App& app);
CommandRunner RegisterSchemaCommand(CLI::App& app);

}  // namespace qocsim::app
