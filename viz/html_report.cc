#include "viz/html_report.h"

#include <fmt/format.h>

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
