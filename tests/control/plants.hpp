#pragma once
// Random generalised plants shared by the control tests (each test prints its seed).
#include <random>

#include "hinflow/control/random.hpp"
#include "hinflow/control/statespace.hpp"

namespace hinflow::control::test {

// A random H-infinity problem: x' = A x + Bd d + Bu u, y = C x; performance outputs [y; 0.1 u],
// measurements y + 0.1 v. Inputs [d (p); v (p); u (m)].
inline StateSpace random_plant(int n, int p, int m, std::mt19937_64& rng) {
  RssOptions o;
  o.d_scale = 0.0;
  const StateSpace g = rss(n, p, m + p, rng, o);
  Eigen::MatrixXd B(n, 2 * p + m), C(2 * p + m, n), D = Eigen::MatrixXd::Zero(2 * p + m, 2 * p + m);
  B << g.B.rightCols(p), Eigen::MatrixXd::Zero(n, p), g.B.leftCols(m);
  C << g.C, Eigen::MatrixXd::Zero(m, n), g.C;
  D.block(p, 2 * p, m, m) = 0.1 * Eigen::MatrixXd::Identity(m, m);
  D.block(p + m, p, p, p) = 0.1 * Eigen::MatrixXd::Identity(p, p);
  return {g.A, B, C, D};
}

// random_plant with the general features hinf_parametrisation must handle: a control penalty
// that is not orthogonal to the state (D12' C1 != 0), measurements fed through by the controls
// (D22 != 0) and unequal scalings of D12 and D21. D11 stays 0.
inline StateSpace general_plant(int n, int p, int m, std::mt19937_64& rng) {
  StateSpace P = random_plant(n, p, m, rng);
  const int nw = 2 * p;
  P.D.block(0, nw, p, m) = 0.05 * randn(p, m, rng);                   // z1 = y + D u: D12' C1 != 0
  P.D.block(p, nw, m, m) = (Eigen::MatrixXd(0.1 * Eigen::MatrixXd::Identity(m, m)) + 0.02 * randn(m, m, rng));
  P.D.block(p + m, p, p, p) *= 0.5;                                   // noise scaling of D21
  P.D.block(p + m, nw, p, m) = 0.3 * randn(p, m, rng);                // D22
  return P;
}

}  // namespace hinflow::control::test
