#pragma once
// A recorded run, enough to draw it again without simulating: the frames (controlled points,
// headings, lost packets), the consensus point and formation offsets, the slot grid and the
// AGV size. Stored as trajectory.csv and recording.json in the run's directory.
#include <string>
#include <vector>

#include "core/result.h"
#include "sim/closed_loop.h"

namespace qocsim::sim {

struct Recording {
  std::vector<Frame> frames;
  core::Point2 consensus_point;
  std::vector<core::Point2> offsets;                              // centred r_i (empty: rendezvous)
  std::string pattern;                                            // one char per slot of the period
  core::TimeNs slot_ns = 0, period_ns = 0, sample_offset_ns = 0;  // always from the run
  double length = 0, width = 0, height = 0;                       // AGV body [m]
  int robots = 0;
};

Recording MakeRecording(const ClosedLoopSetup& setup, const ClosedLoopResult& result,
                        const std::string& slot_types, core::TimeNs slot_ns);
std::string TrajectoryCsv(const Recording& r);
std::string RecordingJson(const Recording& r);
core::Result<Recording> LoadRecording(const std::string& dir);

// |x_i - r_i - x_C| of robot i in frame f.
double Disagreement(const Recording& r, std::size_t f, int i);

}  // namespace qocsim::sim
