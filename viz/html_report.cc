#include "viz/html_report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "render/plot.h"

namespace qocsim::viz {
namespace {

std::string Cell(const nlohmann::ordered_json& v) {
  if (v.is_string()) return render::XmlEscape(v.get<std::string>());
  if (v.is_number_float()) return fmt::format("{:.6g}", v.get<double>());
  if (v.is_null()) return "&ndash;";
  return render::XmlEscape(v.dump());
}

// A key-value table of an object's scalars; its arrays of objects become tables of their own.
void Tables(const std::string& name, const nlohmann::ordered_json& j, std::string& out, bool top) {
  std::string rows;
  std::vector<std::pair<std::string, const nlohmann::ordered_json*>> nested;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const auto& v = it.value();
    if (v.is_object() || (v.is_array() && !v.empty() && v.front().is_object())) {
      nested.emplace_back(it.key(), &v);
    } else {
      rows +=
          fmt::format("<tr><th>{}</th><td>{}</td></tr>\n", render::XmlEscape(it.key()), Cell(v));
    }
  }
  if (!rows.empty()) {
    out += fmt::format("<table class=\"kv\" id=\"{}\"><caption>{}</caption>\n{}</table>\n",
                       top ? "metrics" : "metrics-" + render::XmlEscape(name),
                       render::XmlEscape(name), rows);
  }
  for (const auto& [key, v] : nested) {
    if (v->is_object()) {
      Tables(top ? key : name + "." + key, *v, out, false);
      continue;
    }
    // Rows of objects: the first row's keys are the columns.
    std::string head, body;
    for (auto it = v->front().begin(); it != v->front().end(); ++it) {
      if (!it.value().is_structured()) head += "<th>" + render::XmlEscape(it.key()) + "</th>";
    }
    for (const auto& row : *v) {
      body += "<tr>";
      for (auto it = v->front().begin(); it != v->front().end(); ++it) {
        if (it.value().is_structured()) continue;
        body += "<td>" + (row.contains(it.key()) ? Cell(row.at(it.key())) : "") + "</td>";
      }
      body += "</tr>\n";
    }
    out += fmt::format(
        "<details><summary>{} ({} rows)</summary><table class=\"rows\" id=\"metrics-{}\">"
        "<thead><tr>{}</tr></thead><tbody>\n{}</tbody></table></details>\n",
        render::XmlEscape(key), v->size(), render::XmlEscape(key), head, body);
  }
}

double Number(const nlohmann::ordered_json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_number() ? it->get<double>() : std::nan("");
}

// A peak against its declared limit, beyond 2% (the step's resolution): a warning naming both.
void CheckLimit(const nlohmann::ordered_json& f, const char* peak, const char* limit,
                const char* what, const char* unit, std::vector<Finding>& out) {
  const double p = Number(f, peak), l = Number(f, limit);
  if (std::isfinite(p) && std::isfinite(l) && p > 1.02 * l) {
    out.push_back({Finding::Level::kWarn,
                   fmt::format("{} {:.3g} {} exceeds its limit {:.3g} {} ({} against {})", what, p,
                               unit, l, unit, peak, limit)});
  }
}

const char* LevelName(Finding::Level level) {
  switch (level) {
    case Finding::Level::kFail:
      return "fail";
    case Finding::Level::kWarn:
      return "warn";
    default:
      return "ok";
  }
}

std::string& StoredCommandLine() {
  static std::string line;
  return line;
}

}  // namespace

std::vector<Finding> RunFindings(const nlohmann::ordered_json& m) {
  std::vector<Finding> out;
  if (!m.contains("fleet")) return out;
  const auto& f = m.at("fleet");
  using L = Finding::Level;
  if (f.value("diverged", false)) {
    out.push_back({L::kFail, "the run diverged: " + f.value("diverged_reason", std::string())});
  }
  if (f.contains("physical_fault") && f.at("physical_fault").is_string()) {
    out.push_back({L::kFail, "physical fault: " + f.at("physical_fault").get<std::string>()});
  }
  if (const double d = Number(f, "deadlocked_at_end"); d > 0) {
    out.push_back(
        {L::kFail, fmt::format("{:g} robots ended deadlocked, held by the safety layer", d)});
  }
  if (const double c = Number(f, "contact_episodes"); c > 0) {
    out.push_back(
        {L::kWarn,
         fmt::format("{:g} contact episodes between {:g} pairs, closing up to {:.3g} m/s, "
                     "peak force {:.3g} N (contacts.csv)",
                     c, Number(f, "contact_pairs"), Number(f, "max_closing_speed_mps"),
                     Number(f, "peak_contact_force_n"))});
  }
  CheckLimit(f, "body_peak_speed_mps", "v_max_mps", "body speed", "m/s", out);
  CheckLimit(f, "peak_wheel_speed_mps", "v_max_mps", "wheel speed", "m/s", out);
  CheckLimit(f, "drive_peak_accel_mps2", "a_max_mps2", "drive acceleration", "m/s^2", out);
  CheckLimit(f, "peak_yaw_rate_radps", "omega_max_radps", "yaw rate", "rad/s", out);
  if (Number(f, "unstable_growth") > 0) {
    out.push_back({L::kWarn, fmt::format("the disagreement grows at {:.3g} /s at the end",
                                         Number(f, "growth_rate_per_s"))});
  }
  const double robots = m.contains("robots") && m.at("robots").is_array()
                            ? static_cast<double>(m.at("robots").size())
                            : std::nan("");
  if (const double settled = Number(f, "settled_robots"); settled < robots) {
    out.push_back({L::kWarn, fmt::format("{:g} of {:g} robots did not settle to 1% of their "
                                         "initial disagreement by the horizon",
                                         robots - settled, robots)});
  }
  std::string network = fmt::format("fleet AUC {:.4g} s", Number(f, "fleet_auc"));
  if (std::isfinite(Number(f, "q_net"))) {
    network += fmt::format(", Q_net {:.4f} (perfect network {:.4g} s)", Number(f, "q_net"),
                           Number(f, "fleet_auc_perfect_network"));
  }
  network += fmt::format("; {:g} of {:g} packets lost",
                         Number(f, "uplink_lost") + Number(f, "late") + Number(f, "downlink_lost"),
                         Number(f, "packets_sent"));
  out.push_back({L::kOk, network});
  if (const double n = Number(f, "safety_interventions"); n > 0) {
    out.push_back({L::kOk, fmt::format("safety layer: {:g} interventions, {:.3g} robot-s held, "
                                       "{:g} deadlocks resolved; least gap {:.3g} m",
                                       n, Number(f, "safety_stopped_robot_s"),
                                       Number(f, "deadlocks"), Number(f, "least_gap_m"))});
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const Finding& a, const Finding& b) { return a.level > b.level; });
  return out;
}

void SetCommandLine(std::string command_line) { StoredCommandLine() = std::move(command_line); }
const std::string& CommandLine() { return StoredCommandLine(); }

std::string RenderHtmlReport(const HtmlReport& r) {
  std::string out =
      fmt::format(R"(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="generator" content="qocsim {}">
<title>{}</title>
<style>
body {{ font-family: "DejaVu Sans", sans-serif; margin: 2em auto; max-width: 1100px; color: #1a1a1f; }}
h1 {{ font-size: 1.5em; }} h2 {{ font-size: 1.2em; margin-top: 1.6em; }}
table {{ border-collapse: collapse; margin: 0.6em 0; font-size: 0.9em; }}
th, td {{ border: 1px solid #ccd; padding: 2px 8px; text-align: left; }}
caption {{ text-align: left; font-weight: bold; padding: 4px 0; }}
figure {{ margin: 1em 0; }} figure svg {{ max-width: 100%; height: auto; }}
pre {{ background: #f3f4f7; padding: 0.8em; overflow-x: auto; font-size: 0.85em; }}
dl.run dt {{ font-weight: bold; float: left; width: 9em; }} dl.run dd {{ margin-left: 10em; }}
ul.findings li {{ margin: 0.2em 0; }}
.fail {{ color: #b00020; font-weight: bold; }} .warn {{ color: #9a5b00; }} .ok {{ color: #1b6e3a; }}
</style></head><body>
<h1 id="title">{}</h1>
<dl class="run" id="provenance">
<dt>command</dt><dd><code>{}</code></dd>
<dt>qocsim</dt><dd>{}</dd>
<dt>seed</dt><dd>{}</dd>
</dl>
)",
                  QOCSIM_VERSION, render::XmlEscape(r.title), render::XmlEscape(r.title),
                  render::XmlEscape(r.command_line), QOCSIM_VERSION, render::XmlEscape(r.seed));
  if (!r.findings.empty()) {
    out += "<h2>What happened</h2>\n<ul class=\"findings\" id=\"findings\">\n";
    for (const Finding& f : r.findings) {
      out += fmt::format("<li class=\"{0}\">{0}: {1}</li>\n", LevelName(f.level),
                         render::XmlEscape(f.text));
    }
    out += "</ul>\n";
  }
  if (!r.video.empty()) {
    out += fmt::format(
        "<h2>Video</h2>\n<video id=\"video\" controls width=\"960\" src=\"{0}\"></video>\n"
        "<p><a href=\"{0}\">{0}</a> (beside this report)</p>\n",
        render::XmlEscape(r.video));
  }
  if (!r.figures.empty()) out += "<h2>Figures</h2>\n";
  for (std::size_t k = 0; k < r.figures.size(); ++k) {
    const std::string& svg = r.figures[k].second;
    const auto start = svg.find("<svg");  // inline: no XML declaration
    out += fmt::format("<figure id=\"figure-{}\">{}<figcaption>{}</figcaption></figure>\n", k + 1,
                       start == std::string::npos ? "" : svg.substr(start),
                       render::XmlEscape(r.figures[k].first));
  }
  if (!r.metrics.is_null()) {
    out += "<h2>Metrics</h2>\n";
    Tables("metrics", r.metrics, out, true);
  }
  if (!r.text.empty()) {
    out += fmt::format("<h2>{}</h2>\n<pre id=\"text\">{}</pre>\n", render::XmlEscape(r.text_title),
                       render::XmlEscape(r.text));
  }
  out += "</body></html>\n";
  return out;
}

std::string ReportVideoPath(const core::OutputDir& out, const std::string& video) {
  if (video.empty()) return "";
  const auto inside = out.StagedPath(video);
  return inside.empty() ? std::filesystem::absolute(video).string()
                        : std::filesystem::relative(inside, out.staging()).string();
}

}  // namespace qocsim::viz
