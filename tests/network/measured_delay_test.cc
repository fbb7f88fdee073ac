// The readers of measured delays (docs/model.md §4b) against hand-made files with known moments
// and quantiles, and the shipped DETERMINISTIC6G data.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include "network/delay_law.h"

namespace qocsim::network {
namespace {

namespace fs = std::filesystem;

const std::string kData = std::string(QOCSIM_SOURCE_DIR) + "/assets/data/deterministic6g/";

std::string Write(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / "qocsim_measured_delay_test";
  fs::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

DelayHistogram Read(const std::string& path, HistogramFormat f, TimeUnit u) {
  auto h = ReadDelayHistogram(path, f, u);
  EXPECT_TRUE(h.ok()) << (h.ok() ? "" : h.error().What());
  return h.ok() ? *h : DelayHistogram{};
}

std::string ErrorOf(const std::string& path, HistogramFormat f, TimeUnit u) {
  auto h = ReadDelayHistogram(path, f, u);
  return h.ok() ? "" : h.error().What();
}

// Bins [1, 2) ms weight 1 and [2, 4) ms weight 3: mean (1.5 + 3 * 3) / 4 = 2.625 ms; the CDF is
// 0.25 at 2 ms, so the median is 2 + 2 (0.25 / 0.75) ms.
constexpr double kMean = 2.625e-3, kMedian = 2.0e-3 + 2.0e-3 / 3.0;

TEST(MeasuredDelay, EveryFormatReadsTheSameHistogram) {
  const auto bins = Read(Write("a.csv", "lower_ms,upper_ms,weight\n1,2,1\n2,4,3\n"),
                         HistogramFormat::kAuto, TimeUnit::kUnset);
  const auto two =
      Read(Write("b.csv", "1.0\t0.25\n2.0\t0.75\n4.0\t0\n"), HistogramFormat::kAuto, TimeUnit::kMs);
  const auto xml = Read(Write("c.xml",
                              "<histogram>\n  <bin low=\"1ms\">10</bin>\n  <bin low=\"2000us\">30"
                              "</bin>\n  <bin low=\"0.004s\">0</bin>\n</histogram>\n"),
                        HistogramFormat::kAuto, TimeUnit::kUnset);
  const auto counts = Read(Write("d.csv",
                                 "number of samples in the range,,latency range lower bound,"
                                 "latency range upper bound,\n1,0.25,1000,2000,1.0\n"
                                 "3,0.75,2000,4000,2.0\n"),
                           HistogramFormat::kAuto, TimeUnit::kUs);
  for (const DelayHistogram* h : {&bins, &two, &xml, &counts}) {
    ASSERT_EQ(h->lower.size(), 2u);
    EXPECT_NEAR(h->Mean(), kMean, 1e-15);
    EXPECT_NEAR(h->Quantile(0.5), kMedian, 1e-15);
    EXPECT_NEAR(h->Quantile(0.25), 2e-3, 1e-15);
  }
}

TEST(MeasuredDelay, SamplesAreAtomsWithTheirOwnMeanAndQuantiles) {
  const auto h =
      Read(Write("s.txt", "delay_us\n300\n100\n200\n400\n"), HistogramFormat::kAuto, TimeUnit::kUs);
  EXPECT_NEAR(h.Mean(), 250e-6, 1e-18);
  EXPECT_DOUBLE_EQ(h.Quantile(0.1), 100e-6);
  EXPECT_DOUBLE_EQ(h.Quantile(0.6), 300e-6);
  DelayLawConfig c;
  c.kind = DelayLawKind::kEmpirical;
  c.histogram_csv = Write("s2.txt", "0.001\n0.003\n");
  c.unit = TimeUnit::kS;
  auto law = MakeDelayLaw(c);
  ASSERT_TRUE(law.ok());
  EXPECT_DOUBLE_EQ((*law)->Cdf(0.002), 0.5);  // exact for deadlines: a step at each sample
  EXPECT_DOUBLE_EQ((*law)->Cdf(0.003), 1.0);
}

// The figures are the bins' lower bounds taken as atoms (UL mean 6.47, p50 6.38, p99
// 9.88 ms; DL 5.62, 5.26, 10.76 ms). Piecewise uniform within the bins, the mean is half a bin
// higher (UL bins 0.103 ms, DL 0.141 ms) and each quantile lies in the bin of that lower bound.
TEST(MeasuredDelay, TheShippedFiveGDataHasItsPublishedMomentsAndQuantiles) {
  struct Case {
    const char* file;
    double atom_mean_ms, bin_ms, p50_bin_ms, p99_bin_ms;
  };
  for (const Case& c :
       {Case{"5G-midband-Uplink_PD-Wireless-5G-2a.csv", 6.46985, 0.103, 6.378, 9.880},
        Case{"5G-midband-Downlink_PD-Wireless-5G-2a.csv", 5.62464, 0.141, 5.256, 10.755}}) {
    SCOPED_TRACE(c.file);
    const auto h =
        Read(kData + "PD-Wireless-5G-2a/raw/" + c.file, HistogramFormat::kTwoColumn, TimeUnit::kMs);
    EXPECT_EQ(h.lower.size(), 100u);
    EXPECT_NEAR(h.Mean() * 1e3, c.atom_mean_ms + c.bin_ms / 2, 1e-4);
    for (auto [q, bin] : {std::pair{0.5, c.p50_bin_ms}, std::pair{0.99, c.p99_bin_ms}}) {
      const double at = h.Quantile(q) * 1e3;
      EXPECT_GE(at, bin - 1e-9);
      EXPECT_LT(at, bin + c.bin_ms + 1e-9);
    }
  }
  // The FIFO response times: 59147 samples in 49 bins from 826.9 us, mean 1675.9 us.
  const auto fifo = Read(kData +
                             "ProcessingDelayDistribution2/raw/"
                             "cloud_application_latency_histogram_fifo.csv",
                         HistogramFormat::kAuto, TimeUnit::kUs);
  EXPECT_EQ(fifo.lower.size(), 49u);
  EXPECT_NEAR(fifo.lower.front(), 826.884e-6, 1e-12);
  EXPECT_NEAR(fifo.Mean() * 1e6, 1675.90, 0.01);
  // SCHED_DEADLINE: its last row is a bin of zero width, [2479.79, 2479.79) us with 8 samples,
  // read as an atom at the largest sample: the top quantiles land on it.
  const auto deadline = Read(kData +
                                 "ProcessingDelayDistribution2/raw/"
                                 "cloud_application_latency_histogram_deadline.csv",
                             HistogramFormat::kAuto, TimeUnit::kUs);
  ASSERT_EQ(deadline.lower.size(), 49u);
  EXPECT_EQ(deadline.lower.back(), deadline.upper.back());
  EXPECT_NEAR(deadline.lower.back(), 2479.79387755102e-6, 1e-15);
  EXPECT_EQ(deadline.weight.back(), 8.0);
  EXPECT_EQ(deadline.Quantile(0.999999), deadline.lower.back());
}

// Draws follow the histogram: a Kolmogorov-Smirnov distance over 200000 draws (seed 5) below
// 1.63 / sqrt(n), the 1% critical value.
TEST(MeasuredDelay, DrawsFollowTheHistogramByKolmogorovSmirnov) {
  DelayLawConfig c;
  c.kind = DelayLawKind::kEmpirical;
  c.histogram_csv = kData + "PD-Wireless-5G-2a/raw/5G-midband-Uplink_PD-Wireless-5G-2a.csv";
  c.format = HistogramFormat::kTwoColumn;
  c.unit = TimeUnit::kMs;
  auto law = MakeDelayLaw(c);
  ASSERT_TRUE(law.ok());
  core::RandomStream rng(5, {});
  const int n = 200'000;
  std::vector<double> x(n);
  for (double& v : x) v = (*law)->Sample(rng);
  std::sort(x.begin(), x.end());
  double d = 0.0;
  for (int k = 0; k < n; ++k) {
    const double f = (*law)->Cdf(x[k]);
    d = std::max({d, std::abs(f - static_cast<double>(k) / n),
                  std::abs(f - static_cast<double>(k + 1) / n)});
  }
  EXPECT_LT(d, 1.63 / std::sqrt(n));
  EXPECT_GT(d, 0.0);
}

TEST(MeasuredDelay, MalformedFilesNameTheLineAndTheProblem) {
  using F = HistogramFormat;
  using U = TimeUnit;
  struct Case {
    const char* text;
    F format;
    U unit;
    const char* expect;
  };
  const Case cases[] = {
      {"1 0.5\n3 0.5\n2 0\n", F::kTwoColumn, U::kMs, ":2: bin"},  // unsorted: [3, 2) is empty
      {"lower_ms,upper_ms,weight\n1,3,1\n2,4,1\n", F::kAuto, U::kUnset, ":3: bin"},  // overlap
      {"1 -0.5\n2 0\n", F::kTwoColumn, U::kMs, ":1: weight"},
      {"-1 0.5\n2 0\n", F::kTwoColumn, U::kMs, ":1: bin"},
      {"1 nan\n2 0\n", F::kTwoColumn, U::kMs, ":1: expected two finite numbers"},
      {"1 0\n2 0\n", F::kTwoColumn, U::kMs, "no bins with positive weight"},
      {"1 0.5 7\n2 0\n", F::kTwoColumn, U::kMs, ":1: expected two"},
      {"1 0.5\n2 0.5\n", F::kTwoColumn, U::kMs, ":2: the last row only closes"},
      {"1 0.5\n2 0\n", F::kTwoColumn, U::kUnset, "does not say its unit"},
      {"0.001\n-0.002\n", F::kSamples, U::kS, ":2: delay"},
      {"<histogram><bin low=\"1\">3</bin><bin low=\"2ms\">0</bin></histogram>", F::kOmnetXml,
       U::kUnset, "has no unit"},
      {"<histogram><bin low=\"1ms\">3</bin><bin low=\"2parsecs\">0</bin></histogram>", F::kOmnetXml,
       U::kUnset, "unknown time unit"},
      {"<histogram><bin low=\"1ms\">3</bin>", F::kOmnetXml, U::kUnset, "not closed"},
      {"h,,l,u,\n5,0,1000\n", F::kCountsCsv, U::kUs, ":2: expected at least four columns"},
      {"lower_ms,upper_ms,weight\n1,2,1\n", F::kAuto, U::kUs, "is in ms"},
      {"hello\n", F::kAuto, U::kUnset, "cannot tell the format"},
  };
  int k = 0;
  for (const Case& c : cases) {
    const std::string path = Write("bad" + std::to_string(k++), c.text);
    const std::string e = ErrorOf(path, c.format, c.unit);
    EXPECT_NE(e.find(c.expect), std::string::npos) << c.text << " -> " << e;
  }
}

TEST(MeasuredDelay, AFifoADirectoryAndAnOversizedFileAreRefused) {
  const fs::path dir = fs::temp_directory_path() / "qocsim_measured_delay_test";
  fs::create_directories(dir);
  const std::string fifo = (dir / "fifo").string();
  fs::remove(fifo);
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_NE(ErrorOf(fifo, HistogramFormat::kSamples, TimeUnit::kMs).find("regular file"),
            std::string::npos);
  EXPECT_NE(ErrorOf(dir.string(), HistogramFormat::kSamples, TimeUnit::kMs), "");
  EXPECT_NE(ErrorOf("/dev/zero", HistogramFormat::kSamples, TimeUnit::kMs), "");
  const std::string big = (dir / "big").string();
  {
    std::ofstream out(big);
    const std::string line(1023, '1');
    for (int i = 0; i < 65 * 1024; ++i) out << line << '\n';
  }
  EXPECT_NE(ErrorOf(big, HistogramFormat::kSamples, TimeUnit::kMs).find("over the limit"),
            std::string::npos)
      << ErrorOf(big, HistogramFormat::kSamples, TimeUnit::kMs);
  fs::remove(big);
}

}  // namespace
}  // namespace qocsim::network
