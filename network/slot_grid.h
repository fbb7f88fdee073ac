#pragma once
// The NR TDD slot grid of one control period (docs/model.md §2): numerology mu sets the slot length
// h = 1 ms / 2^mu; a pattern over {U, D, S} repeats from the start of every period, phase-locked
// to it (UUUDD over 20 slots: UL 0,1,2,5,6,7,...). An S (special) slot splits its 14 symbols
// into DL, guard and UL parts; qocsim carries no robot traffic in S slots (control and
// switching only), so they are neither UL nor DL slots in the lists below.
#include <cstdint>
#include <string>
#include <vector>

#include "core/result.h"
#include "core/units.h"

namespace qocsim::network {

enum class SlotType : char { kUplink = 'U', kDownlink = 'D', kSpecial = 'S' };

// Symbol split of a special slot; the three add up to 14.
struct SpecialSlotSplit {
  int dl_symbols = 10;
  int guard_symbols = 2;
  int ul_symbols = 2;
};

// The control period tau's default (the paper's 10 ms), the one every config starts from.
inline constexpr core::TimeNs kDefaultPeriodNs = 10 * core::kNsPerMs;

struct SlotGridConfig {
  int mu = 1;                                 // numerology 0..4
  core::TimeNs period_ns = kDefaultPeriodNs;  // control period tau, a whole number of slots
  std::string pattern = "UUUDD";              // TDD pattern over U/D/S
  SpecialSlotSplit special;                   // symbol split of S slots
};

// A slot grid without its period: what a config that holds tau elsewhere (the QoC table's
// consensus) keeps, so tau has one holder there.
struct SlotPattern {
  int mu = 1;
  std::string pattern = "UUUDD";
  SpecialSlotSplit special;
  SlotGridConfig WithPeriod(core::TimeNs period_ns) const {
    return {mu, period_ns, pattern, special};
  }
  static SlotPattern Of(const SlotGridConfig& grid) {
    return {grid.mu, grid.pattern, grid.special};
  }
};

// A period of more slots is refused: the slot plan and its solver grow with the slots (the
// paper's period is 20 slots; 10000 is 5 s at mu 1).
inline constexpr long kMaxSlotsPerPeriod = 10000;

class SlotGrid {
 public:
  static core::Result<SlotGrid> Make(const SlotGridConfig& config);

  const SlotGridConfig& config() const { return config_; }
  core::TimeNs slot_ns() const { return slot_ns_; }
  core::TimeNs period_ns() const { return config_.period_ns; }
  int slots_per_period() const { return static_cast<int>(types_.size()); }
  SlotType type(int slot) const { return types_[slot]; }
  // Offsets of slot j's start and end from the start of its period.
  core::TimeNs SlotStart(int slot) const { return slot * slot_ns_; }
  core::TimeNs SlotEnd(int slot) const { return (slot + 1) * slot_ns_; }
  // Absolute start of slot j of period k.
  core::TimeNs SlotStartTime(std::int64_t k, int slot) const {
    return k * config_.period_ns + SlotStart(slot);
  }
  const std::vector<int>& ul_slots() const { return ul_; }
  const std::vector<int>& dl_slots() const { return dl_; }
  const std::vector<int>& special_slots() const { return special_; }

 private:
  SlotGridConfig config_;
  core::TimeNs slot_ns_ = 0;
  std::vector<SlotType> types_;
  std::vector<int> ul_, dl_, special_;
};

// Slot length for numerology mu: 1 ms / 2^mu.
constexpr core::TimeNs SlotLengthNs(int mu) { return core::kNsPerMs >> mu; }

}  // namespace qocsim::network
