#include "core/result.h"

#include <gtest/gtest.h>

namespace qocsim::core {
namespace {

TEST(ErrorLocation, IsTheKindItWasGivenNeverGuessedFromItsCharacters) {
  // A file name without a slash or colon used to pass for a field key.
  EXPECT_FALSE(BadInput("bad row", AtFile("h.csv")).AtField());
  EXPECT_FALSE(BadInput("failed", AtStage("sbatch")).AtField());
  EXPECT_FALSE(BadInput("must be > 0", AtFlag("--runs")).AtField());
  const Error key = BadInput("must be in [0, 1]", AtKey("network.q_ul"));
  EXPECT_TRUE(key.AtField());
  EXPECT_EQ(key.kind, WhereKind::kField);
  EXPECT_EQ(key.What(), "network.q_ul: must be in [0, 1]");
}

TEST(ErrorLocation, AnEmptyLocationIsNone) {
  EXPECT_EQ(BadInput("no curve asked for").kind, WhereKind::kNone);
  EXPECT_EQ(BadInput("x", AtKey("")).kind, WhereKind::kNone);
  EXPECT_FALSE(BadInput("x", AtKey("")).AtField());
  EXPECT_EQ(BadInput("x", AtKey("")).What(), "x");
}

TEST(ErrorLocation, MovesToAnotherPlaceWithItsKind) {
  Error e = RuntimeFailure("cannot read", AtKey("histogram"));
  e.MoveTo(AtFile("scene.yaml:4"));
  EXPECT_EQ(e.kind, WhereKind::kFile);
  EXPECT_EQ(e.code, ErrorCode::kRuntime);
  EXPECT_EQ(e.What(), "scene.yaml:4: cannot read");
}

}  // namespace
}  // namespace qocsim::core
