#include "sim/recording.h"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "core/columns.h"
#include "core/enum_names.h"
#include "core/input_file.h"
#include "network/dimensioning.h"
#include "sim/experiment.h"

namespace qocsim::sim {

// recording.json's per-frame fleet AUC so far [s], written and read here.
constexpr const char* kSoFarKey = "fleet_auc_so_far_s";

Recording MakeRecording(const Experiment& run, RobotModel model, const ClosedLoopResult& result,
                        const std::string& scene_name) {
  const ClosedLoopSetup& setup = run.loop;
  Recording r;
  r.frames = result.frames;
  for (Frame& f : r.frames) {  // an ideal robot's body is its point, as trajectory.csv says
    if (!f.bodies.empty()) continue;
    for (std::size_t i = 0; i < f.points.size(); ++i) {
      f.bodies.push_back({f.points[i].x, f.points[i].y, 0, 0, 0, f.yaw[i]});
    }
  }
  r.consensus_point = result.consensus_point;
  r.robots = setup.consensus.robots;
  r.offsets = result.offsets;
  const network::SlotGrid& grid = run.problem.grid;
  for (int j = 0; j < grid.slots_per_period(); ++j) r.pattern += static_cast<char>(grid.type(j));
  r.slot_ns = grid.slot_ns();
  r.period_ns = setup.consensus.period_ns;
  r.sample_offset_ns = setup.consensus.sample_offset_ns;
  r.length = setup.agv.length;
  r.width = setup.agv.width;
  r.height = setup.agv.height;
  r.scene = scene_name;
  r.model = model;
  r.scheme = scheduler::ToString(run.scene.scenario.scheme);
  r.rule = scheduler::ToString(run.scene.scenario.rule);
  if (run.scene.scenario.PerPacketDelays()) {
    r.link = run.scene.scenario.trace.empty() ? RecordedLink::kMeasured : RecordedLink::kTrace;
    r.late_command = control::ToString(run.scene.scenario.table.consensus.late_command);
  }
  r.lookahead = setup.agv.lookahead;
  r.wheels = result.wheels;
  for (const scheduler::RobotPlan& p : run.plan.robots) {
    auto& ul = r.ul_slots.emplace_back();
    auto& dl = r.dl_slots.emplace_back();
    for (const auto& a : p.ul) ul.push_back(a.slot);
    for (const auto& a : p.dl) dl.push_back(a.slot);
  }
  r.period_losses = result.period_losses;
  for (const Frame& f : r.frames) r.fleet_auc_so_far.push_back(FleetAucSoFar(result, f.t));
  return r;
}

namespace {
constexpr core::EnumName<RecordedLink> kLinkNames[] = {{RecordedLink::kSlots, "slots"},
                                                       {RecordedLink::kMeasured, "measured"},
                                                       {RecordedLink::kTrace, "trace"}};
}  // namespace

const char* ToString(RecordedLink link) { return core::NameOf(kLinkNames, link); }
core::Result<RecordedLink> ParseRecordedLink(const std::string& text) {
  return core::ParseName(kLinkNames, text, "link");
}

double Disagreement(const Recording& r, std::size_t f, int i) {
  const core::Point2 p = r.frames[f].points[i];
  const core::Point2 o = r.offsets.empty() ? core::Point2{} : r.offsets[i];
  return std::hypot(p.x - o.x - r.consensus_point.x, p.y - o.y - r.consensus_point.y);
}

const core::Columns<TrajectoryRow>& TrajectoryColumns() {
  using core::Cell, core::CellKind;
  using R = TrajectoryRow;
  static const core::Columns<TrajectoryRow> columns = {
      {"t_s", "s", CellKind::kNumber, "frame time", [](const R& r) { return Cell(r.frame->t); }},
      {"robot", "", CellKind::kInteger, "the robot",
       [](const R& r) { return core::Integer(r.robot); }},
      {"x_m", "m", CellKind::kNumber, "controlled point x",
       [](const R& r) { return Cell(r.frame->points[r.robot].x); }},
      {"y_m", "m", CellKind::kNumber, "controlled point y",
       [](const R& r) { return Cell(r.frame->points[r.robot].y); }},
      {"yaw_rad", "rad", CellKind::kNumber, "heading",
       [](const R& r) { return Cell(r.frame->yaw[r.robot]); }},
      {"lost", "", CellKind::kInteger, "1 if the robot's last packet was lost",
       [](const R& r) { return core::Integer(r.frame->lost[r.robot] != 0); }},
      {"body_x_m", "m", CellKind::kNumber, "body centre x",
       [](const R& r) { return Cell(r.frame->bodies[r.robot].x); }},
      {"body_y_m", "m", CellKind::kNumber, "body centre y",
       [](const R& r) { return Cell(r.frame->bodies[r.robot].y); }},
      {"body_z_m", "m", CellKind::kNumber, "body centre z",
       [](const R& r) { return Cell(r.frame->bodies[r.robot].z); }},
      {"body_roll_rad", "rad", CellKind::kNumber, "body roll",
       [](const R& r) { return Cell(r.frame->bodies[r.robot].roll); }},
      {"body_pitch_rad", "rad", CellKind::kNumber, "body pitch",
       [](const R& r) { return Cell(r.frame->bodies[r.robot].pitch); }},
      {"body_yaw_rad", "rad", CellKind::kNumber, "body yaw",
       [](const R& r) { return Cell(r.frame->bodies[r.robot].yaw); }},
      {"safety", "", CellKind::kInteger,
       "what the safety layer does: 0 nothing, 1 slows, 2 holds, 3 holds deadlocked",
       [](const R& r) {
         return core::Integer(r.frame->safety.empty() ? 0 : r.frame->safety[r.robot]);
       }},
      {"contact", "", CellKind::kInteger, "1 if the body touches another robot",
       [](const R& r) {
         return core::Integer(!r.frame->contact.empty() && r.frame->contact[r.robot] != 0);
       }},
  };
  return columns;
}

namespace {
// Format 1 recordings hold the first six columns, format 2 the first twelve (no safety and
// contact).
constexpr std::size_t kFormat1Columns = 6, kFormat2Columns = 12;

std::size_t TrajectoryColumnCount(int format) {
  return format < 2 ? kFormat1Columns : format < 3 ? kFormat2Columns : TrajectoryColumns().size();
}

std::string TrajectoryHeader(int format) {
  auto columns = TrajectoryColumns();
  columns.resize(TrajectoryColumnCount(format));
  return core::CsvHeader(columns);
}
}  // namespace

std::string TrajectoryCsv(const Recording& r) {
  std::string out = TrajectoryHeader(kRecordingFormat) + "\n";
  for (const Frame& f : r.frames) {
    for (int i = 0; i < r.robots; ++i) out += core::CsvLine(TrajectoryColumns(), {&f, i}) + "\n";
  }
  return out;
}

std::string RecordingJson(const Recording& r) {
  nlohmann::ordered_json offsets = nlohmann::ordered_json::array();
  for (const auto& o : r.offsets) offsets.push_back({o.x, o.y});
  const nlohmann::ordered_json base{{"robots", r.robots},
                                    {"frames", r.frames.size()},
                                    {"consensus_point", {r.consensus_point.x, r.consensus_point.y}},
                                    {"offsets", offsets},
                                    {"slot_types", r.pattern},
                                    {"slot_ns", r.slot_ns},
                                    {"period_ns", r.period_ns},
                                    {"sample_offset_ns", r.sample_offset_ns},
                                    {"agv_size_m", {r.length, r.width, r.height}}};
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  j["format"] = r.format;
  j.update(base);
  j["scene"] = r.scene;
  j["model"] = r.model_name();
  j["scheme"] = r.scheme;
  j["reliability_rule"] = r.rule;
  j["link"] = ToString(r.link);
  j["late_command"] = r.late_command;
  j["lookahead_m"] = r.lookahead;
  nlohmann::ordered_json wheels = nlohmann::ordered_json::array();
  for (const agv::Wheel& w : r.wheels) wheels.push_back({w.x, w.y, w.z, w.radius, w.width});
  j["wheels_m"] = wheels;  // x, y, z, radius, width in the chassis frame
  j["ul_slots"] = r.ul_slots;
  j["dl_slots"] = r.dl_slots;
  nlohmann::ordered_json losses = {{"uplink", nlohmann::ordered_json::array()},
                                   {"late", nlohmann::ordered_json::array()},
                                   {"downlink", nlohmann::ordered_json::array()}};
  for (const PeriodLosses& p : r.period_losses) {
    losses["uplink"].push_back(p.uplink);
    losses["late"].push_back(p.late);
    losses["downlink"].push_back(p.downlink);
  }
  j["period_losses"] = losses;
  nlohmann::ordered_json so_far = nlohmann::ordered_json::array();
  for (double v : r.fleet_auc_so_far) so_far.push_back(core::JsonNumber(v));
  j[kSoFarKey] = so_far;  // per frame
  return j.dump(2) + "\n";
}

core::Result<Recording> LoadRecording(const std::string& dir) {
  Recording r;
  std::optional<std::int64_t> frames_declared;
  const std::string meta_path = dir + "/recording.json";
  auto meta = core::ReadInputFile(meta_path, 64 * core::kMiB, "recording.json");
  if (!meta.ok()) {
    core::Error e = meta.error();  // keeps its errno: Python raises FileNotFoundError
    e.message += " (was this directory written by qocsim run?)";
    return e;
  }
  try {
    const auto j = nlohmann::json::parse(*meta);
    for (const char* whole : {"robots", "slot_ns", "period_ns", "sample_offset_ns"}) {
      if (!j.at(whole).is_number_integer()) {
        return core::BadInput(fmt::format("{}: must be a whole number", whole),
                              core::AtFile(meta_path));
      }
    }
    const auto robots = j.at("robots").get<std::int64_t>();  // range-checked before narrowing
    if (robots < 1 || robots > network::kMaxRobots) {
      return core::BadInput(fmt::format("robots: must be in [1, {}]", network::kMaxRobots),
                            core::AtFile(meta_path));
    }
    r.robots = static_cast<int>(robots);
    if (j.contains("frames")) frames_declared = j.at("frames").get<std::int64_t>();
    r.consensus_point = {j.at("consensus_point").at(0).get<double>(),
                         j.at("consensus_point").at(1).get<double>()};
    for (const auto& o : j.at("offsets"))
      r.offsets.push_back({o.at(0).get<double>(), o.at(1).get<double>()});
    r.pattern = j.at("slot_types").get<std::string>();
    r.slot_ns = j.at("slot_ns").get<core::TimeNs>();
    r.period_ns = j.at("period_ns").get<core::TimeNs>();
    r.sample_offset_ns = j.at("sample_offset_ns").get<core::TimeNs>();
    r.length = j.at("agv_size_m").at(0).get<double>();
    r.width = j.at("agv_size_m").at(1).get<double>();
    r.height = j.at("agv_size_m").at(2).get<double>();
    r.format = 1;
    if (j.contains("format")) {
      if (!j.at("format").is_number_integer()) {
        return core::BadInput("format: must be a whole number", core::AtFile(meta_path));
      }
      const auto format = j.at("format").get<std::int64_t>();
      if (format < 1 || format > kRecordingFormat) {
        return core::BadInput(fmt::format("format: {} is not one this qocsim reads (1..{})", format,
                                          kRecordingFormat),
                              core::AtFile(meta_path));
      }
      r.format = static_cast<int>(format);
    }
    if (r.format >= 2) {
      r.scene = j.at("scene").get<std::string>();
      const std::string model = j.at("model").get<std::string>();
      auto parsed = ParseRobotModel(model);
      if (!parsed.ok())
        return core::BadInput("model: '" + model + "' is not a model", core::AtFile(meta_path));
      r.model = *parsed;
      r.scheme = j.at("scheme").get<std::string>();
      r.rule = j.at("reliability_rule").get<std::string>();
      if (j.contains("link")) {  // written since per-packet delays; slots before
        auto link = ParseRecordedLink(j.at("link").get<std::string>());
        if (!link.ok())
          return core::BadInput("link: must be slots, measured or trace", core::AtFile(meta_path));
        r.link = *link;
        r.late_command = j.value("late_command", "");
      }
      r.lookahead = j.at("lookahead_m").get<double>();
      for (const auto& w : j.at("wheels_m")) {
        r.wheels.push_back({w.at(0).get<double>(), w.at(1).get<double>(), w.at(2).get<double>(),
                            w.at(3).get<double>(), w.at(4).get<double>()});
      }
      r.ul_slots = j.at("ul_slots").get<std::vector<std::vector<int>>>();
      r.dl_slots = j.at("dl_slots").get<std::vector<std::vector<int>>>();
      const auto& losses = j.at("period_losses");
      const auto ul = losses.at("uplink").get<std::vector<int>>();
      const auto late = losses.at("late").get<std::vector<int>>();
      const auto dl = losses.at("downlink").get<std::vector<int>>();
      if (ul.size() != late.size() || ul.size() != dl.size()) {
        return core::BadInput("period_losses: uplink, late and downlink differ in length",
                              core::AtFile(meta_path));
      }
      for (std::size_t k = 0; k < ul.size(); ++k)
        r.period_losses.push_back({ul[k], late[k], dl[k]});
      if (j.contains(kSoFarKey)) {
        for (const auto& v : j.at(kSoFarKey)) {
          r.fleet_auc_so_far.push_back(v.is_null() ? std::nan("") : v.get<double>());
        }
      }
    }
  } catch (const std::exception& e) {
    return core::BadInput(fmt::format("unreadable: {}", e.what()), core::AtFile(meta_path));
  }
  // Checked like a scene: the renderer divides by these and sizes arrays from them.
  auto bad = [&](const char* field, const std::string& problem) {
    return core::BadInput(fmt::format("{}: {}", field, problem), core::AtFile(meta_path));
  };
  if (r.robots < 1 || r.robots > network::kMaxRobots) {
    return bad("robots", fmt::format("must be in [1, {}]", network::kMaxRobots));
  }
  if (!r.offsets.empty() && static_cast<int>(r.offsets.size()) != r.robots) {
    return bad("offsets", fmt::format("{} offsets for {} robots", r.offsets.size(), r.robots));
  }
  if (r.slot_ns <= 0) return bad("slot_ns", "must be > 0");
  if (r.period_ns <= 0 || r.period_ns % r.slot_ns != 0) {
    return bad("period_ns", "must be a positive whole number of slots");
  }
  if (r.sample_offset_ns < 0 || r.sample_offset_ns >= r.period_ns) {
    return bad("sample_offset_ns", "must be in [0, period_ns)");
  }
  if (r.pattern.empty() || r.pattern.find_first_not_of("UD") != std::string::npos) {
    return bad("slot_types", "must be a non-empty string of U and D");
  }
  if (static_cast<core::TimeNs>(r.pattern.size()) != r.period_ns / r.slot_ns) {
    return bad("slot_types", fmt::format("has {} slots, the period {} (period_ns / slot_ns)",
                                         r.pattern.size(), r.period_ns / r.slot_ns));
  }
  for (const double v : {r.length, r.width, r.height}) {
    if (!(v > 0.0 && v < 1e3)) return bad("agv_size_m", "sizes must be in (0, 1000) m");
  }
  if (!std::isfinite(r.consensus_point.x) || !std::isfinite(r.consensus_point.y)) {
    return bad("consensus_point", "must be finite");
  }
  if (r.format >= 2) {
    if (!(r.lookahead >= 0.0 && r.lookahead < 1e3))
      return bad("lookahead_m", "must be in [0, 1000)");
    for (const agv::Wheel& w : r.wheels) {
      const bool inside = std::abs(w.x) < 1e3 && std::abs(w.y) < 1e3 && std::abs(w.z) < 1e3;
      if (!inside || !(w.radius > 0 && w.radius < 1e3) || !(w.width > 0 && w.width < 1e3)) {
        return bad("wheels_m", "each wheel is x, y, z within 1 km, radius and width in (0, 1000)");
      }
    }
    const int slots = static_cast<int>(r.pattern.size());
    for (const auto* plan : {&r.ul_slots, &r.dl_slots}) {
      const char* field = plan == &r.ul_slots ? "ul_slots" : "dl_slots";
      if (!plan->empty() && static_cast<int>(plan->size()) != r.robots) {
        return bad(field, fmt::format("{} robots' slots for {} robots", plan->size(), r.robots));
      }
      for (const auto& robot : *plan) {
        for (const int s : robot) {
          if (s < 0 || s >= slots)
            return bad(field, fmt::format("slot {} outside [0, {})", s, slots));
        }
      }
    }
    for (const PeriodLosses& p : r.period_losses) {
      for (const int v : {p.uplink, p.late, p.downlink}) {
        if (v < 0 || v > r.robots) return bad("period_losses", "counts must be in [0, robots]");
      }
    }
  }
  const std::string traj_path = dir + "/trajectory.csv";
  auto traj_text = core::ReadInputFile(traj_path, 4096 * core::kMiB, "trajectory.csv");
  if (!traj_text.ok()) return traj_text.error();
  std::istringstream traj(*traj_text);
  std::string line;
  std::getline(traj, line);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const std::string header = TrajectoryHeader(r.format);
  if (line != header) {
    return core::BadInput(
        fmt::format("the header must be {} (recording.json says format {}){}", header, r.format,
                    r.format >= 2 && line == TrajectoryHeader(1)
                        ? ": these are format 1's columns, "
                          "without the body pose"
                        : ""),
        core::AtFile(traj_path + ":1"));
  }
  const std::size_t columns = TrajectoryColumnCount(r.format);
  int next_robot = 0;
  for (int line_no = 2; std::getline(traj, line); ++line_no) {
    const auto row = core::ParseCsvNumbers(line, columns);
    const bool flags = !row || columns <= kFormat2Columns ||
                       ((*row)[12] == std::floor((*row)[12]) && (*row)[12] >= 0 &&
                        (*row)[12] <= 3 && ((*row)[13] == 0 || (*row)[13] == 1));
    const bool whole = row && (*row)[1] == std::floor((*row)[1]) && (*row)[1] >= 0 &&
                       (*row)[1] < r.robots && ((*row)[5] == 0 || (*row)[5] == 1) && flags;
    if (!whole) {
      return core::BadInput(fmt::format("expected {} (robot in [0, {}), lost 0 or 1, safety 0..3, "
                                        "contact 0 or 1)",
                                        header, r.robots),
                            core::AtFile(fmt::format("{}:{}", traj_path, line_no)));
    }
    const double t = (*row)[0], x = (*row)[2], y = (*row)[3], yaw = (*row)[4];
    const int robot = static_cast<int>((*row)[1]), lost = static_cast<int>((*row)[5]);
    if (robot != next_robot) {
      return core::BadInput(fmt::format("robot {} where robot {} was due (rows in robot order, "
                                        "every robot at every time)",
                                        robot, next_robot),
                            core::AtFile(fmt::format("{}:{}", traj_path, line_no)));
    }
    next_robot = (robot + 1) % r.robots;
    if (robot == 0) {
      Frame f;
      f.t = t;
      f.points.resize(r.robots);
      f.yaw.resize(r.robots);
      f.lost.resize(r.robots);
      f.bodies.resize(r.robots);
      if (columns > kFormat2Columns) f.safety.resize(r.robots), f.contact.resize(r.robots);
      r.frames.push_back(std::move(f));
    }
    if (r.frames.empty())
      return core::BadInput("frames must start with robot 0",
                            core::AtFile(fmt::format("{}:{}", traj_path, line_no)));
    Frame& f = r.frames.back();
    f.points[robot] = {x, y};
    f.yaw[robot] = yaw;
    f.lost[robot] = static_cast<char>(lost != 0);
    f.bodies[robot] = columns >= kFormat2Columns ? core::Pose3{(*row)[6], (*row)[7],  (*row)[8],
                                                               (*row)[9], (*row)[10], (*row)[11]}
                                                 : core::Pose3{x, y, 0, 0, 0, yaw};
    if (columns > kFormat2Columns) {
      f.safety[robot] = static_cast<char>((*row)[12]);
      f.contact[robot] = static_cast<char>((*row)[13]);
    }
  }
  if (r.frames.empty()) return core::BadInput("no frames", core::AtFile(traj_path));
  if (frames_declared && *frames_declared != static_cast<std::int64_t>(r.frames.size())) {
    return core::BadInput(fmt::format("has {} frames where recording.json says {}", r.frames.size(),
                                      *frames_declared),
                          core::AtFile(traj_path));
  }
  if (next_robot != 0) {
    return core::BadInput(
        fmt::format("the last frame stops at robot {} of {}", next_robot, r.robots),
        core::AtFile(traj_path));
  }
  if (!r.fleet_auc_so_far.empty() && r.fleet_auc_so_far.size() != r.frames.size()) {
    return core::BadInput(fmt::format("{}: {} values for {} frames", kSoFarKey,
                                      r.fleet_auc_so_far.size(), r.frames.size()),
                          core::AtFile(meta_path));
  }
  return r;
}

}  // namespace qocsim::sim
