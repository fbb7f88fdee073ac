#pragma once
// The law of a sum of independent delays, each a mixture of uniform pieces (a measured loop:
// uplink + backhaul + downlink, docs/model.md §4b): its partial moments E[S^m 1{S <= t}] in
// closed form. No sampling, no quadrature: the exact engine's loop delays.
//
// S = A + V, V the law of most pieces. A (the others) is built once as knots: its atoms and its
// piecewise-linear density (a uniform is a step, two uniforms a trapezoid), with A's partial
// moments at every knot. A query then sums over V's pieces alone: a piece wholly below t - A
// by A's partial moments at t - upper, the piece that t - A cuts by their difference across it
// (E[(A + v)^m] integrated over v is a power of A + v, so nothing but A's partial moments up to
// degree 4 is needed). Where at most a few knots lie across the piece, that difference is
// integrated from the density itself: as a difference of cumulative values its rounding would
// grow like t / (the piece's width).
#include <array>
#include <cstddef>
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
  // The same, of laws not yet summed (a check needs no more).
  static double MaxOf(const std::vector<std::vector<UniformPiece>>& laws);

 private:
  // E[A^i 1{A <= y}], i = 0..4.
  using RestMoments = std::array<double, 5>;
  // A knot of A's law: its atom included, the density on [at, the next knot) is
  // density + slope * (y - at).
  struct Knot {
    double at, atom, density, slope;
    RestMoments below;
  };
  // The first knot past y (knots_.size() if none).
  std::ptrdiff_t KnotAfter(double y) const;
  // E[A^i 1{A <= y}], next = KnotAfter(y).
  RestMoments RestBelow(double y, std::ptrdiff_t next) const;
  // E[A^i 1{lo < A <= hi}] given below_lo = RestBelow(lo) and the knots past lo and hi: over
  // few knots from the density itself, not as the difference of two cumulative values (whose
  // rounding a narrow window would magnify).
  RestMoments RestWithin(double lo, double hi, std::ptrdiff_t first, std::ptrdiff_t last,
                         const RestMoments& below_lo) const;
  // A knot's partial moments carried z past it (within its piece of the density).
  static RestMoments Integrated(const Knot& knot, double z);

  std::vector<UniformPiece> last_;  // V's pieces
  std::vector<Knot> knots_;         // A's, by position
  std::vector<double> knot_at_;     // their positions, for the search
  PartialMoments rest_moments_{};   // E[A^m]
  PartialMoments moments_{};        // E[S^m]
  double rest_min_ = 0.0, rest_max_ = 0.0, min_ = 0.0, max_ = 0.0;
};

}  // namespace qocsim::network
