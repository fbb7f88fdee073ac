#pragma once
// report.html: one self-contained file per run or paper evaluation, readable offline: the
// figures inline as SVG, the metrics as tables, the video embedded by relative path (and
// linked), the resolved scene, the command line, version and seed. No script, no network.
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/atomic_file.h"

namespace qocsim::viz {

// One line of a report's "What happened": fail (the run's numbers do not hold), warn (worth a
// look) or ok (viz/run_findings.h for a run's).
struct Finding {
  enum class Level { kOk, kWarn, kFail };
  Level level = Level::kOk;
  std::string text;
};

struct HtmlReport {
  std::string title;
  std::vector<Finding> findings;  // drawn first, each flagged in colour
  std::string command_line;
  std::string seed;
  nlohmann::ordered_json metrics;  // tables: its objects' scalars, and arrays of objects as rows
  std::vector<std::pair<std::string, std::string>> figures;  // caption, SVG text
  std::string video;             // path relative to the report (empty: none)
  std::string text_title, text;  // a preformatted section (the resolved scene, a report.md)
};

std::string RenderHtmlReport(const HtmlReport& report);

// Where a report in `out` finds `video`: relative to it when the video is inside the output
// directory, else the absolute path; empty without a video.
std::string ReportVideoPath(const core::OutputDir& out, const std::string& video);

// The process's command line, for the record (quoted where a shell would need it).
void SetCommandLine(std::string command_line);
const std::string& CommandLine();

}  // namespace qocsim::viz
