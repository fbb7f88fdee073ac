#include "sim/packet_trace.h"

#include <fmt/format.h>

#include <charconv>
#include <sstream>

#include "core/input_file.h"

namespace qocsim::sim {
namespace {

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

bool ParseInt(const std::string& text, std::int64_t& out) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, out);
  return ec == std::errc() && ptr == end;
}

}  // namespace

const core::Columns<control::LoopRecord>& TraceColumns() {
  using core::Cell, core::CellKind;
  using R = control::LoopRecord;
  // Arrival times as whole nanoseconds from the run's start, `lost` where the packet was lost,
  // empty after a lost uplink.
  auto ul = [](const R& r) { return r.t_sample_ns + r.fate.ul_ns; };
  auto edge = [ul](const R& r) { return ul(r) + r.fate.back_ns; };
  static const core::Columns<control::LoopRecord> columns = {
      {"robot", "", CellKind::kInteger, "the robot",
       [](const R& r) { return core::Integer(r.robot); }},
      {"period", "", CellKind::kInteger, "the period index",
       [](const R& r) { return core::Integer(r.period); }},
      {"t_sample_ns", "ns", CellKind::kInteger, "when the robot sampled its position",
       [](const R& r) { return core::Integer(r.t_sample_ns); }},
      {"ul_arrival_ns", "ns", CellKind::kInteger, "uplink arrival at the edge, or lost",
       [ul](const R& r) {
         return r.fate.ul_ok ? core::Integer(ul(r)) : Cell(std::string("lost"));
       }},
      {"edge_done_ns", "ns", CellKind::kInteger, "the command left the edge (after the backhaul)",
       [edge](const R& r) {
         return r.fate.ul_ok ? core::Integer(edge(r)) : Cell(core::NoValue{});
       }},
      {"dl_arrival_ns", "ns", CellKind::kInteger, "downlink arrival at the robot, or lost",
       [edge](const R& r) {
         if (!r.fate.ul_ok) return Cell(core::NoValue{});
         return r.fate.dl_ok ? core::Integer(edge(r) + r.fate.dl_ns) : Cell(std::string("lost"));
       }},
      {"command", "", CellKind::kText, "what became of the command",
       [](const R& r) { return Cell(std::string(control::ToString(r.command))); }},
  };
  return columns;
}

std::string TraceHeader() { return core::CsvHeader(TraceColumns()); }

std::string TraceCsv(const std::vector<control::LoopRecord>& records) {
  return core::Csv(TraceColumns(), records);
}

core::Result<std::vector<control::PacketFate>> ReadTrace(const std::string& path, int robots,
                                                         std::int64_t periods,
                                                         core::TimeNs period_ns,
                                                         core::TimeNs sample_offset_ns) {
  auto text = core::ReadInputFile(path, 1024 * core::kMiB, "packet trace");
  if (!text.ok()) return text.error();
  std::vector<control::PacketFate> fates;
  std::istringstream in(*text);
  std::string line;
  int line_no = 0;
  bool header = false;
  const std::int64_t wanted = periods * robots;
  while (std::getline(in, line) && static_cast<std::int64_t>(fates.size()) < wanted) {
    ++line_no;
    const core::Where where = core::AtFile(fmt::format("{}:{}", path, line_no));
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      if (line != TraceHeader()) {
        return core::BadInput(fmt::format("the header must be '{}'", TraceHeader()), where);
      }
      header = true;
      continue;
    }
    const std::vector<std::string> cells = SplitCsv(line);
    if (cells.size() != 7) {
      return core::BadInput(fmt::format("expected 7 columns, got {}", cells.size()), where);
    }
    std::int64_t robot = 0, period = 0, t_sample = 0;
    if (!ParseInt(cells[0], robot) || !ParseInt(cells[1], period) ||
        !ParseInt(cells[2], t_sample)) {
      return core::BadInput("robot, period and t_sample_ns must be integers", where);
    }
    const std::int64_t index = static_cast<std::int64_t>(fates.size());
    if (robot != index % robots || period != index / robots) {
      return core::BadInput(fmt::format("expected robot {} of period {} here (rows are robot by "
                                        "robot within each period, {} robots), got robot {} "
                                        "of period {}",
                                        index % robots, index / robots, robots, robot, period),
                            where);
    }
    if (t_sample != sample_offset_ns + period * period_ns) {
      return core::BadInput(fmt::format("t_sample_ns {} is not this scene's sampling instant of "
                                        "period {} ({} ns)",
                                        t_sample, period, sample_offset_ns + period * period_ns),
                            where);
    }
    control::PacketFate f;
    std::int64_t ul = 0, edge = 0, dl = 0;
    if (cells[3] == "lost") {
      if (!cells[4].empty() || !cells[5].empty()) {
        return core::BadInput("a lost uplink leaves edge_done_ns and dl_arrival_ns empty", where);
      }
      f.ul_ok = false;
    } else {
      if (!ParseInt(cells[3], ul) || !ParseInt(cells[4], edge)) {
        return core::BadInput("ul_arrival_ns (or 'lost') and edge_done_ns must be integers", where);
      }
      f.dl_ok = cells[5] != "lost";
      if (f.dl_ok && !ParseInt(cells[5], dl)) {
        return core::BadInput("dl_arrival_ns must be an integer or 'lost'", where);
      }
      if (ul < t_sample || edge < ul || (f.dl_ok && dl < edge)) {
        return core::BadInput(
            "times go backwards: need t_sample <= ul_arrival <= edge_done <= "
            "dl_arrival",
            where);
      }
      f.ul_ns = ul - t_sample, f.back_ns = edge - ul, f.dl_ns = f.dl_ok ? dl - edge : 0;
    }
    if (!control::ParseCommandFate(cells[6]).ok()) {
      return core::BadInput(fmt::format("unknown command fate '{}'", cells[6]), where);
    }
    fates.push_back(f);
  }
  if (!header)
    return core::BadInput(fmt::format("no header '{}'", TraceHeader()), core::AtFile(path));
  if (static_cast<std::int64_t>(fates.size()) < wanted) {
    return core::BadInput(fmt::format("has {} loops; the run needs {} periods x {} robots = {}",
                                      fates.size(), periods, robots, wanted),
                          core::AtFile(path));
  }
  return fates;
}

}  // namespace qocsim::sim
