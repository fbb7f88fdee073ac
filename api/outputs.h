#pragma once
// Every tabular output qocsim writes, with its declared columns: `qocsim columns` prints them,
// docs/outputs.md is that print (a test holds the two equal), and Python's docstrings use it.
#include <string>
#include <vector>

namespace qocsim::api {

struct OutputTable {
  std::string file;     // e.g. "table.csv"
  std::string written;  // by which command, and what a row is
  std::string columns;  // the markdown table: column, unit, meaning
};

const std::vector<OutputTable>& OutputTables();

// The whole docs page.
std::string OutputsMarkdown();

}  // namespace qocsim::api
