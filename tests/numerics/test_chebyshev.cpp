// Chebyshev differentiation, polynomials and Gauss–Legendre quadrature (src/hinflow/numerics)
// against closed forms: derivatives of polynomials of degree <= N are exact on N + 1 Lobatto
// points (round-off only), analytic functions converge spectrally, T_m(cos t) = cos(m t),
// Gauss–Legendre with n points integrates degree 2n - 1 exactly. Deterministic.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "hinflow/numerics/chebyshev.hpp"

using namespace hinflow::numerics;

namespace {
double max_abs(const Eigen::VectorXd& v) { return v.cwiseAbs().maxCoeff(); }
}  // namespace

TEST(ChebyshevDiff, PolynomialsOfDegreeAtMostNAreDifferentiatedExactly) {
  // p(y) = y^7 - 3 y^4 + 2 y - 1 (degree 7) on N = 7, 16, 32 points. Round-off of the second
  // derivative grows like N^2 (the entries of D^2 grow like N^4, the values are O(1)).
  const std::vector<std::pair<int, double>> cases{{7, 5e-15}, {16, 1e-13}, {32, 5e-13}};
  for (auto [N, tol2] : cases) {
    const Eigen::VectorXd y = chebyshev_lobatto(N);
    const Eigen::MatrixXd D = chebyshev_diff(N);
    Eigen::VectorXd p(N + 1), dp(N + 1), d2p(N + 1);
    for (int j = 0; j <= N; ++j) {
      const double x = y(j);
      p(j) = std::pow(x, 7) - 3 * std::pow(x, 4) + 2 * x - 1;
      dp(j) = 7 * std::pow(x, 6) - 12 * std::pow(x, 3) + 2;
      d2p(j) = 42 * std::pow(x, 5) - 36 * x * x;
    }
    const double e1 = max_abs(D * p - dp) / max_abs(dp), e2 = max_abs(D * (D * p) - d2p) / max_abs(d2p);
    std::printf("N = %d: |Dp - p'| %.2e, |D^2 p - p''| %.2e (relative to max |p'|, |p''|)\n", N, e1, e2);
    // measured: first derivative 6.8e-16, 9.3e-16, 9.9e-16; second 9.1e-16, 2.4e-14, 1.05e-13
    EXPECT_LT(e1, 5e-15);
    EXPECT_LT(e2, tol2);
  }
}

TEST(ChebyshevDiff, AnalyticFunctionsConvergeSpectrally) {
  // f(y) = exp(y) sin(2 y): the error falls faster than any power of N down to round-off.
  std::vector<double> err;
  for (int N : {8, 12, 16, 24}) {
    const Eigen::VectorXd y = chebyshev_lobatto(N);
    Eigen::VectorXd f(N + 1), df(N + 1);
    for (int j = 0; j <= N; ++j) {
      f(j) = std::exp(y(j)) * std::sin(2 * y(j));
      df(j) = std::exp(y(j)) * (std::sin(2 * y(j)) + 2 * std::cos(2 * y(j)));
    }
    err.push_back(max_abs(chebyshev_diff(N) * f - df));
    std::printf("N = %d: max |Df - f'| = %.3e\n", N, err.back());
  }
  // measured: 3.7e-4, 5.9e-8, 3.6e-13, 2.6e-14 (ratios 1.6e-4 and 6.1e-6 per 4 more points)
  EXPECT_LT(err[1], err[0] * 1e-3);
  EXPECT_LT(err[2], err[1] * 5e-5);
  EXPECT_LT(err[3], 1e-13);
}

TEST(ChebyshevT, ClosedFormsAtInteriorPointsAndAtTheEnds) {
  double worst0 = 0, worst1 = 0, worst_end = 0;
  for (int m = 0; m <= 40; ++m) {
    for (double t : {0.3, 1.1, 2.0, 2.9}) {
      const double y = std::cos(t);
      worst0 = std::max(worst0, std::abs(chebyshev_T(m, y) - std::cos(m * t)));
      // T_m'(cos t) = m sin(m t) / sin t
      worst1 = std::max(worst1, std::abs(chebyshev_T(m, y, 1) - m * std::sin(m * t) / std::sin(t)) / std::max(1, m * m));
    }
    // at y = 1: T_m^(k)(1) = prod_{j<k} (m^2 - j^2) / (2j + 1)
    double expect = 1;
    for (int k = 0; k <= 4; ++k) {
      worst_end = std::max(worst_end, std::abs(chebyshev_T(m, 1.0, k) - expect) / std::max(1.0, std::abs(expect)));
      worst_end = std::max(worst_end, std::abs(chebyshev_T(m, -1.0, k) - ((m + k) % 2 ? -expect : expect)) /
                                          std::max(1.0, std::abs(expect)));
      expect *= (double(m) * m - double(k) * k) / (2 * k + 1);
    }
  }
  std::printf("T_m vs cos(m t) %.2e, T_m' vs m sin(m t)/sin t (relative to m^2) %.2e, derivatives at +-1 %.2e\n",
              worst0, worst1, worst_end);
  // measured: 1.1e-14, 1.7e-15, 1.9e-16 (m <= 40)
  EXPECT_LT(worst0, 5e-14);
  EXPECT_LT(worst1, 1e-14);
  EXPECT_LT(worst_end, 1e-15);
  // the series of T_3 - 2 T_1 is 4y^3 - 5y
  Eigen::VectorXd c = Eigen::VectorXd::Zero(4);
  c(3) = 1;
  c(1) = -2;
  const double s0 = std::abs(chebyshev_series(c, 0.7) - (4 * 0.343 - 3.5)),
               s1 = std::abs(chebyshev_series(c, 0.7, 1) - (12 * 0.49 - 5));
  std::printf("series of T_3 - 2 T_1 at 0.7: value %.2e, derivative %.2e\n", s0, s1);
  EXPECT_LT(s0, 2e-15);  // measured 2.2e-16
  EXPECT_LT(s1, 5e-15);  // measured 8.9e-16
}

TEST(GaussLegendre, ExactUpToDegreeTwoNMinusOne) {
  // The error for y^(2n) has the closed form 2^(2n+1) (n!)^4 / ((2n + 1) ((2n)!)^2): checked
  // where it is above round-off (n <= 12), which shows the rule is Gauss's and not just exact.
  for (int n : {1, 2, 5, 12, 40}) {
    const Quadrature q = gauss_legendre(n);
    double worst = 0;
    for (int k = 0; k <= 2 * n - 1; ++k) {
      double s = 0;
      for (int i = 0; i < n; ++i) s += q.weights(i) * std::pow(q.nodes(i), k);
      const double exact = k % 2 ? 0.0 : 2.0 / (k + 1);
      worst = std::max(worst, std::abs(s - exact));
    }
    // degree 2n is not integrated exactly: the test can tell
    double s2n = 0;
    for (int i = 0; i < n; ++i) s2n += q.weights(i) * std::pow(q.nodes(i), 2 * n);
    const double err2n = 2.0 / (2 * n + 1) - s2n;
    double formula = std::pow(2.0, 2 * n + 1) / (2 * n + 1);
    for (int k = 1; k <= n; ++k) formula *= std::pow(double(k), 4);
    for (int k = 1; k <= 2 * n; ++k) formula /= double(k) * k;
    std::printf("n = %d: worst error up to degree %d: %.2e; degree %d: error %.6e, closed form %.6e (rel. %.1e)\n", n,
                2 * n - 1, worst, 2 * n, err2n, formula, std::abs(err2n / formula - 1));
    EXPECT_LT(worst, 5e-15);  // measured: <= 5.0e-16 for every n
    // measured |error - closed form|: 0, 0, 1.2e-16, 2.2e-18 for n = 1, 2, 5, 12 (round-off)
    if (n <= 12) EXPECT_NEAR(err2n, formula, 1e-15);
  }
}
