// report.html's "What happened" (viz/run_findings.h): what a run's row says, most serious first,
// with the numbers; and the section drawn at the top of the page.
#include <gtest/gtest.h>

#include "viz/html_report.h"
#include "viz/run_findings.h"

namespace qocsim::viz {
namespace {

// A good run of three robots: its row, every number within its limits.
struct Fixture {
  sim::ClosedLoopResult result;
  sim::FleetRow row{nullptr, {}, 0.5, 0.4, -1.0};
  Fixture() {
    row.result = &result;
    row.summary.sent = 1000, row.summary.ul_lost = 5, row.summary.late = 3;
    row.summary.dl_lost = 2, row.summary.included = 3, row.summary.settled = 3;
    row.summary.peak_body_speed = 1.5, row.summary.drive_peak_accel = 1.01;  // within 2%
  }
};

TEST(RunFindings, AGoodRunSaysItsNumbersOnly) {
  const Fixture run;
  const auto f = RunFindings(run.row, agv::AgvParams{});
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].level, Finding::Level::kOk);
  EXPECT_EQ(f[0].text,
            "fleet AUC 0.5 s, Q_net 0.8000 (perfect network 0.4 s); 10 of 1000 packets lost");
}

TEST(RunFindings, FaultsComeFirstThenWarningsWithTheirNumbers) {
  Fixture run;
  run.result.diverged = true;
  run.result.diverged_reason = "positions beyond 1e6 initial spreads";
  run.result.physical_fault = "robot 2 left the floor at t = 1.000 s";
  sim::FleetSummary& s = run.row.summary;
  s.contact_episodes = 4, s.contact_pairs = 2, s.max_closing_speed = 0.7;
  s.peak_contact_force = 900;
  s.peak_body_speed = 1.8;     // v_max 1.5
  s.peak_lateral_accel = 1.1;  // the shaper's limit: a_max 1 (robots.lateral_accel unset)
  s.settled = 1;
  run.row.growth_rate = 0.3;  // above kUnstableGrowthPerS
  const auto f = RunFindings(run.row, agv::AgvParams{});
  ASSERT_EQ(f.size(), 8u);
  EXPECT_EQ(f[0].level, Finding::Level::kFail);
  EXPECT_EQ(f[0].text, "the run diverged: positions beyond 1e6 initial spreads");
  EXPECT_EQ(f[1].text, "physical fault: robot 2 left the floor at t = 1.000 s");
  EXPECT_EQ(f[2].level, Finding::Level::kWarn);
  EXPECT_EQ(f[2].text,
            "4 contact episodes between 2 pairs, closing up to 0.7 m/s, peak force 900 N "
            "(contacts.csv)");
  EXPECT_EQ(f[3].text, "body speed 1.8 m/s exceeds its limit 1.5 m/s");
  EXPECT_EQ(f[4].text, "lateral acceleration 1.1 m/s^2 exceeds its limit 1 m/s^2");
  EXPECT_EQ(f[5].text, "the disagreement grows at 0.3 /s at the end");
  EXPECT_EQ(f[6].text,
            "2 of 3 robots did not settle to 1% of their initial disagreement by the "
            "horizon");
  EXPECT_EQ(f[7].level, Finding::Level::kOk);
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
