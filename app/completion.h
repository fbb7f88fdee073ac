#pragma once
// `qocsim completion bash`: a bash completion script generated from the commands, their flags and
// the scene keys (--set KEY=), so it cannot fall behind them.
#include <string>

namespace CLI {
class App;
}

namespace qocsim::app {

// The script for `app` (every subcommand registered): source it, or install it as
// share/bash-completion/completions/qocsim.
std::string BashCompletion(const CLI::App& app);

}  // namespace qocsim::app
