#pragma once
// benchmark.html: the suite's verdicts as tables, the deviations' figure, and benchmark.md.
#include <string>
#include <vector>

#include "batch/benchmark.h"

namespace qocsim::viz {

// The verdicts as tables, each benchmark's largest deviation in tolerances as a figure, and
// `markdown` (benchmark.md) below.
std::string BenchmarkHtml(const std::vector<batch::BenchmarkVerdict>& verdicts,
                          const std::string& title, const std::string& markdown);

}  // namespace qocsim::viz
