#include "network/tbs.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace qocsim::network {
namespace {

// TS 38.214 Release 17 Table 5.1.3.2-1: TBS for N_info <= 3824.
constexpr std::array<int, 93> kTbsTable{
    24,   32,   40,   48,   56,   64,   72,   80,   88,   96,   104,  112,  120,  128,  136,  144,
    152,  160,  168,  176,  184,  192,  208,  224,  240,  256,  272,  288,  304,  320,  336,  352,
    368,  384,  408,  432,  456,  480,  504,  528,  552,  576,  608,  640,  672,  704,  736,  768,
    808,  848,  888,  928,  984,  1032, 1064, 1128, 1160, 1192, 1224, 1256, 1288, 1320, 1352, 1416,
    1480, 1544, 1608, 1672, 1736, 1800, 1864, 1928, 2024, 2088, 2152, 2216, 2280, 2408, 2472, 2536,
    2600, 2664, 2728, 2792, 2856, 2976, 3104, 3240, 3368, 3496, 3624, 3752, 3824};

}  // namespace

core::Result<TbsResult> ComputeTbs(const TbsParams& p) {
  using core::AtKey;
  using core::BadInput;
  // A carrier has at most 275 PRBs (TS 38.101 tables 5.3.2-1); above, N_RE would overflow.
  if (p.prbs < 1 || p.prbs > 275) {
    return BadInput(fmt::format("must be in [1, 275] (a carrier's PRBs), got {}", p.prbs),
                    AtKey("prbs"));
  }
  if (p.qm != 1 && p.qm != 2 && p.qm != 4 && p.qm != 6 && p.qm != 8) {
    return BadInput(fmt::format("must be 1, 2, 4, 6 or 8, got {}", p.qm), AtKey("qm"));
  }
  if (!(p.rate > 0.0 && p.rate < 1.0)) {
    return BadInput(fmt::format("code rate must be in (0, 1), got {}", p.rate), AtKey("rate"));
  }
  if (p.symbols < 1 || p.symbols > 14) {
    return BadInput(fmt::format("must be 1..14, got {}", p.symbols), AtKey("symbols"));
  }
  if (p.dmrs_re < 0 || p.dmrs_re >= 12 * p.symbols) {
    return BadInput(fmt::format("must be in [0, 12 * symbols), got {}", p.dmrs_re),
                    AtKey("dmrs_re"));
  }
  if (p.overhead_re != 0 && p.overhead_re != 6 && p.overhead_re != 12 && p.overhead_re != 18) {
    return BadInput(fmt::format("must be 0, 6, 12 or 18, got {}", p.overhead_re),
                    AtKey("overhead_re"));
  }
  if (p.layers < 1 || p.layers > 4) {
    return BadInput(fmt::format("must be 1..4, got {}", p.layers), AtKey("layers"));
  }
  if (p.scaling != 1.0 && p.scaling != 0.5 && p.scaling != 0.25) {
    return BadInput(fmt::format("must be 1, 0.5 or 0.25, got {}", p.scaling), AtKey("scaling"));
  }
  TbsResult r;
  const int re_per_prb = std::min(156, 12 * p.symbols - p.dmrs_re - p.overhead_re);
  if (re_per_prb <= 0) return BadInput("no resource elements left for data", AtKey("overhead_re"));
  r.n_re = re_per_prb * p.prbs;
  r.n_info = p.scaling * r.n_re * p.rate * p.qm * p.layers;
  if (r.n_info <= 3824) {
    const int n = std::max(3, static_cast<int>(std::floor(std::log2(r.n_info))) - 6);
    const double step = std::ldexp(1.0, n);
    r.n_info_quantized = std::max(24.0, step * std::floor(r.n_info / step));
    r.tbs = *std::lower_bound(kTbsTable.begin(), kTbsTable.end(), r.n_info_quantized);
  } else {
    const int n = static_cast<int>(std::floor(std::log2(r.n_info - 24))) - 5;
    const double step = std::ldexp(1.0, n);
    r.n_info_quantized = std::max(3840.0, step * std::round((r.n_info - 24) / step));
    const double b = r.n_info_quantized + 24;
    auto blocks = [&](double c) {
      return static_cast<std::int64_t>(8 * c * std::ceil(b / (8 * c)) - 24);
    };
    if (p.rate <= 0.25) {
      r.tbs = blocks(std::ceil(b / 3816));
    } else if (r.n_info_quantized > 8424) {
      r.tbs = blocks(std::ceil(b / 8424));
    } else {
      r.tbs = static_cast<std::int64_t>(8 * std::ceil(b / 8) - 24);
    }
  }
  // LDPC base graph and code-block segmentation of the TB plus its CRC.
  const bool bg2 = r.tbs <= 292 || (r.tbs <= 3824 && p.rate <= 0.67) || p.rate <= 0.25;
  r.base_graph = bg2 ? 2 : 1;
  const double k_cb = bg2 ? 3840 : 8448;
  const double with_crc = static_cast<double>(r.tbs) + (r.tbs > 3824 ? 24 : 16);
  r.code_blocks = with_crc <= k_cb ? 1 : static_cast<int>(std::ceil(with_crc / (k_cb - 24)));
  return r;
}

core::Result<int> PrbsForBits(double bits, TbsParams params, int max_prbs) {
  params.prbs = max_prbs;
  auto largest = ComputeTbs(params);
  if (!largest.ok()) return largest.error();
  if (static_cast<double>(largest->tbs) < bits) {
    return core::BadInput(fmt::format("{} bits do not fit in one slot of {} PRBs (TBS {})", bits,
                                      max_prbs, largest->tbs),
                          core::AtKey("payload"));
  }
  // TBS grows monotonically with n_PRB: bisect for the smallest that carries `bits`.
  int lo = 1, hi = max_prbs;
  while (lo < hi) {
    const int mid = (lo + hi) / 2;
    params.prbs = mid;
    if (static_cast<double>(ComputeTbs(params)->tbs) >= bits) {
      hi = mid;
    } else {
      lo = mid + 1;
    }
  }
  return lo;
}

}  // namespace qocsim::network
