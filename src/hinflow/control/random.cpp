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
  return StateSpace(Q * J * Q.transpose(), randn(n, m, rng), randn(p, n, rng), o.d_scale * randn(p, m, rng));
}

}  // namespace hinflow::control
