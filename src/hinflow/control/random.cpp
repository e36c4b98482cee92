#include "hinflow/control/random.hpp"

#include <Eigen/QR>

namespace hinflow::control {

Eigen::MatrixXd randn(int rows, int cols, std::mt19937_64& rng) {
  std::normal_distribution<double> N(0.0, 1.0);
  Eigen::MatrixXd m(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) m(i, j) = N(rng);
  return m;
}

StateSpace rss(int n, int p, int m, std::mt19937_64& rng, const RssOptions& o) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i + 1 < n; i += 2) {
    const double re = -(o.damping_min + o.damping_spread * U(rng)), im = o.frequency_max * U(rng);
    J(i, i) = J(i + 1, i + 1) = re;
    J(i, i + 1) = im;
    J(i + 1, i) = -im;
  }
  if (n % 2) J(n - 1, n - 1) = -(0.1 + U(rng));
  const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(randn(n, n, rng)).householderQ();
  // Drawn one after the other: as function arguments the order of the draws was unspecified (gcc
  // drew D, C, B; clang B, C, D), so a seed gave another model with another compiler. The order
  // kept is gcc's, so that every seed printed by the tests keeps its model.
  const Eigen::MatrixXd D = o.d_scale * randn(p, m, rng);
  const Eigen::MatrixXd C = randn(p, n, rng);
  const Eigen::MatrixXd B = randn(n, m, rng);
  return StateSpace(Q * J * Q.transpose(), B, C, D);
}

}  // namespace hinflow::control
