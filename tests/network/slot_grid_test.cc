#include "network/slot_grid.h"

#include <gtest/gtest.h>

namespace qocsim::network {
namespace {

SlotGrid Make(const std::string& pattern) {
  auto g = SlotGrid::Make({1, 10 * core::kNsPerMs, pattern});
  EXPECT_TRUE(g.ok()) << (g.ok() ? "" : g.error().What());
  return *g;
}

TEST(SlotGrid, PatternsRepeatFromThePeriodStart) {
  const SlotGrid g = Make("UUUDD");
  EXPECT_EQ(g.slot_ns(), 500'000);
  EXPECT_EQ(g.slots_per_period(), 20);
  EXPECT_EQ(g.ul_slots(), (std::vector<int>{0, 1, 2, 5, 6, 7, 10, 11, 12, 15, 16, 17}));
  EXPECT_EQ(g.dl_slots(), (std::vector<int>{3, 4, 8, 9, 13, 14, 18, 19}));
  EXPECT_EQ(Make("UDUUD").ul_slots(), (std::vector<int>{0, 2, 3, 5, 7, 8, 10, 12, 13, 15, 17, 18}));
  EXPECT_EQ(Make("UUDUD").dl_slots(), (std::vector<int>{2, 4, 7, 9, 12, 14, 17, 19}));
  EXPECT_EQ(g.SlotStart(3), 1'500'000);
  EXPECT_EQ(g.SlotEnd(3), 2'000'000);
}

TEST(SlotGrid, SlotLengthFollowsNumerology) {
  EXPECT_EQ(SlotLengthNs(0), 1'000'000);
  EXPECT_EQ(SlotLengthNs(2), 250'000);
  EXPECT_EQ(SlotLengthNs(4), 62'500);
}

TEST(SlotGrid, BadInputNamesTheField) {
  auto bad = SlotGrid::Make({1, 10 * core::kNsPerMs, "UUXDD"});
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().where, "pattern");
  EXPECT_NE(bad.error().message.find("'X'"), std::string::npos);
  EXPECT_EQ(SlotGrid::Make({1, 10 * core::kNsPerMs, ""}).error().where, "pattern");
  EXPECT_EQ(SlotGrid::Make({1, 10 * core::kNsPerMs, "UUUU"}).error().where, "pattern");
  EXPECT_EQ(SlotGrid::Make({5, 10 * core::kNsPerMs, "UD"}).error().where, "mu");
  EXPECT_EQ(SlotGrid::Make({1, 10'250'000, "UD"}).error().where, "period");
}

}  // namespace
}  // namespace qocsim::network

namespace qocsim::network {
namespace {

TEST(SlotGrid, SpecialSlotsCarryNoRobotTraffic) {
  SlotGridConfig c;
  c.pattern = "DDDSU";
  auto g = SlotGrid::Make(c);
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(g->special_slots(), (std::vector<int>{3, 8, 13, 18}));
  EXPECT_EQ(g->ul_slots(), (std::vector<int>{4, 9, 14, 19}));
  EXPECT_EQ(g->dl_slots().size(), 12u);
  EXPECT_EQ(g->type(3), SlotType::kSpecial);
  EXPECT_EQ(g->SlotStartTime(2, 3), 2 * 10'000'000 + 3 * 500'000);
  c.special = {10, 2, 3};
  EXPECT_EQ(SlotGrid::Make(c).error().where, "special");
}

}  // namespace
}  // namespace qocsim::network
