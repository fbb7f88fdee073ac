#pragma once
// Per-robot state of one consensus run, structure-of-arrays padded to whole 8-lane vectors.
// The Monte-Carlo kernel (consensus.cc) and the closed loop in sim/ both keep their robots in
// it. Padding robots sit at 0 with no command and never receive one, so they add exact zeros.
#include <vector>

#include "core/simd.h"

namespace qocsim::control {

struct RunState {
  explicit RunState(int n)
      : padded(core::simd::Padded(n)),
        yx(padded),
        yy(padded),
        hx(padded),
        hy(padded),
        ux(padded),
        uy(padded),
        cx(padded),
        cy(padded),
        s2(padded),
        s1x(padded),
        s1y(padded),
        energy(padded),
        delay(padded),
        q_ul(padded),
        p(padded),
        uniform(padded),
        ul_ok(padded, 1.0),
        delivered(padded, 1.0),
        missed(padded) {}
  int padded;
  std::vector<double> yx, yy;                // x - r, shifted by the initial centroid [m]
  std::vector<double> hx, hy;                // x_hat - r at the edge
  std::vector<double> ux, uy;                // command computed this period
  std::vector<double> cx, cy;                // command in effect
  std::vector<double> s2, s1x, s1y, energy;  // integral |y|^2, integral y, integral |u|^2
  std::vector<double> delay, q_ul, p;        // loop parameters: d_e2e [s], probabilities
  std::vector<double> uniform;               // this period's draw per robot
  std::vector<double> ul_ok, delivered;      // 1 or 0
  std::vector<double> missed;                // consecutive missed commands (exact integers)
};

}  // namespace qocsim::control
