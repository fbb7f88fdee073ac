#include "network/tbs.h"

#include <gtest/gtest.h>

#include "network/nr_tables.h"

namespace qocsim::network {
namespace {

TbsParams ForMcs(McsTable table, int index, int prbs, int symbols = 14) {
  const Mcs m = *LookupMcs(table, index);
  TbsParams p;
  p.qm = m.qm;
  p.rate = m.rate();
  p.prbs = prbs;
  p.symbols = symbols;
  return p;
}

TEST(Tbs, HandComputedReferencePoints) {
  // Table 1 MCS 7 (QPSK, 526/1024), 32 PRBs, 14 symbols, 12 DM-RS REs: N_RE = 156 * 32 = 4992,
  // N_info = 5128.5, n = 7, N_info' = 5120, TBS = 8 * ceil(5144 / 8) - 24 = 5120.
  const auto a = ComputeTbs(ForMcs(McsTable::kQam64, 7, 32));
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->n_re, 4992);
  EXPECT_DOUBLE_EQ(a->n_info, 5128.5);
  EXPECT_EQ(a->tbs, 5120);
  EXPECT_EQ(a->code_blocks, 1);
  // Qm 8, R 948/1024, 273 PRBs: N_info' = 319488, C = 38, TBS = 319784.
  TbsParams p;
  p.qm = 8;
  p.rate = 948.0 / 1024;
  p.prbs = 273;
  const auto b = ComputeTbs(p);
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->n_info_quantized, 319488);
  EXPECT_EQ(b->tbs, 319784);
  EXPECT_EQ(b->base_graph, 1);
  EXPECT_EQ(b->code_blocks, 38);  // ceil((319784 + 24) / 8424)
}

TEST(Tbs, SmallBlocksComeFromTheTable) {
  // 1 PRB, MCS 0 (QPSK 120/1024): N_info = 156 * 0.1171875 * 2 = 36.5625; n = 3;
  // N_info' = 32; TBS = 32 (table entry >= 32).
  const auto r = ComputeTbs(ForMcs(McsTable::kQam64, 0, 1));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->tbs, 32);
  EXPECT_EQ(r->base_graph, 2);
}

TEST(Tbs, EveryModulationAndUpToFourLayers) {
  for (McsTable t : {McsTable::kQam64, McsTable::kQam256}) {
    for (int m = 0; m < McsCount(t); ++m) {
      long long previous = 0;
      for (int layers = 1; layers <= 4; ++layers) {
        TbsParams p = ForMcs(t, m, 50);
        p.layers = layers;
        const auto r = ComputeTbs(p);
        ASSERT_TRUE(r.ok()) << r.error().What();
        EXPECT_GT(r->tbs, previous) << "table " << static_cast<int>(t) << " mcs " << m;
        previous = r->tbs;
      }
    }
  }
}

TEST(Tbs, PrbsForBitsIsTheSmallestThatCarries) {
  // 640 B uplink at Table 1 MCS 7 needs 32 PRBs; downlink with 12 symbols needs 38.
  EXPECT_EQ(*PrbsForBits(5120, ForMcs(McsTable::kQam64, 7, 1), 133), 32);
  EXPECT_EQ(*PrbsForBits(5120, ForMcs(McsTable::kQam64, 7, 1, 12), 133), 38);
  TbsParams p = ForMcs(McsTable::kQam64, 7, 31);
  EXPECT_LT(ComputeTbs(p)->tbs, 5120);
  EXPECT_FALSE(PrbsForBits(1e6, ForMcs(McsTable::kQam64, 7, 1), 133).ok());
}

TEST(Tbs, BadParametersNameTheField) {
  TbsParams p;
  p.prbs = 0;
  EXPECT_EQ(ComputeTbs(p).error().where, "prbs");
  p = {};
  p.qm = 3;
  EXPECT_EQ(ComputeTbs(p).error().where, "qm");
  p = {};
  p.layers = 5;
  EXPECT_EQ(ComputeTbs(p).error().where, "layers");
  p = {};
  p.scaling = 0.3;
  EXPECT_EQ(ComputeTbs(p).error().where, "scaling");
  EXPECT_EQ(LookupMcs(McsTable::kQam64, 29).error().where, "mcs");
  EXPECT_EQ(LookupMcs(McsTable::kQam256, 28).error().where, "mcs");
}

TEST(NrTables, BandwidthToPrbs) {
  EXPECT_EQ(*MaxPrbs(1, 50e6), 133);
  EXPECT_EQ(*MaxPrbs(1, 100e6), 273);
  EXPECT_EQ(*MaxPrbs(0, 20e6), 106);
  EXPECT_EQ(*MaxPrbs(2, 100e6), 135);
  EXPECT_EQ(*MaxPrbs(3, 400e6), 264);
  EXPECT_EQ(MaxPrbs(0, 100e6).error().where, "bandwidth");  // 15 kHz stops at 50 MHz
  EXPECT_EQ(MaxPrbs(1, 0).error().where, "bandwidth");
  EXPECT_EQ(MaxPrbs(4, 50e6).error().where, "mu");
  EXPECT_EQ(LookupMcs(McsTable::kQam64, 7)->rate_x1024, 526);
  EXPECT_EQ(LookupMcs(McsTable::kQam256, 7)->qm, 4);
  EXPECT_EQ(LookupMcs(McsTable::kQam256, 20)->rate_x1024, 682.5);
}

}  // namespace
}  // namespace qocsim::network
