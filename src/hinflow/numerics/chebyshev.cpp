#include "hinflow/numerics/chebyshev.hpp"

#include <cmath>
#include <stdexcept>

namespace hinflow::numerics {

Eigen::MatrixXd chebyshev_T_all(int M, double y, int deriv) {
  // T_{m+1} = 2 y T_m - T_{m-1}; differentiating d times:
  // T^{(d)}_{m+1} = 2 y T^{(d)}_m + 2 d T^{(d-1)}_m - T^{(d)}_{m-1}.
  Eigen::MatrixXd t = Eigen::MatrixXd::Zero(deriv + 1, M + 1);
  for (int d = 0; d <= deriv; ++d) {
    t(d, 0) = d == 0 ? 1.0 : 0.0;
    if (M >= 1) t(d, 1) = d == 0 ? y : (d == 1 ? 1.0 : 0.0);
    for (int m = 1; m < M; ++m)
      t(d, m + 1) = 2 * y * t(d, m) - t(d, m - 1) + (d > 0 ? 2 * d * t(d - 1, m) : 0.0);
  }
  return t;
}

double chebyshev_T(int m, double y, int deriv) { return chebyshev_T_all(m, y, deriv)(deriv, m); }

Quadrature gauss_legendre(int n) {
  // Golub–Welsch: eigenvalues of the symmetric Jacobi matrix.
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n, n);
  for (int k = 1; k < n; ++k) {
    double b = k / std::sqrt(4.0 * k * k - 1.0);
    J(k, k - 1) = J(k - 1, k) = b;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(J);
  Quadrature q;
  q.nodes = es.eigenvalues();
  q.weights = 2.0 * es.eigenvectors().row(0).transpose().array().square();
  // Polish the nodes with Newton on P_n for full accuracy.
  for (int i = 0; i < n; ++i) {
    double x = q.nodes(i);
    for (int it = 0; it < 3; ++it) {
      double p0 = 1, p1 = x;
      for (int k = 2; k <= n; ++k) {
        double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      double dp = n * (x * p1 - p0) / (x * x - 1);
      x -= p1 / dp;
      if (it == 2) q.weights(i) = 2.0 / ((1 - x * x) * dp * dp);
    }
    q.nodes(i) = x;
  }
  return q;
}

Eigen::VectorXd chebyshev_lobatto(int N) {
  Eigen::VectorXd y(N + 1);
  for (int j = 0; j <= N; ++j) y(j) = std::cos(M_PI * j / N);
  return y;
}

Eigen::MatrixXd chebyshev_diff(int N) {
  if (N < 1) throw std::invalid_argument("chebyshev_diff: N >= 1");
  Eigen::VectorXd y = chebyshev_lobatto(N);
  Eigen::VectorXd c(N + 1);
  for (int j = 0; j <= N; ++j) c(j) = ((j == 0 || j == N) ? 2.0 : 1.0) * ((j % 2) ? -1.0 : 1.0);
  Eigen::MatrixXd D(N + 1, N + 1);
  for (int i = 0; i <= N; ++i)
    for (int j = 0; j <= N; ++j)
      D(i, j) = i == j ? 0.0 : (c(i) / c(j)) / (y(i) - y(j));
  for (int i = 0; i <= N; ++i) D(i, i) = -D.row(i).sum();
  return D;
}

double chebyshev_series(const Eigen::VectorXd& c, double y, int deriv) {
  auto t = chebyshev_T_all(static_cast<int>(c.size()) - 1, y, deriv);
  return t.row(deriv).dot(c);
}

}  // namespace hinflow::numerics
