#pragma once
// Exact fleet AUCs of a loop that carries one bit from period to period (docs/model.md §7): a
// measured link under apply_if_newer when a late command can still take effect in the period
// after its own (every loop, or the command_deadline, within two periods). Complete graph,
// identical robots.
//
// A robot then carries one bit, its mode: whether its last command is in flight and will arrive
// in the next period. The bit is a function of the previous period's draws alone, and given it
// the period's draws are independent of everything else. The bit is correlated with the state
// of every robot (its uplink entered all the commands), so moments conditioned on one robot's
// mode do not close; but moments of any pair of robots conditioned on the modes of any two
// robots do: stepping a pair needs its own two modes, and the other robots' draws enter through
// the sum of the received positions only. Per coordinate that is 34 blocks of 6 x 6 whatever N
// (exchangeable robots): position, received position, command in effect, integral of position,
// position at t = 0, and the command of the period before. (on_loss timeout is not a bit of this
// kind: its missed periods split the command into slots, control/moments.h.)
// A moment and its transpose are stored once (a fleet's moments are symmetric, a subspace the
// map keeps), and the radius is taken on that subspace.
//
// For late commands a period has up to two switch instants, the late command's s and the own
// command's L. Its moments are polynomials of degree at most three in (s, L) on each region
// (s <= L: both apply; L < s: the late one is discarded), so a region is integrated exactly by
// any rule that matches its moments up to degree three: a two-point Gauss rule for one instant,
// a ten-node rule of signed weights for the pair. The pair's moments E[s^a L^b 1{s <= L}] are
// exact sums over the atoms of a law of atoms and, for piecewise-uniform laws, a composite
// two-point rule over L with the inner law of s exact (network/delay_sum.h): a quadrature
// whose error the tests bound.
//
// Commands two or more periods late close too, in principle, with conditions on more robots;
// Gilbert-Elliott bursts do not (their channel state is not a function of a finite window of
// draws): docs/model.md §7.
#include <array>
#include <memory>
#include <optional>
#include <vector>

#include "control/moments.h"

namespace qocsim::control {

// One robot's loop in one period, as the modal form sees it: probability (a signed weight for
// the rules of the pair region), the uplink lost, the mode it leaves, and the command in effect
// over the period: the old one on [0, a), the late one on [a, b), the own one from b.
struct ModalNode {
  double prob = 0.0;
  bool stale = false;      // the uplink was lost
  bool next_mode = false;  // the mode it leaves for the next period
  bool own = false;        // this period's command takes effect at b
  bool late = false;       // the last period's command takes effect at a
  double a = 0.0, b = 0.0;
};

// A loop of one bit: its nodes for a period of length len <= the period, mode[m] for a robot in
// mode m. Mode 0 at t = 0; the mode's law is the same in every later period.
class ModalLoopLaw {
 public:
  struct Nodes {
    std::vector<ModalNode> mode[2];
  };
  virtual ~ModalLoopLaw() = default;
  virtual Nodes For(double len) const = 0;
};

class LateLoopLaw final : public ModalLoopLaw {
 public:
  // Mode 0: no command in flight; mode 1: the last command arrives in this period.
  Nodes For(double len) const override;

  // P(a command arrives in the next period): the mode's law, the same every period.
  double carried() const { return carried_; }
  // Shares of the loops: discarded late (past the deadline), applied in the next period,
  // discarded as out of order (the next period's own command came first).
  double late_share() const { return late_; }
  double applied_late_share() const;
  double out_of_order_share() const;

 private:
  friend core::Result<LateLoopLaw> MeasuredLateLoopLaw(const ConsensusConfig&, const MeasuredLink&,
                                                       int);
  // E[min(s, len)^a min(L, len)^b 1{s <= L}] over the own loop (L <= tau) and the late
  // instant s, a + b <= 3, index (a, b) -> a * 4 + b.
  std::array<double, 16> Pair(double len) const;

  std::shared_ptr<const network::DelaySum> sum_;
  std::vector<std::pair<double, double>> atoms_;  // the loop's law, when it is one of atoms
  double tau_ = 0.0, deadline_ = 0.0, q_ul_ = 1.0, both_ = 1.0;
  double carried_ = 0.0, late_ = 0.0, in_window_ = 0.0;  // in_window_: P(tau < L <= deadline)
  double own_tau_ = 0.0;                                 // P(the own command within its period)
  int cells_ = 0;
  std::optional<std::array<double, 16>> pair_tau_;  // Pair(tau), computed once
};

// Covered where the measured link's commands take effect within two periods (a loop of at most
// 2 tau, or a command_deadline of at most 2 tau) under apply_if_newer; an error names what is in
// the way otherwise. `cells`: of the composite rule of the pair region (piecewise-uniform laws).
inline constexpr int kLatePairCells = 64;
core::Status LateFormCovers(const ConsensusConfig& config, const MeasuredLink& link);
core::Result<LateLoopLaw> MeasuredLateLoopLaw(const ConsensusConfig& config,
                                              const MeasuredLink& link, int cells = kLatePairCells);

// Whether the modal form covers this model's controller and graph (no held command under
// timeout, the complete graph), or the feature in the way, named.
core::Status CheckModalCovers(const ConsensusConfig& config);

// The mean-square spectral radius alone.
core::Result<double> ModalMeanSquareRadius(const ConsensusModel& model, const ModalLoopLaw& law);

core::Result<ExactPoint> ExactModalFleetAuc(const ConsensusModel& model, const ModalLoopLaw& law,
                                            double square_side);

}  // namespace qocsim::control
