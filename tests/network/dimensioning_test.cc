#include "network/dimensioning.h"

#include <gtest/gtest.h>

namespace qocsim::network {
namespace {

DimensioningConfig Paper(DimensioningMethod method = DimensioningMethod::kRate) {
  DimensioningConfig c;  // 80 robots, 50 MHz, mu 1, 10 ms, UUUDD, MCS 7 table 1, 640 B
  c.method = method;
  return c;
}

TEST(Dimensioning, RateMethodMatchesThePapersTable) {
  const auto r = Dimension(Paper());
  ASSERT_TRUE(r.ok()) << r.error().What();
  // 512 kbit/s over 2 * 526/1024 * 12 * 28000 * (1 - OH) bit/s per PRB.
  EXPECT_NEAR(r->ul.prb_exact, 1.612, 5e-4);
  EXPECT_NEAR(r->dl.prb_exact, 1.725, 5e-4);
  EXPECT_EQ(r->ul.prb_per_robot, 2);
  EXPECT_EQ(r->dl.prb_per_robot, 2);
  EXPECT_EQ(r->prb_capacity, 133);
  EXPECT_EQ(r->ul.robots_per_slot, 66);
  EXPECT_EQ(r->ul.slots_needed, 2);  // 160 PRBs over 133-PRB slots
  EXPECT_EQ(r->ul.slots_available, 12);
  EXPECT_EQ(r->dl.slots_available, 8);
  EXPECT_EQ(r->max_robots, 133 * 8 / 2);
  EXPECT_TRUE(r->feasible);
  EXPECT_TRUE(r->suggestions.empty());
}

TEST(Dimensioning, TbsMethodSaysEightyRobotsDoNotFitAndWhatWould) {
  const auto r = Dimension(Paper(DimensioningMethod::kTbs));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->ul.prb_per_robot, 32);
  EXPECT_EQ(r->ul.tbs_bits, 5120);
  EXPECT_EQ(r->dl.prb_per_robot, 38);
  EXPECT_EQ(r->ul.robots_per_slot, 4);
  EXPECT_EQ(r->dl.robots_per_slot, 3);
  EXPECT_EQ(r->ul.slots_needed, 20);
  EXPECT_EQ(r->dl.slots_needed, 27);
  EXPECT_EQ(r->max_robots, 24);  // 8 DL slots x 3 robots
  EXPECT_FALSE(r->feasible);
  auto find = [&](const std::string& field) -> const Suggestion* {
    for (const auto& s : r->suggestions) {
      if (s.field == field) return &s;
    }
    return nullptr;
  };
  ASSERT_NE(find("robots"), nullptr);
  EXPECT_EQ(find("robots")->value, "<= 24");
  ASSERT_NE(find("mcs"), nullptr);
  ASSERT_NE(find("period"), nullptr);
  // Every suggestion, applied alone, fits.
  const auto mcs = std::stoi(find("mcs")->value);
  DimensioningConfig v = Paper(DimensioningMethod::kTbs);
  v.link.mcs = mcs;
  EXPECT_TRUE(Dimension(v)->feasible);
  v.link.mcs = mcs - 1;
  EXPECT_FALSE(Dimension(v)->feasible);  // and it is the smallest such change
  v = Paper(DimensioningMethod::kTbs);
  v.grid.period_ns = *core::ParseDuration(find("period")->value);
  EXPECT_TRUE(Dimension(v)->feasible);
  v.grid.period_ns -= SlotLengthNs(1);
  EXPECT_FALSE(Dimension(v)->feasible);
}

TEST(Dimensioning, SplittingPacketsOverSlotsNeedsFewerPrbsPerSlot) {
  DimensioningConfig c = Paper(DimensioningMethod::kTbs);
  c.link.split_slots = 2;
  const auto r = Dimension(c);
  ASSERT_TRUE(r.ok());
  EXPECT_LT(r->ul.prb_per_robot, 32);
  EXPECT_GE(r->ul.tbs_bits, 2560);
}

TEST(Dimensioning, HeadersAddToThePayload) {
  DimensioningConfig c = Paper(DimensioningMethod::kTbs);
  c.link.header_bits = 8 * 48;  // e.g. IPv4 + UDP + GTP-U
  EXPECT_GT(Dimension(c)->ul.prb_per_robot, 32);
}

TEST(Dimensioning, BadInputNamesTheField) {
  DimensioningConfig c = Paper();
  c.robots = 0;
  EXPECT_EQ(Dimension(c).error().where, "robots");
  c = Paper();
  c.bandwidth_hz = 0;
  EXPECT_EQ(Dimension(c).error().where, "bandwidth");
  c = Paper();
  c.link.mcs = 40;
  EXPECT_EQ(Dimension(c).error().where, "mcs");
  c = Paper();
  c.grid.pattern = "UUXDD";
  EXPECT_EQ(Dimension(c).error().where, "pattern");
}

}  // namespace
}  // namespace qocsim::network

namespace qocsim::network {
namespace {

TEST(DimensionFleet, HeterogeneousSinrGivesDifferentMcsPrbsAndLoss) {
  DimensioningConfig c;
  c.method = DimensioningMethod::kTbs;
  // A robot near the cell centre (12 dB) and one at the edge (4.5 dB).
  const auto fleet = DimensionFleet(c, {12.0, 4.5});
  ASSERT_TRUE(fleet.ok()) << fleet.error().What();
  const RobotLink& near = fleet->robots[0];
  const RobotLink& edge = fleet->robots[1];
  EXPECT_EQ(near.mcs, 15);
  EXPECT_EQ(edge.mcs, 7);
  EXPECT_LT(near.prb_ul, edge.prb_ul);
  EXPECT_EQ(edge.prb_ul, 32);
  EXPECT_GT(near.q_ul, 0.9);
  EXPECT_LT(edge.q_ul, near.q_ul);
  EXPECT_GE(edge.q_ul, 0.9);  // target block error 10%
  EXPECT_TRUE(fleet->feasible);
}

TEST(DimensionFleet, EqualRobotsPackLikeTheHomogeneousAnswer) {
  DimensioningConfig c;
  c.method = DimensioningMethod::kTbs;
  const std::vector<double> sinr(24, 4.5);  // MCS 7: 24 robots is the largest fleet that fits
  const auto fleet = DimensionFleet(c, sinr);
  ASSERT_TRUE(fleet.ok());
  EXPECT_EQ(fleet->dl_slots_needed, 8);
  EXPECT_TRUE(fleet->feasible);
  const auto more = DimensionFleet(c, std::vector<double>(25, 4.5));
  EXPECT_FALSE(more->feasible);
  EXPECT_EQ(DimensionFleet(c, {4.5, -9.0}).error().where, "robots[1].sinr_db");
}

}  // namespace
}  // namespace qocsim::network
