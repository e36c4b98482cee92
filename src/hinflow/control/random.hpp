#pragma once
// hinflow::control — random models for tests and benchmarks (python-control's `rss`).
//
// randn(r, c, rng): an r x c matrix of standard normal entries, filled column by column.
// rss(n, p, m, rng, options): a stable n-state model with p outputs and m inputs whose poles
//   are complex pairs -(damping_min + damping_spread U) ± j frequency_max U (plus one real pole
//   -(0.1 + U) for odd n), in a random orthogonal basis; B, C standard normal, D = d_scale * randn.
//   Draws in a fixed order (poles, basis, B, C, D), so a seed gives the same model everywhere.
#include <random>

#include <Eigen/Dense>

#include "hinflow/control/statespace.hpp"

namespace hinflow::control {

struct RssOptions {
  double damping_min = 0.02;     ///< smallest |Re| of a pole pair (lightly damped: sharp peaks)
  double damping_spread = 1.5;   ///< |Re| in [damping_min, damping_min + damping_spread]
  double frequency_max = 5.0;    ///< |Im| in [0, frequency_max]
  double d_scale = 0.3;          ///< D = d_scale * randn
};

Eigen::MatrixXd randn(int rows, int cols, std::mt19937_64& rng);
StateSpace rss(int states, int outputs, int inputs, std::mt19937_64& rng, const RssOptions& options = {});

}  // namespace hinflow::control
