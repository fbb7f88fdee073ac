#pragma once
// A recorded run, enough to draw it again without simulating: the frames (controlled points,
// headings, body poses, lost packets), the consensus point and formation offsets, the slot grid
// and plan, the losses per period, the AGV's size and wheels, and the labels a frame shows.
// Stored as trajectory.csv and recording.json in the run's directory.
//
// Format 3 (this one) adds what the safety layer does to each robot and whether it touches
// another to trajectory.csv. Format 2 added the body pose columns to trajectory.csv and the
// labels, wheels, plan slots and period losses to recording.json. Older recordings still load:
// format 2 without safety marks, format 1 (no "format" key) with the bodies drawn at the
// controlled point, on the floor.
#include <optional>
#include <string>
#include <vector>

#include "core/columns.h"
#include "core/result.h"
#include "sim/closed_loop.h"

namespace qocsim::sim {

struct Experiment;

inline constexpr int kRecordingFormat = 3;

// How a recorded run's commands travelled: a slot plan, per-packet delays drawn from a measured
// link, or a replayed packet trace.
enum class RecordedLink { kSlots, kMeasured, kTrace };
const char* ToString(RecordedLink link);
core::Result<RecordedLink> ParseRecordedLink(const std::string& text);

struct Recording {
  int format = kRecordingFormat;
  std::vector<Frame> frames;  // format 1: bodies at the controlled points, z = 0
  core::Point2 consensus_point;
  std::vector<core::Point2> offsets;                              // centred r_i (empty: rendezvous)
  std::string pattern;                                            // one char per slot of the period
  core::TimeNs slot_ns = 0, period_ns = 0, sample_offset_ns = 0;  // always from the run
  double length = 0, width = 0, height = 0;                       // AGV body [m]
  int robots = 0;
  // Format 2 (empty or 0 in format 1 recordings).
  std::string scene, scheme, rule;  // what the frames are labelled with
  std::optional<RobotModel> model;  // none in format 1 recordings (drawn as AGV bodies)
  RecordedLink link = RecordedLink::kSlots;
  std::string late_command;                          // the policy for per-packet delays
  double lookahead = 0;                              // [m]
  std::vector<agv::Wheel> wheels;                    // in the chassis frame
  std::vector<std::vector<int>> ul_slots, dl_slots;  // per robot, the plan's slots
  std::vector<PeriodLosses> period_losses;           // per period from the first sample
  // Per frame, the fleet AUC so far from the run's own integrals (FleetAucSoFar); empty in
  // recordings made before it was kept, which the frames then integrate themselves.
  std::vector<double> fleet_auc_so_far;

  bool ideal() const { return model == RobotModel::kIdeal; }
  const char* model_name() const { return model ? ToString(*model) : ""; }
};

// `scene_name` labels the frames (the scene file's name).
Recording MakeRecording(const Experiment& run, RobotModel model, const ClosedLoopResult& result,
                        const std::string& scene_name);
// trajectory.csv: a row per (frame, robot), in these columns (format 1: the first six).
struct TrajectoryRow {
  const Frame* frame;
  int robot;
};
const core::Columns<TrajectoryRow>& TrajectoryColumns();
std::string TrajectoryCsv(const Recording& r);
std::string RecordingJson(const Recording& r);
core::Result<Recording> LoadRecording(const std::string& dir);

// |x_i - r_i - x_C| of robot i in frame f.
double Disagreement(const Recording& r, std::size_t f, int i);

}  // namespace qocsim::sim
