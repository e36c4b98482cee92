// Theorem 1 (eq. (24)): data generated from the model set (22) pass, data that
// need ||[D1 D2]|| > 1 fail, the eigenvalue test agrees with the norm test.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <random>

#include "hinflow/control/validation.hpp"
#include "hinflow/io/error.hpp"

using namespace hinflow;
using namespace hinflow::control;
using cd = std::complex<double>;

namespace {

std::vector<double> logspace(double a, double b, int n) {
  std::vector<double> w(n);
  for (int i = 0; i < n; ++i) w[i] = a * std::pow(b / a, static_cast<double>(i) / (n - 1));
  return w;
}

StateSpace siso(double num1, double num0, double den1, double den0) {  // (num1 s + num0)/(den1 s + den0)
  Eigen::MatrixXd A(1, 1), B(1, 1), C(1, 1), D(1, 1);
  A << -den0 / den1;
  B << 1;
  C << (num0 - num1 * den0 / den1) / den1;
  D << num1 / den1;
  return StateSpace(A, B, C, D);
}

StateSpace nominal(int k, int m, unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> g;
  const int n = 6;
  Eigen::MatrixXd A(n, n), B(n, m), C(k, n), D(k, m);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) A(i, j) = g(gen);
    for (int j = 0; j < m; ++j) B(i, j) = g(gen);
    for (int j = 0; j < k; ++j) C(j, i) = g(gen);
  }
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < m; ++j) D(i, j) = 0.1 * g(gen);
  A -= (Eigen::EigenSolver<Eigen::MatrixXd>(A).eigenvalues().real().maxCoeff() + 0.2) * Eigen::MatrixXd::Identity(n, n);
  return StateSpace(A, B, C, D);
}

// Builds data G_i = (M + W1 D1 W2)^{-1}(N + W1 D2 W3) with a Delta_i of norm rho_i.
// aligned: Delta = rho u v^* with v in the range of Z = [-W2 G; W3] (then rho is the
// smallest norm reproducing the data); otherwise Delta is a random matrix scaled to rho.
UncertaintyData perturbed(const std::vector<double>& rho, bool aligned, unsigned seed) {
  std::printf("seed = %u\n", seed);
  const int k = 2, m = 3;
  const StateSpace g0 = nominal(k, m, seed);
  const CoprimeFactors f = normalized_lcf(g0);
  const auto w = logspace(1e-2, 1e2, static_cast<int>(rho.size()));
  FrequencyResponse fr = FrequencyResponse::of(g0, w);
  UncertaintyData d = evaluate_uncertainty_data(fr, f, {StateSpace::gain(Eigen::MatrixXd::Constant(1, 1, 0.3))},
                                                {siso(1, 0.1, 1, 1), siso(2, 0.1, 1, 2)},
                                                {siso(1, 0.5, 0.1, 1)});
  std::mt19937 gen(seed + 1);
  std::normal_distribution<double> nd;
  auto crand = [&](int r, int c) {
    Eigen::MatrixXcd X(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) X(i, j) = cd(nd(gen), nd(gen));
    return X;
  };
  for (std::size_t i = 0; i < w.size(); ++i) {
    const Eigen::MatrixXcd W1 = d.W1[i].asDiagonal(), W2 = d.W2[i].asDiagonal(), W3 = d.W3[i].asDiagonal();
    Eigen::MatrixXcd Delta;
    if (aligned) {
      // Exact construction: keep M_i and the weights, take G_i = nominal + random, choose
      // Delta = rho u v^* with v = Z q / ||Z q|| in range(Z), Z = [-W2 G; W3], and set the
      // right factor's value N_i = M_i G_i - W1 Delta Z so that (23) holds exactly. Then
      // rho is the smallest ||Delta|| reproducing G_i (Theorem 1 is a per-frequency test).
      Eigen::VectorXcd u = crand(k, 1), q = crand(m, 1);
      u.normalize();
      const Eigen::MatrixXcd G = fr.data[i] + 0.3 * crand(k, m);
      Eigen::MatrixXcd Z(k + m, m);
      Z << -W2 * G, W3;
      Eigen::VectorXcd v = Z * q;
      v.normalize();
      Delta = rho[i] * u * v.adjoint();
      d.G[i] = G;
      d.N[i] = d.M[i] * G - W1 * Delta * Z;
    } else {
      Delta = crand(k, k + m);
      Delta *= rho[i] / Eigen::JacobiSVD<Eigen::MatrixXcd>(Delta).singularValues()(0);
      d.G[i] = (d.M[i] + W1 * Delta.leftCols(k) * W2).partialPivLu().solve(d.N[i] + W1 * Delta.rightCols(m) * W3);
    }
  }
  return d;
}

}  // namespace

TEST(Validation, ExactModelIsConsistent) {
  const unsigned seed = 21u;
  UncertaintyData d = perturbed(std::vector<double>(64, 0.0), false, seed);
  const ConsistencyResult r = validate_consistency(d);
  EXPECT_TRUE(r.all_consistent);
  EXPECT_LT(r.worst_norm_ratio, 2e-14);  // measured 2.0e-15
}

TEST(Validation, PerturbationBelowOnePasses) {
  std::vector<double> rho(320);
  std::mt19937 gen(31u);
  std::uniform_real_distribution<double> u(0.0, 0.99);
  for (double& x : rho) x = u(gen);
  const ConsistencyResult r = validate_consistency(perturbed(rho, false, 31u));
  std::printf("random Delta, ||Delta|| < 0.99: worst norm ratio %.4f, margin %.4f\n", r.worst_norm_ratio, r.margin);
  EXPECT_TRUE(r.all_consistent);
  EXPECT_LE(r.worst_norm_ratio, 0.99 + 1e-9);  // the minimal Delta is no larger than the one used
  for (std::size_t i = 0; i < rho.size(); ++i) EXPECT_LE(r.norm_ratio[i], rho[i] * (1 + 1e-9) + 1e-12);
}

TEST(Validation, AlignedPerturbationAboveOneFails) {
  // rho alternates 0.9 and 1.1; with Delta aligned to range(Z) the minimal norm is rho.
  std::vector<double> rho(40);
  for (std::size_t i = 0; i < rho.size(); ++i) rho[i] = i % 2 ? 1.1 : 0.9;
  const ConsistencyResult r = validate_consistency(perturbed(rho, true, 41u));
  double err = 0;
  for (std::size_t i = 0; i < rho.size(); ++i) {
    err = std::max(err, std::abs(r.norm_ratio[i] - rho[i]));
    EXPECT_EQ(r.consistent[i], rho[i] < 1.0) << "omega = " << r.omega[i];
    EXPECT_EQ(r.min_eigenvalue[i] >= 0.0, rho[i] < 1.0);
  }
  std::printf("aligned Delta: max |norm ratio - ||Delta||| = %.3e, margin %.4f\n", err, r.margin);
  EXPECT_LT(err, 1e-14);  // measured 1.1e-15
  EXPECT_FALSE(r.all_consistent);
  EXPECT_NEAR(r.margin, -0.1, 1e-14);  // measured 1.2e-15
}

TEST(Validation, EigenvalueTestAgreesWithNormTest) {
  std::vector<double> rho(200);
  std::mt19937 gen(51u);
  std::uniform_real_distribution<double> u(0.3, 3.0);
  for (double& x : rho) x = u(gen);
  const ConsistencyResult r = validate_consistency(perturbed(rho, false, 51u));
  int agree = 0, tested = 0;
  for (std::size_t i = 0; i < rho.size(); ++i) {
    if (std::abs(r.norm_ratio[i] - 1.0) < 1e-6) continue;
    ++tested;
    agree += (r.norm_ratio[i] <= 1.0) == r.consistent[i];
  }
  std::printf("eigenvalue vs norm test agree at %d of %d frequencies\n", agree, tested);
  EXPECT_EQ(agree, tested);
  EXPECT_GT(tested, 150);
}

TEST(Validation, ScalarMatrixAnalytic) {
  // k = m = 1: Lambda = [[a, conj c], [c, b]], lambda_min = (a+b)/2 - sqrt(((a-b)/2)^2 + |c|^2).
  UncertaintyData d;
  d.omega = {1.0};
  d.G = {Eigen::MatrixXcd::Constant(1, 1, cd(0.5, -0.2))};
  d.M = {Eigen::MatrixXcd::Constant(1, 1, cd(1.1, 0.3))};
  d.N = {Eigen::MatrixXcd::Constant(1, 1, cd(0.4, 0.1))};
  d.W1 = {Eigen::VectorXcd::Constant(1, cd(0.2, 0.0))};
  d.W2 = {Eigen::VectorXcd::Constant(1, cd(0.7, 0.7))};
  d.W3 = {Eigen::VectorXcd::Constant(1, cd(0.1, -0.3))};
  const cd g = d.G[0](0, 0), c = d.M[0](0, 0) * g - d.N[0](0, 0);
  const double a = std::norm(d.W3[0](0)) + std::norm(g) * std::norm(d.W2[0](0)), b = std::norm(d.W1[0](0));
  const double lmin = 0.5 * (a + b) - std::sqrt(0.25 * (a - b) * (a - b) + std::norm(c));
  const ConsistencyResult r = validate_consistency(d);
  EXPECT_NEAR(r.min_eigenvalue[0], lmin, 4e-16);  // measured 4.2e-17
  EXPECT_NEAR(r.norm_ratio[0], std::abs(c) / (std::abs(d.W1[0](0)) * std::sqrt(a)), 1e-15);  // measured 0 (exact)
  EXPECT_EQ(r.consistent[0], lmin >= 0);
}

TEST(Validation, BadInputIsReported) {
  UncertaintyData d = perturbed(std::vector<double>(8, 0.5), false, 61u);
  d.W3[3] = Eigen::VectorXcd::Ones(2);
  try {
    validate_consistency(d);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("W3 at omega[3]"), std::string::npos) << e.what();
  }
}
