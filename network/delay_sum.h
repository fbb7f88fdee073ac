#pragma once
// The law of a sum of independent delays, each a mixture of uniform pieces (a measured loop:
// uplink + backhaul + downlink, docs/model.md §4b): its partial moments E[S^m 1{S <= t}] in
// closed form, box by box of pieces, by inclusion-exclusion over the corners of each box that the
// plane S = t cuts. No sampling, no quadrature: the exact engine's loop delays.
#include <array>
#include <vector>

#include "network/delay_law.h"

namespace qocsim::network {

// E[S^m 1{S <= t}] for m = 0..3.
using PartialMoments = std::array<double, 4>;

// The moments of c + X from those of X (c may be negative).
PartialMoments Shift(double c, const PartialMoments& x);

class DelaySum {
 public:
  // Up to three laws, each as pieces whose weights sum to 1 (DelayLaw::Pieces); delays >= 0.
  explicit DelaySum(std::vector<std::vector<UniformPiece>> laws);

  PartialMoments Below(double t) const;
  // The largest value the sum takes.
  double Max() const { return max_; }

 private:
  struct Box {
    double weight, corner;
    std::array<double, 3> widths;  // the positive widths of the pieces so far
    int dims;
  };
  void Add(std::size_t law, Box box, double t, PartialMoments& out) const;

  // The last law's pieces that lie wholly below `room` and their moments summed, by prefix sums
  // (its pieces are sorted and do not overlap: a histogram's bins, a sample's atoms).
  void AddLast(const Box& box, double t, PartialMoments& out) const;

  std::vector<std::vector<UniformPiece>> laws_;  // the largest last
  std::vector<double> max_from_;                 // the largest sum of laws k.. (k = 0..size)
  std::vector<PartialMoments> moments_from_;     // E[(sum of laws k..)^m]
  bool last_sorted_ = false;                     // the last law's pieces sorted, disjoint
  std::vector<double> last_lower_, last_upper_;
  std::vector<PartialMoments> last_prefix_;  // sum over its first k pieces of w E[Y^m]
  double max_ = 0.0;
};

}  // namespace qocsim::network
