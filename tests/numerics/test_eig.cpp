// The LAPACK eigen wrappers (src/hinflow/numerics/eig.hpp) against known spectra: the
// second-difference matrix (2 - 2 cos(k pi/(n+1))), similarity transforms of a chosen diagonal
// (random, seeded and printed), a companion matrix with known roots, and pencils with infinite
// eigenvalues. Eigenvectors checked by their residuals. Seed printed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <random>

#include "hinflow/numerics/eig.hpp"

using namespace hinflow::numerics;
using cd = std::complex<double>;

namespace {

// Largest distance from each expected eigenvalue to the nearest computed one (and vice versa).
double spectrum_distance(const Eigen::VectorXcd& got, const std::vector<cd>& want) {
  double worst = 0;
  for (cd w : want) {
    double best = 1e300;
    for (Eigen::Index i = 0; i < got.size(); ++i) best = std::min(best, std::abs(got(i) - w));
    worst = std::max(worst, best);
  }
  for (Eigen::Index i = 0; i < got.size(); ++i) {
    double best = 1e300;
    for (cd w : want) best = std::min(best, std::abs(got(i) - w));
    worst = std::max(worst, best);
  }
  return worst;
}

}  // namespace

TEST(Eig, SecondDifferenceMatrix) {
  const int n = 50;
  Eigen::MatrixXcd A = Eigen::MatrixXcd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    A(i, i) = 2;
    if (i > 0) A(i, i - 1) = A(i - 1, i) = -1;
  }
  std::vector<cd> want;
  for (int k = 1; k <= n; ++k) want.emplace_back(2 - 2 * std::cos(k * M_PI / (n + 1)), 0.0);
  const auto e = eig(A, true, true);
  const double d = spectrum_distance(e.values, want);
  double res = 0, lres = 0;
  for (int j = 0; j < n; ++j) {
    res = std::max(res, (A * e.right.col(j) - e.values(j) * e.right.col(j)).norm() / e.right.col(j).norm());
    lres = std::max(lres, (e.left.col(j).adjoint() * A - e.values(j) * e.left.col(j).adjoint()).norm() / e.left.col(j).norm());
  }
  std::printf("tridiag(-1, 2, -1), n = %d: eigenvalues %.2e, right residual %.2e, left residual %.2e\n", n, d, res, lres);
  // measured: 9.3e-15, 1.3e-14, 1.4e-14
  EXPECT_LT(d, 5e-14);
  EXPECT_LT(res, 1e-13);
  EXPECT_LT(lres, 1e-13);
}

TEST(Eig, SimilarityTransformOfAKnownComplexDiagonal) {
  const unsigned seed = 20240611;
  std::printf("seed %u\n", seed);
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  const int n = 30;
  std::vector<cd> want;
  for (int k = 0; k < n; ++k) want.emplace_back(-0.1 * k, 0.5 * k - 3.0);
  Eigen::MatrixXcd V(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double im = g(rng), re = g(rng);  // fixed order (gcc's): the same matrix with any compiler
      V(i, j) = cd(re, im);
    }
  Eigen::VectorXcd lam(n);
  for (int k = 0; k < n; ++k) lam(k) = want[static_cast<std::size_t>(k)];
  const Eigen::MatrixXcd A = V * lam.asDiagonal() * V.inverse();
  const double cond = V.norm() * V.inverse().norm();
  const auto e = eig(A);
  const double d = spectrum_distance(e.values, want);
  std::printf("n = %d, cond(V) = %.1f: eigenvalue error %.2e (|A| = %.1f)\n", n, cond, d, A.norm());
  // measured: 5.4e-14 with cond(V) = 140.5, |A| = 109.8 (backward stable: error ~ eps |A| cond(V))
  EXPECT_LT(d, 5e-13);
}

TEST(Eig, CompanionMatrixRoots) {
  // (z - 1)(z + 2)(z - 0.5i)(z + 0.5i)(z - 3) = z^5 + c4 z^4 + ... + c0
  const std::vector<cd> roots{1.0, -2.0, cd(0, 0.5), cd(0, -0.5), 3.0};
  std::vector<cd> c{1.0};  // coefficients, highest first
  for (cd r : roots) {
    std::vector<cd> next(c.size() + 1, 0.0);
    for (std::size_t i = 0; i < c.size(); ++i) {
      next[i] += c[i];
      next[i + 1] -= r * c[i];
    }
    c = next;
  }
  const int n = static_cast<int>(roots.size());
  Eigen::MatrixXcd C = Eigen::MatrixXcd::Zero(n, n);
  for (int j = 0; j < n; ++j) C(0, j) = -c[static_cast<std::size_t>(j) + 1];
  for (int i = 1; i < n; ++i) C(i, i - 1) = 1;
  const double d = spectrum_distance(eig(C, false).values, roots);
  std::printf("companion matrix roots: %.2e\n", d);
  // measured: 3.6e-15
  EXPECT_LT(d, 2e-14);
}

TEST(Eig, GeneralisedPencilWithInfiniteEigenvalues) {
  // A v = lambda B v with B singular: eigenvalues 1, 2 and one infinite.
  Eigen::MatrixXcd A = Eigen::MatrixXcd::Zero(3, 3), B = Eigen::MatrixXcd::Zero(3, 3);
  A.diagonal() << 1.0, 2.0, 3.0;
  B.diagonal() << 1.0, 1.0, 0.0;
  const unsigned seed = 7;
  std::printf("seed %u\n", seed);
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  Eigen::MatrixXcd Q(3, 3), Z(3, 3);  // the same pencil in other coordinates
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Q(i, j) = g(rng), Z(i, j) = g(rng);
  const auto e = eig(Q * A * Z, Q * B * Z, true);
  int infinite = 0;
  double res = 0;
  std::vector<cd> finite;
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(e.values(i).real())) {
      ++infinite;
      continue;
    }
    finite.push_back(e.values(i));
    const Eigen::VectorXcd v = e.right.col(i);
    res = std::max(res, ((Q * A * Z) * v - e.values(i) * (Q * B * Z) * v).norm() / v.norm());
  }
  ASSERT_EQ(infinite, 1);
  ASSERT_EQ(finite.size(), 2u);
  Eigen::VectorXcd f(2);
  f << finite[0], finite[1];
  const double d = spectrum_distance(f, {1.0, 2.0});
  // eig(A, I) = eig(A)
  const auto a = eig(Q, Eigen::MatrixXcd::Identity(3, 3), false), b = eig(Q, false);
  std::vector<cd> bv(b.values.data(), b.values.data() + 3);
  const double di = spectrum_distance(a.values, bv);
  std::printf("finite eigenvalues of the pencil: %.2e, residual %.2e; eig(A, I) vs eig(A): %.2e\n", d, res, di);
  EXPECT_LT(d, 1e-13);    // measured: 1.4e-14
  EXPECT_LT(res, 1e-14);  // measured: 1.3e-15
  EXPECT_LT(di, 5e-15);   // measured: 9.2e-16
}
