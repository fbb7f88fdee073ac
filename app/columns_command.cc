// qocsim columns: what every column of every table qocsim writes means, and its unit; qocsim
// schema: the JSON Schema of scene files. Both are the field lists, printed.
#include <fmt/format.h>

#include <cstdio>

#include "api/outputs.h"
#include "app/cli_util.h"
#include "app/commands.h"
#include "sim/scene.h"

namespace qocsim::app {

CommandRunner RegisterColumnsCommand(CLI::App& app) {
  auto file = std::make_shared<std::string>();
  app.add_option("file", *file, "Only this output (e.g. table.csv); all when omitted");
  return [file] {
    if (file->empty()) {
      std::fputs(api::OutputsMarkdown().c_str(), stdout);
      return 0;
    }
    std::string known;
    for (const api::OutputTable& t : api::OutputTables()) {
      if (t.file == *file) {
        std::fputs(t.columns.c_str(), stdout);
        return 0;
      }
      known += (known.empty() ? "" : ", ") + t.file;
    }
    return ReportError(
        core::BadInput(fmt::format("'{}' is not an output qocsim writes ({})", *file, known),
                       core::AtFlag("file")));
  };
}

CommandRunner RegisterSchemaCommand(CLI::App&) {
  return [] {
    std::fputs(sim::SceneSchema().c_str(), stdout);
    return 0;
  };
}

}  // namespace qocsim::app
