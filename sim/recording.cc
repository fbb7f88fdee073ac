#include "sim/recording.h"

#include <fmt/format.h>

#include <cmath>
#include <optional>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/input_file.h"

namespace qocsim::sim {

Recording MakeRecording(const ClosedLoopSetup& setup, const ClosedLoopResult& result,
                        const std::string& slot_types, core::TimeNs slot_ns) {
  Recording r;
  r.frames = result.frames;
  r.consensus_point = result.consensus_point;
  const int n = setup.consensus.robots;
  r.robots = n;
  r.offsets = result.offsets;
  r.pattern = slot_types;
  r.slot_ns = slot_ns;
  r.period_ns = setup.consensus.period_ns;
  r.sample_offset_ns = setup.consensus.sample_offset_ns;
  r.length = setup.agv.length;
  r.width = setup.agv.width;
  r.height = setup.agv.height;
  return r;
}

double Disagreement(const Recording& r, std::size_t f, int i) {
  const core::Point2 p = r.frames[f].points[i];
  const core::Point2 o = r.offsets.empty() ? core::Point2{} : r.offsets[i];
  return std::hypot(p.x - o.x - r.consensus_point.x, p.y - o.y - r.consensus_point.y);
}

std::string TrajectoryCsv(const Recording& r) {
  std::string out = "t_s,robot,x_m,y_m,yaw_rad,lost\n";
  for (const Frame& f : r.frames) {
    for (int i = 0; i < r.robots; ++i) {
      out += fmt::format("{},{},{},{},{},{}\n", f.t, i, f.points[i].x, f.points[i].y, f.yaw[i],
                         int(f.lost[i]));
    }
  }
  return out;
}

std::string RecordingJson(const Recording& r) {
  nlohmann::ordered_json offsets = nlohmann::ordered_json::array();
  for (const auto& o : r.offsets) offsets.push_back({o.x, o.y});
  return nlohmann::ordered_json{{"robots", r.robots},
                                {"frames", r.frames.size()},
                                {"consensus_point", {r.consensus_point.x, r.consensus_point.y}},
                                {"offsets", offsets},
                                {"slot_types", r.pattern},
                                {"slot_ns", r.slot_ns},
                                {"period_ns", r.period_ns},
                                {"sample_offset_ns", r.sample_offset_ns},
                                {"agv_size_m", {r.length, r.width, r.height}}}
             .dump(2) +
         "\n";
}

core::Result<Recording> LoadRecording(const std::string& dir) {
  Recording r;
  std::optional<std::int64_t> frames_declared;
  const std::string meta_path = dir + "/recording.json";
  auto meta = core::ReadInputFile(meta_path, 64 * core::kMiB, "recording.json");
  if (!meta.ok()) {
    return core::BadInput(meta.error().message + " (was this directory written by qocsim run?)",
                          meta_path);
  }
  try {
    const auto j = nlohmann::json::parse(*meta);
    for (const char* whole : {"robots", "slot_ns", "period_ns", "sample_offset_ns"}) {
      if (!j.at(whole).is_number_integer()) {
        return core::BadInput(fmt::format("{}: must be a whole number", whole), meta_path);
      }
    }
    const auto robots = j.at("robots").get<std::int64_t>();  // range-checked before narrowing
    if (robots < 1 || robots > 1'000'000) {
      return core::BadInput("robots: must be in [1, 1000000]", meta_path);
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
  } catch (const std::exception& e) {
    return core::BadInput(fmt::format("unreadable: {}", e.what()), meta_path);
  }
  // Checked like a scene: the renderer divides by these and sizes arrays from them.
  auto bad = [&](const char* field, const std::string& problem) {
    return core::BadInput(fmt::format("{}: {}", field, problem), meta_path);
  };
  if (r.robots < 1 || r.robots > 1'000'000) return bad("robots", "must be in [1, 1000000]");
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
  for (const double v : {r.length, r.width, r.height}) {
    if (!(v > 0.0 && v < 1e3)) return bad("agv_size_m", "sizes must be in (0, 1000) m");
  }
  if (!std::isfinite(r.consensus_point.x) || !std::isfinite(r.consensus_point.y)) {
    return bad("consensus_point", "must be finite");
  }
  const std::string traj_path = dir + "/trajectory.csv";
  auto traj_text = core::ReadInputFile(traj_path, 4096 * core::kMiB, "trajectory.csv");
  if (!traj_text.ok()) return traj_text.error();
  std::istringstream traj(*traj_text);
  std::string line;
  std::getline(traj, line);  // header
  int next_robot = 0;
  for (int line_no = 2; std::getline(traj, line); ++line_no) {
    const auto row = core::ParseCsvNumbers(line, 6);
    const bool whole = row && (*row)[1] == std::floor((*row)[1]) && (*row)[1] >= 0 &&
                       (*row)[1] < r.robots && ((*row)[5] == 0 || (*row)[5] == 1);
    if (!whole) {
      return core::BadInput(
          fmt::format("expected t_s,robot,x_m,y_m,yaw_rad,lost (robot in [0, {}), lost 0 or 1)",
                      r.robots),
          fmt::format("{}:{}", traj_path, line_no));
    }
    const double t = (*row)[0], x = (*row)[2], y = (*row)[3], yaw = (*row)[4];
    const int robot = static_cast<int>((*row)[1]), lost = static_cast<int>((*row)[5]);
    if (robot != next_robot) {
      return core::BadInput(fmt::format("robot {} where robot {} was due (rows in robot order, "
                                        "every robot at every time)",
                                        robot, next_robot),
                            fmt::format("{}:{}", traj_path, line_no));
    }
    next_robot = (robot + 1) % r.robots;
    if (robot == 0) {
      Frame f;
      f.t = t;
      f.points.resize(r.robots);
      f.yaw.resize(r.robots);
      f.lost.resize(r.robots);
      r.frames.push_back(std::move(f));
    }
    if (r.frames.empty())
      return core::BadInput("frames must start with robot 0",
                            fmt::format("{}:{}", traj_path, line_no));
    Frame& f = r.frames.back();
    f.points[robot] = {x, y};
    f.yaw[robot] = yaw;
    f.lost[robot] = static_cast<char>(lost != 0);
  }
  if (r.frames.empty()) return core::BadInput("no frames", traj_path);
  if (frames_declared && *frames_declared != static_cast<std::int64_t>(r.frames.size())) {
    return core::BadInput(fmt::format("has {} frames where recording.json says {}",
                                      r.frames.size(), *frames_declared),
                          traj_path);
  }
  if (next_robot != 0) {
    return core::BadInput(
        fmt::format("the last frame stops at robot {} of {}", next_robot, r.robots), traj_path);
  }
  return r;
}

}  // namespace qocsim::sim
