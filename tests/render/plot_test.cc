#include "render/plot.h"

#include <gtest/gtest.h>

namespace qocsim::render {
namespace {

TEST(NiceTicks, CoversTheRangeWithRoundSteps) {
  EXPECT_EQ(NiceTicks(0, 10), (std::vector<double>{0, 2, 4, 6, 8, 10}));
  EXPECT_EQ(NiceTicks(0, 1, 5), (std::vector<double>{0, 0.25, 0.5, 0.75, 1}));
  const auto t = NiceTicks(-3.3, 7.1);
  EXPECT_LE(t.front(), -3.3);
  EXPECT_GE(t.back(), 7.1);
}

TEST(RenderSvg, DrawsEverySeriesAndEscapesText) {
  Figure f;
  f.title = "a < b & c";
  Panel p{"t", "x", "y", true, {}};
  p.series.push_back({"first", {0, 1, 2}, {0.1, 1, 10}, {}, {}, "", false, true});
  p.series.push_back({"second", {0, 1}, {0.5, -1}, {0.4, 0.1}, {0.6, 0.2}, "", true, false});
  f.panels.push_back(p);
  const std::string svg = RenderSvg(f);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("a &lt; b &amp; c"), std::string::npos);
  EXPECT_NE(svg.find(">first<"), std::string::npos);
  EXPECT_NE(svg.find(">second<"), std::string::npos);
  EXPECT_EQ(std::count(svg.begin(), svg.end(), '\n') > 5, true);
  EXPECT_NE(svg.find("stroke-dasharray"), std::string::npos);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
}

}  // namespace
}  // namespace qocsim::render
