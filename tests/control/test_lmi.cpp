// LMI minimisation of the scalings S1, S2, S3: analytic scalar optima, feasibility
// and optimality of a MIMO solution, infeasible data reported.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <random>

#include "hinflow/control/fit.hpp"
#include "hinflow/control/lmi.hpp"
#include "hinflow/io/error.hpp"

using namespace hinflow;
using namespace hinflow::control;
using cd = std::complex<double>;

namespace {

// Scalar (k = m = 1) data: M = 1, G = g, N = g - e, constant W1' = w1, W2', W3' random.
UncertaintyData scalar_data(int K, unsigned seed) {
  std::printf("seed = %u\n", seed);
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(0.2, 1.0), ph(-M_PI, M_PI);
  UncertaintyData d;
  for (int i = 0; i < K; ++i) {
    d.omega.push_back(0.01 * std::pow(1e4, static_cast<double>(i) / (K - 1)));
    const cd g = std::polar(u(gen), ph(gen)), e = std::polar(u(gen), ph(gen));
    d.G.push_back(Eigen::MatrixXcd::Constant(1, 1, g));
    d.M.push_back(Eigen::MatrixXcd::Constant(1, 1, cd(1.0, 0.0)));
    d.N.push_back(Eigen::MatrixXcd::Constant(1, 1, g - e));
    d.W1.push_back(Eigen::VectorXcd::Constant(1, cd(2.0, 0.0)));
    d.W2.push_back(Eigen::VectorXcd::Constant(1, std::polar(u(gen), ph(gen))));
    d.W3.push_back(Eigen::VectorXcd::Constant(1, std::polar(u(gen), ph(gen))));
  }
  return d;
}

double ratio1(const UncertaintyData& d, int i) {  // |E|^2 / (|w1|^2 (|w3|^2 + |g|^2 |w2|^2))
  const cd g = d.G[i](0, 0), e = d.M[i](0, 0) * g - d.N[i](0, 0);
  return std::norm(e) / (std::norm(d.W1[i](0)) * (std::norm(d.W3[i](0)) + std::norm(g) * std::norm(d.W2[i](0))));
}

std::vector<double> logspace(double a, double b, int n) {
  std::vector<double> w(n);
  for (int i = 0; i < n; ++i) w[i] = a * std::pow(b / a, static_cast<double>(i) / (n - 1));
  return w;
}

// MIMO data consistent with (22) at the primed weights: G from a perturbed
// per-frequency factor pair with ||[D1 D2]|| <= 0.8.
UncertaintyData mimo_data(int k, int m, int K, unsigned seed) {
  std::printf("seed = %u\n", seed);
  std::mt19937 gen(seed);
  std::normal_distribution<double> nd;
  std::uniform_real_distribution<double> u(0.0, 0.8);
  auto crand = [&](int r, int c) {
    Eigen::MatrixXcd X(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) X(i, j) = cd(nd(gen), nd(gen));
    return X;
  };
  UncertaintyData d;
  d.omega = logspace(1e-2, 10, K);
  for (int i = 0; i < K; ++i) {
    const Eigen::MatrixXcd M = Eigen::MatrixXcd::Identity(k, k) + 0.3 * crand(k, k), N = crand(k, m);
    Eigen::VectorXcd w1(k), w2(k), w3(m);
    for (int l = 0; l < k; ++l) {
      w1(l) = 0.5 + 0.2 * l;
      w2(l) = cd(1.0 + 0.3 * l, 0.2) / (1.0 + d.omega[i]);
    }
    for (int l = 0; l < m; ++l) w3(l) = cd(0.5 + 0.1 * l, -0.1) * (0.2 + d.omega[i]);
    Eigen::MatrixXcd Delta = crand(k, k + m);
    Delta *= u(gen) / Eigen::JacobiSVD<Eigen::MatrixXcd>(Delta).singularValues()(0);
    d.G.push_back((M + w1.asDiagonal() * Delta.leftCols(k) * w2.asDiagonal())
                      .partialPivLu()
                      .solve(N + w1.asDiagonal() * Delta.rightCols(m) * w3.asDiagonal()));
    d.M.push_back(M);
    d.N.push_back(N);
    d.W1.push_back(w1);
    d.W2.push_back(w2);
    d.W3.push_back(w3);
  }
  return d;
}

ScalingResult uniform(const UncertaintyData& d, double t) {
  ScalingResult s;
  s.S1 = Eigen::VectorXd::Constant(d.outputs(), t);
  s.S2 = Eigen::VectorXd::Constant(d.outputs(), t);
  s.S3 = Eigen::VectorXd::Constant(d.inputs(), t);
  s.Q1 = s.S1.cwiseSqrt();
  s.Q2 = s.S2.cwiseSqrt();
  s.Q3 = s.S3.cwiseSqrt();
  return s;
}

}  // namespace

TEST(Lmi, ScalarS1OptimumIsMaxRatio) {
  // alpha = (1, 0, 0): s2 = s3 = 1 at the optimum and s1* = max_i ratio_i.
  UncertaintyData d = scalar_data(80, 101u);
  double mx = 0;
  for (int i = 0; i < 80; ++i) mx = std::max(mx, ratio1(d, i));
  for (auto& w : d.W1) w *= std::sqrt(mx / 0.37);  // put the optimum at s1* = 0.37
  int imax = 0;
  for (int i = 0; i < 80; ++i)
    if (ratio1(d, i) > ratio1(d, imax)) imax = i;
  const double s1 = ratio1(d, imax);
  const ScalingResult r = minimize_scalings(d, {1.0, 0.0, 0.0});
  std::printf("%s\ns1 = %.12f (analytic %.12f), s2 = %.9f, s3 = %.9f, binding:", r.solver_status.c_str(), r.S1(0),
              s1, r.S2(0), r.S3(0));
  for (int i : r.binding_frequencies) std::printf(" %d", i);
  std::printf(" (analytic %d)\n", imax);
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.S1(0), s1, 2e-11);  // DSDP to its stopping accuracy: measured 1.7e-12
  EXPECT_NEAR(r.cost, s1, 2e-11);  // measured 1.7e-12
  ASSERT_EQ(r.binding_frequencies.size(), 1u);
  EXPECT_EQ(r.binding_frequencies[0], imax);
  EXPECT_GE(r.worst_min_eigenvalue, -1e-9);
}

TEST(Lmi, ScalarS3OptimumIsMaxResidual) {
  // alpha = (0, 0, 1): s1 = s2 = 1 and s3* = max_i (|E|^2/|w1|^2 - |g|^2|w2|^2)/|w3|^2.
  UncertaintyData d = scalar_data(60, 202u);
  auto s3of = [&](int i) {
    const cd g = d.G[i](0, 0), e = d.M[i](0, 0) * g - d.N[i](0, 0);
    return (std::norm(e) / std::norm(d.W1[i](0)) - std::norm(g) * std::norm(d.W2[i](0))) / std::norm(d.W3[i](0));
  };
  double mx = -1e300;
  for (int i = 0; i < 60; ++i) mx = std::max(mx, s3of(i));
  ASSERT_GT(mx, 0.0);
  for (auto& w : d.W3) w *= std::sqrt(mx / 0.5);  // optimum at s3* = 0.5
  double s3 = -1e300;
  for (int i = 0; i < 60; ++i) s3 = std::max(s3, s3of(i));
  const ScalingResult r = minimize_scalings(d, {0.0, 0.0, 1.0});
  std::printf("%s\ns3 = %.12f (analytic %.12f)\n", r.solver_status.c_str(), r.S3(0), s3);
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.S3(0), s3, 1e-10);  // measured 1.0e-11
}

TEST(Lmi, MimoSolutionFeasibleAndLocallyOptimal) {
  const int k = 2, m = 3, K = 120;
  const UncertaintyData d = mimo_data(k, m, K, 303u);
  const ScalingResult r = minimize_scalings(d, {1.0, 1.0, 1.0});
  std::printf("%s\ncost %.8f, S1 = [%g %g], S2 = [%g %g], S3 = [%g %g %g], %zu binding, worst min eig %.2e\n",
              r.solver_status.c_str(), r.cost, r.S1(0), r.S1(1), r.S2(0), r.S2(1), r.S3(0), r.S3(1), r.S3(2),
              r.binding_frequencies.size(), r.worst_min_eigenvalue);
  EXPECT_TRUE(r.converged);
  EXPECT_GE(r.worst_min_eigenvalue, -1e-9);
  EXPECT_FALSE(r.binding_frequencies.empty());
  // every constraint holds, checked independently by Theorem 1 on the scaled weights
  EXPECT_TRUE(validate_consistency(apply_scalings(d, r), ConsistencyOptions{1e-9}).all_consistent);
  // no worse than the best uniform scaling S = t I (bisection on t)
  double lo = 0, hi = 1;
  for (int it = 0; it < 60; ++it) {
    const double t = 0.5 * (lo + hi);
    (validate_consistency(apply_scalings(d, uniform(d, t))).all_consistent ? hi : lo) = t;
  }
  std::printf("best uniform scaling t = %.6f, cost %.6f\n", hi, hi * (2 * k + m));
  EXPECT_LE(r.cost, hi * (2 * k + m) + 1e-6);
  // local optimality: lowering any single entry by 1e-4 (relative) breaks a constraint
  for (int v = 0; v < 2 * k + m; ++v) {
    ScalingResult s = r;
    Eigen::VectorXd& S = v < k ? s.S1 : (v < 2 * k ? s.S2 : s.S3);
    const int j = v < k ? v : (v < 2 * k ? v - k : v - 2 * k);
    if (S(j) < 1e-5) continue;  // at the lower bound
    S(j) *= 1 - 1e-4;
    s.Q1 = s.S1.cwiseSqrt();
    s.Q2 = s.S2.cwiseSqrt();
    s.Q3 = s.S3.cwiseSqrt();
    EXPECT_FALSE(validate_consistency(apply_scalings(d, s), ConsistencyOptions{0.0}).all_consistent)
        << "variable " << v << " can be lowered";
  }
}

TEST(Lmi, PaperSizeProblem) {
  // 320 frequencies, k = m = 4 (blocks of real size 16), as in the paper; prints the time.
  const UncertaintyData d = mimo_data(4, 4, 320, 404u);
  const auto t0 = std::chrono::steady_clock::now();
  const ScalingResult r = minimize_scalings(d, {1.0, 1.0, 1.0});
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%s\n320 x 16 blocks, 12 variables: cost %.6f, %zu binding frequencies, %.2f s\n",
              r.solver_status.c_str(), r.cost, r.binding_frequencies.size(), sec);
  EXPECT_TRUE(r.converged);
  EXPECT_GE(r.worst_min_eigenvalue, -1e-9);
}

TEST(Lmi, InfeasibleDataNameTheFrequency) {
  UncertaintyData d = mimo_data(2, 2, 40, 505u);
  d.W1[17] *= 1e-3;
  d.W1[25] *= 1e-3;
  try {
    minimize_scalings(d, {1.0, 1.0, 1.0});
    FAIL() << "no error";
  } catch (const InputError& e) {
    std::printf("%s\n", e.what());
    EXPECT_NE(std::string(e.what()).find("omega[17]"), std::string::npos);
  }
  EXPECT_THROW(minimize_scalings(mimo_data(2, 2, 10, 506u), {-1.0, 1.0, 1.0}), InputError);
}

TEST(Lmi, EndToEndFitFactorValidateScale) {
  // "True" plant e^{-s}/(s + 1), a 6th-order fit, its normalised left-coprime factors,
  // primed weights W1' = 1e-3, W2' = W3' = 1: the data must be consistent, and the
  // minimised S1 (alpha = (1, 0, 0)) must equal the analytic scalar optimum
  // max_i |MG - N|^2 / (|w1'|^2 (|w3'|^2 + |G|^2 |w2'|^2)).
  const auto w = logspace(1e-2, 10.0, 160);
  std::vector<std::complex<double>> g;
  for (double x : w) g.push_back(std::exp(cd(0, -x)) / (cd(0, x) + 1.0));
  const RowFit fit = fit_siso(w, g, std::vector<double>(w.size(), 1.0), 6, 1e-2, 10.0);
  FrequencyResponse fr;
  fr.omega = w;
  for (const cd& v : g) fr.data.push_back(Eigen::MatrixXcd::Constant(1, 1, v));
  const CoprimeFactors f = normalized_lcf(fit.model);
  const StateSpace one = StateSpace::gain(Eigen::MatrixXd::Ones(1, 1));
  const StateSpace w1 = StateSpace::gain(Eigen::MatrixXd::Constant(1, 1, 1e-3));
  const UncertaintyData d = evaluate_uncertainty_data(fr, f, {w1}, {one}, {one});
  const ConsistencyResult c = validate_consistency(d);
  EXPECT_TRUE(c.all_consistent);
  const ScalingResult r = minimize_scalings(d, {1.0, 0.0, 0.0});
  double s1 = 0;
  for (int i = 0; i < static_cast<int>(w.size()); ++i) s1 = std::max(s1, ratio1(d, i));
  std::printf("fit error %.3e; worst norm ratio at the primed weights %.3e; S1 = %.10f (analytic %.10f); %s\n",
              fit.relative_error, c.worst_norm_ratio, r.S1(0), std::max(s1, 1e-6), r.solver_status.c_str());
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.S1(0), std::max(s1, 1e-6), 2e-11);  // measured 2.1e-12
  EXPECT_TRUE(validate_consistency(apply_scalings(d, r), ConsistencyOptions{1e-9}).all_consistent);
}

TEST(Lmi, BadlyScaledWeightsConverge) {
  // Weights spanning many decades, like the paper's band-stop W3 = 5.12e5 W4^{-3}:
  // W3' grows to 1e6 away from [0.15, 0.3], W2' is 1e-3 there. The Jacobi scaling of
  // each block must keep DSDP converging to a feasible point.
  UncertaintyData d = mimo_data(3, 3, 200, 606u);
  for (std::size_t i = 0; i < d.omega.size(); ++i) {
    const double x = d.omega[i], band = (x > 0.15 && x < 0.3) ? 1.0 : 0.0;
    const double grow = std::pow(std::abs(std::log10(x / 0.22)) + 1.0, 10.0);  // 1 ... ~1e5
    d.W3[i] *= band ? 1.0 : 10.0 * grow;
    d.W2[i] *= band ? 1.0 : 1e-3;
  }
  ASSERT_TRUE(validate_consistency(d).all_consistent);
  const ScalingResult r = minimize_scalings(d, {1.0, 1.0, 1.0});
  std::printf("%s\ncost %.6f, S3 = [%g %g %g], worst min eig %.2e, %zu binding\n", r.solver_status.c_str(), r.cost,
              r.S3(0), r.S3(1), r.S3(2), r.worst_min_eigenvalue, r.binding_frequencies.size());
  EXPECT_TRUE(r.converged);
  EXPECT_GE(r.worst_min_eigenvalue, -1e-9);
  EXPECT_FALSE(r.binding_frequencies.empty());
}
