// Model reduction: Hankel singular values against an independent Gramian computation
// (Kronecker-product Lyapunov solves with Eigen), and the H-infinity error ||G - G_r||
// (AB13DD and the Eigen Hamiltonian bisection) against the theoretical bounds:
//   Hankel-norm:  sigma_{r+1} <= err <= 2 sum_{i>r} sigma_i
//   balanced:     sigma_{r+1} <= err <= 2 sum_{i>r} sigma_i
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "hinflow/control/interconnect.hpp"
#include "hinflow/control/norms.hpp"
#include "hinflow/control/random.hpp"
#include "hinflow/control/reduce.hpp"
#include "hinflow/io/error.hpp"

using namespace hinflow::control;
using Eigen::MatrixXd;

namespace {
StateSpace rss_stable(int n, int p, int m, std::mt19937_64& rng) { return rss(n, p, m, rng, {0.05, 2.0, 4.0, 1.0}); }
MatrixXd kron(const MatrixXd& P, const MatrixXd& Q) {
  MatrixXd K(P.rows() * Q.rows(), P.cols() * Q.cols());
  for (int i = 0; i < P.rows(); ++i)
    for (int j = 0; j < P.cols(); ++j) K.block(i * Q.rows(), j * Q.cols(), Q.rows(), Q.cols()) = P(i, j) * Q;
  return K;
}
// A X + X A' + Q = 0 via vec(A X + X A') = (I kron A + A kron I) vec(X) (small n only).
MatrixXd lyap(const MatrixXd& A, const MatrixXd& Q) {
  const int n = A.rows();
  const MatrixXd I = MatrixXd::Identity(n, n);
  const MatrixXd K = kron(I, A) + kron(A, I);
  const Eigen::VectorXd x = K.partialPivLu().solve(-Eigen::Map<const Eigen::VectorXd>(Q.data(), n * n));
  const MatrixXd X = Eigen::Map<const MatrixXd>(x.data(), n, n);
  return 0.5 * (X + X.transpose());
}
Eigen::VectorXd hsv_reference(const StateSpace& g) {
  const MatrixXd P = lyap(g.A, g.B * g.B.transpose()), Q = lyap(g.A.transpose(), g.C.transpose() * g.C);
  Eigen::EigenSolver<MatrixXd> es(P * Q);
  Eigen::VectorXd s = es.eigenvalues().real().cwiseMax(0.0).cwiseSqrt();
  std::sort(s.data(), s.data() + s.size(), std::greater<double>());
  return s;
}
double err_norm(const StateSpace& g, const StateSpace& gr) {
  StateSpace neg = gr;
  neg.C = -neg.C;
  neg.D = -neg.D;
  return hinf_norm(parallel(g, neg)).norm;
}
}  // namespace

TEST(Reduce, HankelSingularValuesMatchGramians) {
  std::mt19937_64 rng(11);
  std::printf("[seed] HankelSingularValuesMatchGramians: 11\n");
  const StateSpace g = rss_stable(12, 2, 3, rng);
  const auto r = hankel_reduction(g, 5);
  const Eigen::VectorXd ref = hsv_reference(g);
  ASSERT_EQ(r.hankel_singular_values.size(), 12);
  for (int i = 0; i < 12; ++i) EXPECT_NEAR(r.hankel_singular_values(i), ref(i), 5e-14 * ref(0)) << i;  // measured at most 6.7e-15 ref(0)
  const auto b = balanced_truncation(g, 5);
  for (int i = 0; i < 12; ++i) EXPECT_NEAR(b.hankel_singular_values(i), ref(i), 5e-14 * ref(0)) << i;  // measured at most 6.7e-15 ref(0)
}

TEST(Reduce, ErrorWithinTheoreticalBounds) {
  const unsigned long long seed = 31415;
  std::printf("[seed] ErrorWithinTheoreticalBounds: %llu\n", seed);
  std::mt19937_64 rng(seed);
  for (int trial = 0; trial < 4; ++trial) {
    const int n = 10 + 4 * trial, r = 2 + 2 * trial;
    const StateSpace g = rss_stable(n, 1 + trial % 2, 2, rng);
    for (int method = 0; method < 2; ++method) {
      const ReductionResult red = method == 0 ? hankel_reduction(g, r) : balanced_truncation(g, r);
      ASSERT_EQ(red.model.states(), r);
      EXPECT_TRUE(is_stable(red.model));
      const Eigen::VectorXd& s = red.hankel_singular_values;
      const double lower = s(r), upper = 2.0 * s.tail(n - r).sum();
      const double e = err_norm(g, red.model);
      StateSpace neg = red.model;
      neg.C = -neg.C;
      neg.D = -neg.D;
      const double e2 = linf_norm_bisection(parallel(g, neg), 1e-9).norm;
      std::printf("  %s trial %d n=%d r=%d: sigma_{r+1} = %.6g <= err = %.6g (bisection %.6g) <= %.6g\n",
                  method == 0 ? "hankel  " : "balanced", trial, n, r, lower, e, e2, upper);
      EXPECT_NEAR(e, e2, 1e-7 * e);  // measured at most 5.0e-10 (absolute; e >= 0.043)
      EXPECT_GE(e, lower * (1 - 1e-7));
      EXPECT_LE(e, upper * (1 + 1e-7));
      EXPECT_NEAR(red.error_bound, upper, 1e-15 * upper);  // measured 0 (exact)
      EXPECT_NEAR(red.error_lower_bound, lower, 1e-15 * lower);  // measured 0 (exact)
    }
  }
}

TEST(Reduce, UnstablePartIsKept) {
  std::mt19937_64 rng(5);
  std::printf("[seed] UnstablePartIsKept: 5\n");
  const StateSpace gs = rss_stable(10, 2, 2, rng);
  MatrixXd Au(2, 2);
  Au << 0.5, 1.0, -1.0, 0.5;  // unstable pair 0.5 +- j
  const MatrixXd Cu = randn(2, 2, rng), Bu = randn(2, 2, rng);  // drawn in a fixed order (C first, as gcc did)
  const StateSpace gu(Au, Bu, Cu, MatrixXd::Zero(2, 2));
  const StateSpace g = parallel(gs, gu);
  for (int method = 0; method < 2; ++method) {
    const ReductionResult red = method == 0 ? hankel_reduction(g, 6) : balanced_truncation(g, 6);
    EXPECT_EQ(red.unstable_order, 2);
    ASSERT_EQ(red.model.states(), 6);
    // The two unstable poles survive exactly.
    const auto p = poles(red.model);
    int found = 0;
    for (int i = 0; i < p.size(); ++i)
      if (std::abs(p[i] - std::complex<double>(0.5, 1.0)) < 1e-8 || std::abs(p[i] - std::complex<double>(0.5, -1.0)) < 1e-8)
        ++found;
    EXPECT_EQ(found, 2);
    // Error bounds with the stable part's singular values (r_s = 4).
    const Eigen::VectorXd& s = red.hankel_singular_values;
    ASSERT_EQ(s.size(), 10);
    const double e = err_norm(g, red.model);
    std::printf("  %s: %.6g <= err %.6g <= %.6g\n", method == 0 ? "hankel" : "balanced", s(4), e, 2 * s.tail(6).sum());
    EXPECT_GE(e, s(4) * (1 - 1e-7));
    EXPECT_LE(e, 2.0 * s.tail(6).sum() * (1 + 1e-7));
  }
  EXPECT_THROW(hankel_reduction(g, 1), hinflow::InputError);
  EXPECT_THROW(balanced_truncation(g, 11 + 2), hinflow::InputError);
}
