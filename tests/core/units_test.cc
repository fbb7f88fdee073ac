#include "core/units.h"

#include <gtest/gtest.h>

namespace qocsim::core {
namespace {

TEST(ParseDuration, ReadsEveryUnit) {
  EXPECT_EQ(*ParseDuration("10ms"), 10'000'000);
  EXPECT_EQ(*ParseDuration("0.25ms"), 250'000);
  EXPECT_EQ(*ParseDuration("2s"), 2'000'000'000);
  EXPECT_EQ(*ParseDuration("500us"), 500'000);
  EXPECT_EQ(*ParseDuration("7ns"), 7);
  EXPECT_EQ(*ParseDuration(" 1.5 ms "), 1'500'000);
  EXPECT_EQ(*ParseDuration("0s"), 0);
}

TEST(ParseDuration, BareNumberSaysAUnitIsNeeded) {
  auto d = ParseDuration("10");
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().message.find("no unit"), std::string::npos) << d.error().message;
}

TEST(ParseDuration, RejectsUnknownUnitsNegativesAndFractionsOfNanoseconds) {
  EXPECT_FALSE(ParseDuration("10 parsecs").ok());
  EXPECT_FALSE(ParseDuration("10MS").ok());
  EXPECT_FALSE(ParseDuration("-1ms").ok());
  EXPECT_FALSE(ParseDuration("0.5ns").ok());
  EXPECT_FALSE(ParseDuration("ms").ok());
  EXPECT_FALSE(ParseDuration("").ok());
}

TEST(ParseFrequency, ReadsUnits) {
  EXPECT_DOUBLE_EQ(*ParseFrequency("50MHz"), 50e6);
  EXPECT_DOUBLE_EQ(*ParseFrequency("30kHz"), 30e3);
  EXPECT_FALSE(ParseFrequency("50").ok());
}

TEST(ParseDataSize, ReadsBitsAndBytes) {
  EXPECT_DOUBLE_EQ(*ParseDataSize("640B"), 5120.0);
  EXPECT_DOUBLE_EQ(*ParseDataSize("5120bit"), 5120.0);
  EXPECT_DOUBLE_EQ(*ParseDataSize("2KiB"), 16384.0);
  EXPECT_FALSE(ParseDataSize("640").ok());
}

TEST(FormatDuration, RoundTrips) {
  for (TimeNs t : {TimeNs{0}, TimeNs{10'000'000}, TimeNs{250'000}, TimeNs{2'000'000'000},
                   TimeNs{1'500'000}, TimeNs{123}, TimeNs{1'234'567}}) {
    EXPECT_EQ(*ParseDuration(FormatDuration(t)), t) << FormatDuration(t);
  }
  EXPECT_EQ(FormatDuration(10'000'000), "10ms");
  EXPECT_EQ(FormatDuration(250'000), "0.25ms");
  EXPECT_EQ(FormatDuration(34'500'000), "34.5ms");
  EXPECT_EQ(FormatDuration(0), "0s");
  EXPECT_EQ(FormatDuration(2'000'000'000), "2s");
  EXPECT_EQ(FormatDuration(123), "123ns");
  // Past 106 days t * 1000 would overflow (UBSan caught it on a 10^7 s horizon).
  EXPECT_EQ(FormatDuration(TimeNs{10'000'000} * kNsPerS), "10000000s");
  const TimeNs long_odd = TimeNs{10'000'000} * kNsPerS + kNsPerMs;
  EXPECT_EQ(FormatDuration(long_odd), "10000000.001s");
  EXPECT_EQ(*ParseDuration(FormatDuration(long_odd)), long_odd);
  EXPECT_EQ(FormatDuration(-1'500'000), "-1.5ms");
}

}  // namespace
}  // namespace qocsim::core
