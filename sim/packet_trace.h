#pragma once
// Packet traces (docs/model.md §4b): every loop's history as CSV, written by `qocsim run --trace`
// and replayed by `network.trace`, so a run measured on a testbed or produced by a network
// simulator drives the same robots. Times are integer nanoseconds, so a replay is exact:
//   robot,period,t_sample_ns,ul_arrival_ns,edge_done_ns,dl_arrival_ns,command
// ul_arrival_ns is `lost` when the uplink was lost (then edge_done_ns and dl_arrival_ns are
// empty); dl_arrival_ns is `lost` when the downlink was; command is what became of the command
// (uplink_lost, downlink_lost, late, out_of_order, applied, applied_late, in_flight).
#include <cstdint>
#include <string>
#include <vector>

#include "control/timed_loop.h"
#include "core/columns.h"
#include "core/result.h"

namespace qocsim::sim {

// The trace's columns: the writer, the reader's header check and the docs follow them.
const core::Columns<control::LoopRecord>& TraceColumns();
std::string TraceHeader();

std::string TraceCsv(const std::vector<control::LoopRecord>& records);

// The fates of a trace, robot-major within each period, for `robots` robots sampled at
// sample_offset + k period. Every row is checked (file:line): columns, order, times that go
// backwards, a sample time off the schedule. Periods beyond `periods` are ignored.
core::Result<std::vector<control::PacketFate>> ReadTrace(const std::string& path, int robots,
                                                         std::int64_t periods,
                                                         core::TimeNs period_ns,
                                                         core::TimeNs sample_offset_ns);

}  // namespace qocsim::sim
