#include "network/slot_grid.h"

#include <fmt/format.h>

namespace qocsim::network {

core::Result<SlotGrid> SlotGrid::Make(const SlotGridConfig& config) {
  using core::AtKey;
  using core::BadInput;
  if (config.mu < 0 || config.mu > 4) {
    return BadInput(fmt::format("must be 0..4, got {}", config.mu), AtKey("mu"));
  }
  SlotGrid grid;
  grid.config_ = config;
  grid.slot_ns_ = SlotLengthNs(config.mu);
  if (config.period_ns <= 0 || config.period_ns % grid.slot_ns_ != 0) {
    return BadInput(
        fmt::format("must be a positive whole number of {} slots, got {}",
                    core::FormatDuration(grid.slot_ns_), core::FormatDuration(config.period_ns)),
        AtKey("period"));
  }
  if (config.period_ns / grid.slot_ns_ > kMaxSlotsPerPeriod) {
    return BadInput(fmt::format("is {} slots of {}; at most {} slots per period (the slot plan "
                                "and its solver grow with them)",
                                config.period_ns / grid.slot_ns_,
                                core::FormatDuration(grid.slot_ns_), kMaxSlotsPerPeriod),
                    AtKey("period"));
  }
  if (config.pattern.empty()) return BadInput("must not be empty (e.g. UUUDD)", AtKey("pattern"));
  for (std::size_t i = 0; i < config.pattern.size(); ++i) {
    const char c = config.pattern[i];
    if (c != 'U' && c != 'D' && c != 'S') {
      return BadInput(fmt::format("'{}': character {} is '{}'; only U, D and S are allowed",
                                  config.pattern, i + 1, c),
                      AtKey("pattern"));
    }
  }
  const SpecialSlotSplit& sp = config.special;
  if (sp.dl_symbols < 0 || sp.guard_symbols < 0 || sp.ul_symbols < 0 ||
      sp.dl_symbols + sp.guard_symbols + sp.ul_symbols != 14) {
    return BadInput(fmt::format("DL/guard/UL symbols must be >= 0 and add up to 14, got {}/{}/{}",
                                sp.dl_symbols, sp.guard_symbols, sp.ul_symbols),
                    AtKey("special"));
  }
  const auto slots = static_cast<int>(config.period_ns / grid.slot_ns_);
  for (int j = 0; j < slots; ++j) {
    const auto type = static_cast<SlotType>(config.pattern[j % config.pattern.size()]);
    grid.types_.push_back(type);
    (type == SlotType::kUplink     ? grid.ul_
     : type == SlotType::kDownlink ? grid.dl_
                                   : grid.special_)
        .push_back(j);
  }
  if (grid.ul_.empty() || grid.dl_.empty()) {
    return BadInput(fmt::format("'{}' gives the period no {} slot", config.pattern,
                                grid.ul_.empty() ? "uplink" : "downlink"),
                    AtKey("pattern"));
  }
  return grid;
}

}  // namespace qocsim::network
