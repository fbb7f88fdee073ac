// report.html's "What happened" (viz/html_report.h): what a run's metrics say, most serious
// first, with the numbers; and the section drawn at the top of the page.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "viz/html_report.h"

namespace qocsim::viz {
namespace {

nlohmann::ordered_json Metrics() {
  return nlohmann::ordered_json::parse(R"({
    "fleet": {"fleet_auc": 0.5, "q_net": 0.8, "fleet_auc_perfect_network": 0.4,
              "packets_sent": 1000, "uplink_lost": 5, "late": 3, "downlink_lost": 2,
              "contact_episodes": 0, "settled_robots": 3, "unstable_growth": 0,
              "body_peak_speed_mps": 1.5, "v_max_mps": 1.5, "drive_peak_accel_mps2": 1.01,
              "a_max_mps2": 1.0, "diverged": false, "physical_fault": null},
    "robots": [{}, {}, {}]})");
}

TEST(RunFindings, AGoodRunSaysItsNumbersOnly) {
  const auto f = RunFindings(Metrics());
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].level, Finding::Level::kOk);
  EXPECT_EQ(f[0].text,
            "fleet AUC 0.5 s, Q_net 0.8000 (perfect network 0.4 s); 10 of 1000 packets lost");
}

TEST(RunFindings, FaultsComeFirstThenWarningsWithTheirNumbers) {
  auto m = Metrics();
  auto& fleet = m["fleet"];
  fleet["diverged"] = true;
  fleet["diverged_reason"] = "positions beyond 1e6 initial spreads";
  fleet["physical_fault"] = "robot 2 left the floor at t = 1.000 s";
  fleet["contact_episodes"] = 4, fleet["contact_pairs"] = 2;
  fleet["max_closing_speed_mps"] = 0.7, fleet["peak_contact_force_n"] = 900;
  fleet["body_peak_speed_mps"] = 1.8;  // beyond 1.02 v_max
  fleet["settled_robots"] = 1;
  const auto f = RunFindings(m);
  ASSERT_EQ(f.size(), 6u);
  EXPECT_EQ(f[0].level, Finding::Level::kFail);
  EXPECT_NE(f[0].text.find("diverged: positions beyond"), std::string::npos);
  EXPECT_EQ(f[1].level, Finding::Level::kFail);
  EXPECT_NE(f[1].text.find("robot 2 left the floor"), std::string::npos);
  EXPECT_EQ(f[2].text,
            "4 contact episodes between 2 pairs, closing up to 0.7 m/s, peak force 900 N "
            "(contacts.csv)");
  EXPECT_EQ(f[3].text,
            "body speed 1.8 m/s exceeds its limit 1.5 m/s (body_peak_speed_mps against "
            "v_max_mps)");
  EXPECT_EQ(f[4].text,
            "2 of 3 robots did not settle to 1% of their initial disagreement by the horizon");
  EXPECT_EQ(f[5].level, Finding::Level::kOk);
}

TEST(RunFindings, TheReportDrawsThemFirstFlaggedInColour) {
  HtmlReport r;
  r.title = "t";
  r.findings = {{Finding::Level::kFail, "a <b>"}, {Finding::Level::kOk, "c"}};
  const std::string html = RenderHtmlReport(r);
  const auto at = html.find("id=\"findings\"");
  ASSERT_NE(at, std::string::npos);
  EXPECT_NE(html.find("<li class=\"fail\">fail: a &lt;b&gt;</li>"), std::string::npos);
  EXPECT_LT(at, html.find("<li class=\"ok\">ok: c</li>"));
}

}  // namespace
}  // namespace qocsim::viz
