#include "network/delay_law.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace qocsim::network {
namespace {

constexpr core::TimeNs kMs = core::kNsPerMs;

std::shared_ptr<const DelayLaw> Make(const DelayLawConfig& c) {
  auto law = MakeDelayLaw(c);
  EXPECT_TRUE(law.ok()) << (law.ok() ? "" : law.error().What());
  return *law;
}

// Empirical CDF at a few points within 4 standard errors of the law's own CDF.
void ExpectSamplesFollowCdf(const DelayLaw& law, std::initializer_list<double> at) {
  core::RandomStream rng(11, {});
  const int n = 100'000;
  std::vector<double> xs(n);
  for (double& x : xs) x = law.Sample(rng);
  for (double d : at) {
    const double f = law.Cdf(d);
    const double emp =
        static_cast<double>(std::count_if(xs.begin(), xs.end(), [d](double x) { return x <= d; })) /
        n;
    EXPECT_NEAR(emp, f, 4 * std::sqrt(f * (1 - f) / n) + 1e-12) << law.Describe() << " at " << d;
  }
}

TEST(GaussianLaw, TruncatedCdfMatchesHandValues) {
  DelayLawConfig c;  // mean 0.5 ms, sigma 1 ms, [0, 10 ms], truncate
  auto law = Make(c);
  EXPECT_EQ(law->Cdf(-1e-9), 0.0);
  EXPECT_EQ(law->Cdf(0.010), 1.0);
  // (Phi(0) - Phi(-0.5)) / (Phi(9.5) - Phi(-0.5)) = 0.191462 / 0.691462
  EXPECT_NEAR(law->Cdf(0.0005), 0.2768941, 1e-6);
  EXPECT_NEAR(law->Cdf(0.0), 0.0, 1e-15);
  ExpectSamplesFollowCdf(*law, {0.0002, 0.0005, 0.001, 0.002, 0.003});
}

TEST(GaussianLaw, ClipPilesMassAtTheBounds) {
  DelayLawConfig c;
  c.bound = BoundMode::kClip;
  auto law = Make(c);
  EXPECT_NEAR(law->Cdf(0.0), 0.3085375, 1e-6);  // docs/model.md §4: 30.9% at 0
  EXPECT_NEAR(law->Cdf(0.0005), 0.5, 1e-12);
  ExpectSamplesFollowCdf(*law, {0.0, 0.0005, 0.001, 0.002});
}

TEST(GaussianLaw, NarrowCaseD1) {
  DelayLawConfig c;
  c.sigma_ns = 250 * core::kNsPerUs;
  auto law = Make(c);
  // Phi(2) - Phi(-2) over 1 - Phi(-2): mass within 1 ms
  EXPECT_NEAR(law->Cdf(0.001), (0.9772499 - 0.0227501) / (1 - 0.0227501), 1e-6);
}

TEST(ExponentialLaw, ClosedForm) {
  DelayLawConfig c;
  c.kind = DelayLawKind::kExponential;
  c.shift_ns = 1 * kMs;
  c.mean_ns = 2 * kMs;
  auto law = Make(c);
  EXPECT_EQ(law->Cdf(0.0005), 0.0);
  EXPECT_NEAR(law->Cdf(0.003), 1 - std::exp(-1.0), 1e-12);
  ExpectSamplesFollowCdf(*law, {0.0015, 0.003, 0.006});
}

TEST(ShiftedGammaLaw, ShapeOneIsExponential) {
  DelayLawConfig c;
  c.kind = DelayLawKind::kShiftedGamma;
  c.shape = 1.0;
  c.scale_ns = 2 * kMs;
  c.shift_ns = 1 * kMs;
  auto law = Make(c);
  EXPECT_NEAR(law->Cdf(0.003), 1 - std::exp(-1.0), 1e-12);
  c.shape = 3.0;
  ExpectSamplesFollowCdf(*Make(c), {0.003, 0.006, 0.01});
}

TEST(ConstantLaw, StepAtTheValue) {
  DelayLawConfig c;
  c.kind = DelayLawKind::kConstant;
  c.mean_ns = 2 * kMs;
  auto law = Make(c);
  EXPECT_EQ(law->Cdf(0.0019999), 0.0);
  EXPECT_EQ(law->Cdf(0.002), 1.0);
}

class EmpiricalLawTest : public ::testing::Test {
 protected:
  std::string Write(const std::string& text) {
    // One file per test: CTest runs the tests in parallel processes.
    const auto path = std::filesystem::temp_directory_path() /
                      (std::string("qocsim_hist_") +
                       ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".csv");
    std::ofstream(path) << text;
    return path.string();
  }
};

TEST_F(EmpiricalLawTest, PiecewiseUniformCdf) {
  DelayLawConfig c;
  c.kind = DelayLawKind::kEmpirical;
  c.histogram_csv = Write("# measured\nlower_ms,upper_ms,weight\n0,1,1\n1,3,3\n");
  auto law = Make(c);
  EXPECT_NEAR(law->Cdf(0.0005), 0.125, 1e-12);
  EXPECT_NEAR(law->Cdf(0.001), 0.25, 1e-12);
  EXPECT_NEAR(law->Cdf(0.002), 0.625, 1e-12);
  EXPECT_EQ(law->Cdf(0.003), 1.0);
  ExpectSamplesFollowCdf(*law, {0.0005, 0.0015, 0.0025});
}

TEST_F(EmpiricalLawTest, BadRowsNameFileAndLine) {
  DelayLawConfig c;
  c.kind = DelayLawKind::kEmpirical;
  c.histogram_csv = Write("lower_ms,upper_ms,weight\n0,1,1\n2,1,1\n");
  auto law = MakeDelayLaw(c);
  ASSERT_FALSE(law.ok());
  EXPECT_NE(law.error().where.find(":3"), std::string::npos) << law.error().What();
  c.histogram_csv = Write("a,b\n");
  EXPECT_FALSE(MakeDelayLaw(c).ok());
  c.histogram_csv = "/nonexistent/hist.csv";
  EXPECT_FALSE(MakeDelayLaw(c).ok());
}

TEST(MakeDelayLaw, BadParametersNameTheField) {
  DelayLawConfig c;
  c.sigma_ns = 0;
  auto law = MakeDelayLaw(c);
  ASSERT_FALSE(law.ok());
  EXPECT_EQ(law.error().where, "sigma");
  c = {};
  c.hi_ns = 0;
  EXPECT_EQ(MakeDelayLaw(c).error().where, "hi");
  c = {};
  c.kind = DelayLawKind::kShiftedGamma;
  c.shape = -1;
  EXPECT_EQ(MakeDelayLaw(c).error().where, "shape");
}

}  // namespace
}  // namespace qocsim::network
