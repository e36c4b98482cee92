// hinf_norm (SLICOT AB13DD) against analytic values and against an independent
// method written here and in norms.cpp with Eigen only: a dense logarithmic frequency
// sweep (lower bound) and Hamiltonian-eigenvalue bisection (linf_norm_bisection).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "hinflow/control/interconnect.hpp"
#include "hinflow/control/norms.hpp"
#include "hinflow/control/random.hpp"
#include "hinflow/io/error.hpp"

using namespace hinflow::control;
using Eigen::MatrixXd;

namespace {
// Random stable system with lightly damped modes (sharp peaks are the hard case).
StateSpace rss_stable(int n, int p, int m, std::mt19937_64& rng) { return rss(n, p, m, rng, {0.02, 1.5, 5.0, 0.3}); }
double sweep_max(const StateSpace& g) {
  double best = 0.0;
  for (int k = 0; k <= 4000; ++k) best = std::max(best, sigma_max(g, std::pow(10.0, -3.0 + 6.0 * k / 4000.0)));
  return std::max(best, sigma_max(g, 0.0));
}
}  // namespace

TEST(Norms, FirstOrderLowPass) {
  // G = 3/(s + 2): ||G||_inf = 1.5 at omega = 0.
  const StateSpace g(MatrixXd::Constant(1, 1, -2.0), MatrixXd::Constant(1, 1, 1.0), MatrixXd::Constant(1, 1, 3.0),
                     MatrixXd::Zero(1, 1));
  const auto r = hinf_norm(g);
  EXPECT_TRUE(r.stable);
  EXPECT_NEAR(r.norm, 1.5, 2e-15);  // measured 0 (exact)
  EXPECT_NEAR(r.peak_frequency, 0.0, 1e-14);  // measured 0 (exact)
  EXPECT_NEAR(h2_norm(g), 3.0 / std::sqrt(4.0), 2e-15);  // ||c/(s+a)||_2 = c / sqrt(2a); measured 0
}

TEST(Norms, ResonantSecondOrder) {
  // wn^2 / (s^2 + 2 zeta wn s + wn^2): peak 1/(2 zeta sqrt(1 - zeta^2)) at wn sqrt(1 - 2 zeta^2).
  const double wn = 3.0, zeta = 0.05;
  MatrixXd A(2, 2);
  A << 0, 1, -wn * wn, -2 * zeta * wn;
  const StateSpace g(A, (MatrixXd(2, 1) << 0, 1).finished(), (MatrixXd(1, 2) << wn * wn, 0).finished(),
                     MatrixXd::Zero(1, 1));
  const auto r = hinf_norm(g);
  EXPECT_NEAR(r.norm, 1.0 / (2 * zeta * std::sqrt(1 - zeta * zeta)), 1e-14);  // measured 0 (peak 10.01)
  EXPECT_NEAR(r.peak_frequency, wn * std::sqrt(1 - 2 * zeta * zeta), 5e-15);  // measured 4.4e-16
}

TEST(Norms, RandomStableAgainstBisectionAndSweep) {
  const unsigned long long seed = 424242;
  std::printf("[seed] RandomStableAgainstBisectionAndSweep: %llu\n", seed);
  std::mt19937_64 rng(seed);
  for (int trial = 0; trial < 8; ++trial) {
    const int n = 3 + trial * 3, p = 1 + trial % 3, m = 1 + (trial + 1) % 3;
    const StateSpace g = rss_stable(n, p, m, rng);
    const auto r = hinf_norm(g);
    const auto b = linf_norm_bisection(g, 1e-10);
    const double sw = sweep_max(g);
    std::printf("  trial %d n=%d: AB13DD %.12g @ %.6g, bisection %.12g @ %.6g, sweep %.12g\n", trial, n, r.norm,
                r.peak_frequency, b.norm, b.peak_frequency, sw);
    EXPECT_TRUE(r.stable);
    EXPECT_NEAR(r.norm, b.norm, 1e-8 * b.norm) << "trial " << trial;
    EXPECT_LE(sw, r.norm * (1 + 1e-9)) << "sweep exceeds the norm, trial " << trial;
    EXPECT_GE(sw, r.norm * 0.9) << "trial " << trial;  // a 4000-point sweep comes close
    // The reported peak frequency attains the norm.
    if (std::isfinite(r.peak_frequency)) {
      EXPECT_NEAR(sigma_max(g, r.peak_frequency), r.norm, 5e-12 * r.norm);  // measured 7e-13 (relative)
    }
  }
}

TEST(Norms, UnstableSystemReportsLinfAndNotStable) {
  // G = 1/(s - 1): L-infinity norm 1 (at omega = 0), H-infinity norm infinite.
  const StateSpace g(MatrixXd::Constant(1, 1, 1.0), MatrixXd::Constant(1, 1, 1.0), MatrixXd::Constant(1, 1, 1.0),
                     MatrixXd::Zero(1, 1));
  const auto r = hinf_norm(g);
  EXPECT_FALSE(r.stable);
  EXPECT_NEAR(r.norm, 1.0, 1e-15);  // measured 0 (exact)
  EXPECT_THROW(h2_norm(g), hinflow::InputError);
}

TEST(Norms, H2AgainstFrequencyIntegral) {
  // ||G||_2^2 = (1/pi) int_0^inf ||G(jw)||_F^2 dw, by the trapezoidal rule on w = tan(t).
  std::mt19937_64 rng(7);
  std::printf("[seed] H2AgainstFrequencyIntegral: 7\n");
  StateSpace g = rss_stable(6, 2, 2, rng);
  g.D.setZero();
  const int K = 200000;
  double acc = 0.0;
  for (int k = 1; k < K; ++k) {
    const double t = (M_PI / 2) * k / K, w = std::tan(t), dw = (M_PI / 2) / K / std::pow(std::cos(t), 2);
    acc += g.eval({0.0, w}).squaredNorm() * dw;
  }
  acc += 0.5 * g.eval({0.0, 0.0}).squaredNorm() * (M_PI / 2) / K;
  EXPECT_NEAR(h2_norm(g), std::sqrt(acc / M_PI), 3e-6 * std::sqrt(acc / M_PI));  // quadrature of the integral: measured 3.7e-7 (relative)
}
