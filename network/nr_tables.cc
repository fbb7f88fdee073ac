#include "network/nr_tables.h"

#include <fmt/format.h>

#include <array>
#include <cmath>

namespace qocsim::network {
namespace {

struct BandwidthRow {
  int mhz;
  int prbs;
};

// TS 38.101-1 V17.5.0 Table 5.3.2-1 (FR1) and TS 38.101-2 Release 17 Table 5.3.2-1 (FR2, 120 kHz).
constexpr BandwidthRow kScs15[] = {{5, 25},   {10, 52},  {15, 79},  {20, 106}, {25, 133},
                                   {30, 160}, {35, 188}, {40, 216}, {45, 242}, {50, 270}};
constexpr BandwidthRow kScs30[] = {{5, 11},   {10, 24},  {15, 38},  {20, 51},  {25, 65},
                                   {30, 78},  {35, 92},  {40, 106}, {45, 119}, {50, 133},
                                   {60, 162}, {70, 189}, {80, 217}, {90, 245}, {100, 273}};
constexpr BandwidthRow kScs60[] = {{10, 11}, {15, 18},  {20, 24},  {25, 31},  {30, 38},
                                   {35, 44}, {40, 51},  {45, 58},  {50, 65},  {60, 79},
                                   {70, 93}, {80, 107}, {90, 121}, {100, 135}};
constexpr BandwidthRow kScs120[] = {{50, 32}, {100, 66}, {200, 132}, {400, 264}};

struct BandwidthTable {
  const BandwidthRow* rows;
  std::size_t size;
};

BandwidthTable TableFor(int mu) {
  switch (mu) {
    case 0:
      return {kScs15, std::size(kScs15)};
    case 1:
      return {kScs30, std::size(kScs30)};
    case 2:
      return {kScs60, std::size(kScs60)};
    case 3:
      return {kScs120, std::size(kScs120)};
    default:
      return {nullptr, 0};
  }
}

// (Qm, R x 1024) per MCS index.
constexpr std::array<std::pair<int, double>, 29> kTable1{
    {{2, 120}, {2, 157}, {2, 193}, {2, 251}, {2, 308}, {2, 379}, {2, 449}, {2, 526},
     {2, 602}, {2, 679}, {4, 340}, {4, 378}, {4, 434}, {4, 490}, {4, 553}, {4, 616},
     {4, 658}, {6, 438}, {6, 466}, {6, 517}, {6, 567}, {6, 616}, {6, 666}, {6, 719},
     {6, 772}, {6, 822}, {6, 873}, {6, 910}, {6, 948}}};
constexpr std::array<std::pair<int, double>, 28> kTable2{
    {{2, 120}, {2, 193}, {2, 308}, {2, 449}, {2, 602}, {4, 378},   {4, 434},
     {4, 490}, {4, 553}, {4, 616}, {4, 658}, {6, 466}, {6, 517},   {6, 567},
     {6, 616}, {6, 666}, {6, 719}, {6, 772}, {6, 822}, {6, 873},   {8, 682.5},
     {8, 711}, {8, 754}, {8, 797}, {8, 841}, {8, 885}, {8, 916.5}, {8, 948}}};

}  // namespace

core::Result<int> MaxPrbs(int mu, double bandwidth_hz) {
  const BandwidthTable t = TableFor(mu);
  if (t.rows == nullptr) {
    return core::BadInput(fmt::format("no bandwidth table for mu {} (SCS {} kHz); mu 0..3 have one",
                                      mu, 15 << std::max(mu, 0)),
                          core::AtKey("mu"));
  }
  std::string listed;
  for (std::size_t i = 0; i < t.size; ++i) {
    if (std::abs(t.rows[i].mhz * 1e6 - bandwidth_hz) < 1.0) return t.rows[i].prbs;
    listed += fmt::format("{}{}", i ? ", " : "", t.rows[i].mhz);
  }
  return core::BadInput(
      fmt::format("{} MHz is not a channel bandwidth of SCS {} kHz (one of: {} MHz)",
                  bandwidth_hz / 1e6, 15 << mu, listed),
      core::AtKey("bandwidth"));
}

std::vector<double> ChannelBandwidths(int mu) {
  const BandwidthTable t = TableFor(mu);
  std::vector<double> out;
  for (std::size_t i = 0; i < t.size; ++i) out.push_back(t.rows[i].mhz * 1e6);
  return out;
}

int McsCount(McsTable table) {
  return table == McsTable::kQam64 ? static_cast<int>(kTable1.size())
                                   : static_cast<int>(kTable2.size());
}

core::Result<Mcs> LookupMcs(McsTable table, int index) {
  if (index < 0 || index >= McsCount(table)) {
    return core::BadInput(fmt::format("MCS {} does not exist in table {} (0..{})", index,
                                      static_cast<int>(table), McsCount(table) - 1),
                          core::AtKey("mcs"));
  }
  const auto [qm, r] = table == McsTable::kQam64 ? kTable1[index] : kTable2[index];
  return Mcs{index, qm, r};
}

core::Result<McsTable> ParseMcsTable(int number) {
  if (number == 1) return McsTable::kQam64;
  if (number == 2) return McsTable::kQam256;
  return core::BadInput(
      fmt::format("must be 1 (64QAM, Table 5.1.3.1-1) or 2 (256QAM), got {}", number),
      core::AtKey("mcs_table"));
}

}  // namespace qocsim::network
