#include "core/resources.h"

#include <gtest/gtest.h>
#include <sys/mman.h>

#include <cmath>
#include <cstring>

namespace qocsim::core {
namespace {

const ResourceLimits kLimits{1e9, 3600};

TEST(Resources, WorkWithinTheLimitsPasses) {
  EXPECT_TRUE(CheckResources({1e8, 60, "small", "--runs"}, false, AtFlag("--runs"), kLimits).ok());
  EXPECT_TRUE(
      CheckResources({1e9, 3600, "at the limit", "--runs"}, false, AtFlag("x"), kLimits).ok());
}

TEST(Resources, TooMuchMemoryOrTimeIsRefusedNamingTheFieldAndForce) {
  const Status memory =
      CheckResources({2e9, 1, "2 GB of curves", "--runs"}, false, AtFlag("--runs"), kLimits);
  ASSERT_FALSE(memory.ok());
  EXPECT_EQ(memory.error().code, ErrorCode::kBadInput);
  EXPECT_EQ(memory.error().where, "--runs");
  for (const char* part : {"2 GB of curves", "1.9 GiB", "953.7 MiB", "--force", "reduce --runs"}) {
    EXPECT_NE(memory.error().message.find(part), std::string::npos) << memory.error().message;
  }
  const Status time = CheckResources({1, 7200, "long", "simulation.horizon"}, false,
                                     AtFile("scene.yaml:4"), kLimits);
  ASSERT_FALSE(time.ok());
  EXPECT_EQ(time.error().where, "scene.yaml:4");
  EXPECT_NE(time.error().message.find("2 h"), std::string::npos) << time.error().message;
  EXPECT_NE(time.error().message.find("simulation.horizon"), std::string::npos);
  // --force raises the limits.
  EXPECT_TRUE(CheckResources({2e9, 7200, "both", "--runs"}, true, AtFlag("--runs"), kLimits).ok());
}

TEST(Resources, AnOverflowingEstimateIsRefused) {
  EXPECT_FALSE(CheckResources({std::nan(""), 1, "nan", "f"}, false, AtFlag("f"), kLimits).ok());
  EXPECT_FALSE(CheckResources({1, INFINITY, "inf", "f"}, false, AtFlag("f"), kLimits).ok());
}

TEST(Resources, CombinedWorkAddsUpAndKeepsTheLongerField) {
  const WorkEstimate c =
      Combine({10, 5, "loop", "simulation.horizon"}, {20, 50, "frames", "--fps"});
  EXPECT_EQ(c.bytes, 30);
  EXPECT_EQ(c.seconds, 55);
  EXPECT_EQ(c.what, "loop and frames");
  EXPECT_EQ(c.field, "--fps");
}

TEST(Resources, TheDefaultLimitIsThreeQuartersOfTheMemory) {
  const ResourceLimits l = DefaultLimits();
  EXPECT_GT(l.bytes, 0.5 * (1ull << 30));
  EXPECT_EQ(l.seconds, 12 * 3600.0);
}

// The peak follows a 256 MiB block mapped, touched and unmapped (mmap: no allocator holds it
// back), and a reset drops it to what is resident now.
TEST(Resources, ThePeakResidentSetCanBeResetBetweenPiecesOfWork) {
  constexpr std::size_t kBlock = 256u << 20;
  const double before = PeakResidentBytes();
  void* block = mmap(nullptr, kBlock, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  ASSERT_NE(block, MAP_FAILED);
  std::memset(block, 1, kBlock);
  const double with_block = PeakResidentBytes();
  EXPECT_GE(with_block, before + 0.9 * kBlock);
  munmap(block, kBlock);
  EXPECT_GE(PeakResidentBytes(), before + 0.9 * kBlock);  // a peak does not fall by itself
  if (!ResetPeakResident()) GTEST_SKIP() << "the kernel does not allow resetting the peak";
  EXPECT_LT(PeakResidentBytes(), with_block - 0.9 * kBlock);
}

}  // namespace
}  // namespace qocsim::core
