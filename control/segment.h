#pragma once
// The exact integrals of straight-line motion y(s) = y0 + v s over [0, len]: |y|^2, y and |v|^2,
// then the end point. Written once for scalars and 8-lane vectors; the consensus kernel and the
// closed loop in sim/ both integrate with it, so their numbers agree.

namespace qocsim::control {

template <typename T, typename L>
inline void Advance(T& x, T& y, T vx, T vy, L len, T& s2, T& s1x, T& s1y, T& energy) {
  const T v2 = vx * vx + vy * vy;
  const L len2 = len * len;
  s2 += (x * x + y * y) * len + (x * vx + y * vy) * len2 + v2 * (len2 * len * (1.0 / 3.0));
  s1x += x * len + vx * (len2 * 0.5);
  s1y += y * len + vy * (len2 * 0.5);
  energy += v2 * len;
  x += vx * len;
  y += vy * len;
}

// The same integrals along the straight chord from (ax, ay) to (bx, by) over `len` while the
// command (cx, cy) is applied: a sampled path (physics), exact when the motion between two
// samples is straight.
inline void AdvanceChord(double ax, double ay, double bx, double by, double cx, double cy,
                         double len, double& s2, double& s1x, double& s1y, double& energy) {
  s2 += len * (ax * ax + ay * ay + ax * bx + ay * by + bx * bx + by * by) / 3.0;
  s1x += len * (ax + bx) / 2.0;
  s1y += len * (ay + by) / 2.0;
  energy += len * (cx * cx + cy * cy);
}

}  // namespace qocsim::control

#include <algorithm>
#include <limits>

namespace qocsim::control {

// AUC of one robot from its integrals against the consensus point m (docs/model.md §6):
// (integral |y|^2 - 2 m . integral y + |m|^2 T) / |y(0) - m|^2.
inline double AucFromIntegrals(double s2, double s1x, double s1y, double mx, double my,
                               double horizon, double d0_squared) {
  const double num = s2 - 2.0 * (mx * s1x + my * s1y) + (mx * mx + my * my) * horizon;
  return std::max(num, 0.0) / d0_squared;
}

// One robot's end-of-run AUC verdict: excluded when |delta(0)|^2 is below `exclude2`, +inf
// after a divergence, unstable above `unstable_auc` or when not finite.
struct AucVerdict {
  double auc = 0.0;
  double delta0_sq = 0.0;  // |y(0) - m|^2
  bool excluded = false;
  bool unstable = false;
};

inline AucVerdict JudgeAuc(double s2, double s1x, double s1y, double y0x, double y0y, double mx,
                           double my, double horizon, double exclude2, double unstable_auc,
                           bool diverged) {
  const double dx = y0x - mx, dy = y0y - my;
  const double d0 = dx * dx + dy * dy;
  AucVerdict v;
  v.delta0_sq = d0;
  v.excluded = !(d0 >= exclude2);
  v.auc = diverged ? std::numeric_limits<double>::infinity()
                   : AucFromIntegrals(s2, s1x, s1y, mx, my, horizon, d0);
  v.unstable = !(v.auc <= unstable_auc);
  return v;
}

}  // namespace qocsim::control
