// The fast step (StepKernel::Fast: FFTW, BLAS, fused per-line transforms; solver_fast.cpp) against
// the reference step (StepKernel::Reference: the first step kernel, Eigen's FFT), the second
// method of the same discretisation (required: <= 1e-10 relative after 100 steps).
//
// Case: a fringe channel (16 pi + 8 pi, 192 x 33) with an inlet Orr–Sommerfeld mode of finite
// amplitude (1e-2, the nonlinear terms and the fringe forcing act), a moving lower wall driven
// through set_lower_wall every step (a smooth bump with a random amplitude history, seed printed)
// and an implicit wall correction every step (add_wall_correction, as the controllers use it),
// 100 SBDF steps (the first one SBDF1). Compared: psi_hat, zeta_hat^{n-1}, N_hat^{n-1} (the whole
// SBDF2 state) relative to max |psi_hat|.
// Also: the fast step gives BIT-IDENTICAL answers with 1 and 2 threads (fixed partition).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "hinflow/cfd/disturbance.hpp"
#include "hinflow/cfd/solver.hpp"
#include "hinflow/stability/orr_sommerfeld.hpp"

using namespace hinflow;
constexpr double kPi = std::numbers::pi;

namespace {

cfd::ChannelDns::State run(cfd::StepKernel kernel, int threads, unsigned seed, int steps) {
  stability::OrrSommerfeld os(1e4, stability::OrrSommerfeldOptions{80});
  const auto mode = os.spatial_mode_for_alpha_r(1.0);
  cfd::DnsOptions o;
  o.re = 1e4, o.dt = 0.025, o.length = 16 * kPi, o.fringe.length = 8 * kPi, o.nx = 192, o.ny = 33;
  o.kernel = kernel;
  o.threads = threads;
  cfd::ChannelDns dns(o);
  std::vector<cfd::InflowMode> modes{cfd::inflow_mode(mode, dns.y(), 1e-2)};
  dns.set_inflow(modes);
  dns.set_state(cfd::mode_field(dns, modes, 0.0), 0.0);
  std::mt19937 gen(seed);
  std::normal_distribution<double> nd;
  Eigen::VectorXd bump(dns.nx()), wide(dns.nx());
  for (int i = 0; i < dns.nx(); ++i) {
    bump(i) = std::exp(-std::pow(dns.x()(i) - 12.0, 2));
    wide(i) = std::exp(-std::pow((dns.x()(i) - 25.0) / 3.0, 2));
  }
  for (int n = 0; n < steps; ++n) {
    dns.set_lower_wall(1e-3 * nd(gen) * bump);
    dns.step();
    dns.add_wall_correction(1e-4 * nd(gen) * wide);
  }
  EXPECT_TRUE(dns.finite());
  return dns.state();
}

double rel(const Eigen::MatrixXcd& a, const Eigen::MatrixXcd& b, double scale) {
  return (a - b).cwiseAbs().maxCoeff() / scale;
}

}  // namespace

TEST(StepKernel, FastMatchesReferenceAfter100Steps) {
  const unsigned seed = 20260110;
  std::printf("seed %u\n", seed);
  const auto f = run(cfd::StepKernel::Fast, 1, seed, 100), r = run(cfd::StepKernel::Reference, 1, seed, 100);
  const double scale = r.psih.cwiseAbs().maxCoeff();
  const double dp = rel(f.psih, r.psih, scale), dz = rel(f.zetah_prev, r.zetah_prev, r.zetah_prev.cwiseAbs().maxCoeff()),
               dn = rel(f.nh_prev, r.nh_prev, r.nh_prev.cwiseAbs().maxCoeff());
  std::printf("fast vs reference after 100 steps: psi_hat %.3e, zeta_hat^{n-1} %.3e, N_hat^{n-1} %.3e (relative)\n", dp,
              dz, dn);
  EXPECT_GT(scale, 1e-3);  // a finite-amplitude state, not trivially zero
  // Required: <= 1e-10. Measured (this case, deterministic): psi_hat 4.8e-14, zeta_hat 1.6e-13,
  // N_hat 8.7e-12 (the explicit terms are small differences lambda (zeta_in - zeta) in the fringe, so their
  // relative round-off is larger). Each bound sits within 10x of its measured value.
  EXPECT_LT(dp, 3e-13);
  EXPECT_LT(dz, 1e-12);
  EXPECT_LT(dn, 5e-11);
}

TEST(StepKernel, FastIsBitIdenticalForAnyThreadCount) {
  const unsigned seed = 7;
  std::printf("seed %u\n", seed);
  const auto a = run(cfd::StepKernel::Fast, 1, seed, 30), b = run(cfd::StepKernel::Fast, 2, seed, 30);
  EXPECT_EQ((a.psih - b.psih).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((a.nh_prev - b.nh_prev).cwiseAbs().maxCoeff(), 0.0);
}
