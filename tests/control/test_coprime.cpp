// Riccati solver and normalised left-coprime factors: analytic answers, a second
// (eigenvector) method, and the defining properties M M~ + N N~ = I, M^{-1} N = G.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <random>

#include "hinflow/control/coprime.hpp"
#include "hinflow/control/riccati.hpp"
#include "hinflow/io/error.hpp"

using namespace hinflow;
using namespace hinflow::control;
using cd = std::complex<double>;

namespace {

StateSpace random_model(int n, int p, int m, bool stable, unsigned seed) {
  std::printf("seed = %u\n", seed);
  std::mt19937 gen(seed);
  std::normal_distribution<double> g;
  auto rnd = [&](int r, int c) {
    Eigen::MatrixXd X(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) X(i, j) = g(gen);
    return X;
  };
  Eigen::MatrixXd A = rnd(n, n);
  if (stable) {
    const double shift = Eigen::EigenSolver<Eigen::MatrixXd>(A).eigenvalues().real().maxCoeff() + 0.3;
    A -= shift * Eigen::MatrixXd::Identity(n, n);
  } else {
    A += 0.5 * Eigen::MatrixXd::Identity(n, n);  // random A, shifted: several unstable modes
  }
  return StateSpace(A, rnd(n, m), rnd(p, n), 0.5 * rnd(p, m));
}

std::vector<double> logspace(double a, double b, int n) {
  std::vector<double> w(n);
  for (int i = 0; i < n; ++i) w[i] = a * std::pow(b / a, static_cast<double>(i) / (n - 1));
  return w;
}

void check_factors(const StateSpace& G) {
  const CoprimeFactors f = normalized_lcf(G);
  const int p = G.outputs();
  if (G.states() > 0) {
    const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(f.M.A).eigenvalues();
    EXPECT_LT(ev.real().maxCoeff(), 0.0) << "M, N not stable";
  }
  EXPECT_EQ(f.M.A, f.N.A);
  double e_norm = 0, e_g = 0;
  for (double w : logspace(1e-3, 1e3, 200)) {
    const cd s(0, w);
    const Eigen::MatrixXcd M = f.M.eval(s), N = f.N.eval(s), g = G.eval(s);
    e_norm = std::max(e_norm, (M * M.adjoint() + N * N.adjoint() - Eigen::MatrixXcd::Identity(p, p)).norm());
    e_g = std::max(e_g, (M.partialPivLu().solve(N) - g).norm() / g.norm());
  }
  std::printf("states %d: max ||M M* + N N* - I|| = %.3e, max ||M^-1 N - G||/||G|| = %.3e, Riccati residual %.3e\n",
              G.states(), e_norm, e_g, f.riccati_residual);
  EXPECT_LT(e_norm, 3e-12);  // measured at most 4.3e-13
  EXPECT_LT(e_g, 2e-13);  // measured at most 2.1e-14
  EXPECT_LT(f.riccati_residual, 2e-13);  // measured at most 2.7e-14
}

}  // namespace

TEST(Riccati, ScalarAnalytic) {
  // 2 a x - g x^2 + q = 0 with a = 1, g = 1, q = 1: x = 1 + sqrt 2, closed loop -sqrt 2.
  Eigen::MatrixXd a(1, 1), g(1, 1), q(1, 1);
  a << 1;
  g << 1;
  q << 1;
  const CareResult r = solve_care(a, g, q);
  EXPECT_NEAR(r.X(0, 0), 1 + std::sqrt(2.0), 2e-15);  // measured 4.4e-16
  EXPECT_NEAR(r.closed_loop(0).real(), -std::sqrt(2.0), 2e-15);  // measured 0 (exact)
}

TEST(Riccati, AgreesWithHamiltonianEigenvectors) {
  // Second method: X = U21 U11^{-1} from the stable eigenvectors of [[A, -G], [-Q, -A^T]].
  const unsigned seed = 777u;
  std::printf("seed = %u\n", seed);
  std::mt19937 gen(seed);
  std::normal_distribution<double> nd;
  const int n = 6;
  Eigen::MatrixXd A(n, n), B(n, 2), E(3, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) A(i, j) = nd(gen);
    for (int j = 0; j < 2; ++j) B(i, j) = nd(gen);
    for (int j = 0; j < 3; ++j) E(j, i) = nd(gen);
  }
  const Eigen::MatrixXd G = B * B.transpose(), Q = E.transpose() * E;
  const CareResult r = solve_care(A, G, Q);
  Eigen::MatrixXd H(2 * n, 2 * n);
  H << A, -G, -Q, -A.transpose();
  Eigen::ComplexEigenSolver<Eigen::MatrixXd> es(H);
  Eigen::MatrixXcd U(2 * n, n);
  int c = 0;
  for (int i = 0; i < 2 * n; ++i)
    if (es.eigenvalues()(i).real() < 0) U.col(c++) = es.eigenvectors().col(i);
  ASSERT_EQ(c, n);
  const Eigen::MatrixXcd X2 = U.bottomRows(n) * U.topRows(n).inverse();
  const double diff = (X2 - r.X.cast<cd>()).norm() / r.X.norm();
  std::printf("SB02MD vs eigenvector method: relative difference %.3e, residual %.3e\n", diff, r.residual);
  EXPECT_LT(diff, 1e-13);  // measured 9.7e-15
  EXPECT_LT(r.residual, 3e-14);  // measured 3.8e-15
}

TEST(Riccati, NoStabilisingSolutionIsReported) {
  // undamped oscillator, no input, no output: Hamiltonian eigenvalues on the axis
  Eigen::MatrixXd A(2, 2);
  A << 0, 1, -1, 0;
  EXPECT_THROW(solve_care(A, Eigen::MatrixXd::Zero(2, 2), Eigen::MatrixXd::Zero(2, 2)), NumericalError);
}

TEST(Coprime, FirstOrderAnalytic) {
  // G = 1/(s + a): M = (s + a)/(s + b), N = 1/(s + b), b = sqrt(a^2 + 1).
  const double a = 0.7, b = std::sqrt(a * a + 1);
  Eigen::MatrixXd A(1, 1), B(1, 1), C(1, 1), D(1, 1);
  A << -a;
  B << 1;
  C << 1;
  D << 0;
  const CoprimeFactors f = normalized_lcf(StateSpace(A, B, C, D));
  for (double w : {0.0, 0.1, 1.0, 10.0}) {
    const cd s(0, w);
    EXPECT_LT(std::abs(f.M.eval(s)(0, 0) - (s + a) / (s + b)), 1e-15);  // measured at most 1.1e-16
    EXPECT_LT(std::abs(f.N.eval(s)(0, 0) - 1.0 / (s + b)), 1e-15);  // measured 0 (exact)
  }
  EXPECT_NEAR(f.Y(0, 0), -a + b, 1e-15);  // measured 0 (exact)
}

TEST(Coprime, StableMimoWithFeedthrough) { check_factors(random_model(8, 3, 2, true, 11u)); }
TEST(Coprime, UnstableMimo) { check_factors(random_model(7, 2, 3, false, 12u)); }
TEST(Coprime, StaticGain) { check_factors(StateSpace::gain(Eigen::MatrixXd::Ones(2, 3))); }

TEST(Coprime, UndetectableImaginaryModeIsReported) {
  Eigen::MatrixXd A(2, 2), B = Eigen::MatrixXd::Zero(2, 1), C = Eigen::MatrixXd::Zero(1, 2), D(1, 1);
  A << 0, 1, -1, 0;
  D << 1;
  try {
    normalized_lcf(StateSpace(A, B, C, D));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("normalized_lcf"), std::string::npos);
  }
}
