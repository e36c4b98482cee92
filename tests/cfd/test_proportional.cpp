// The stability of the proportional law (33) , checked by two independent methods.
//
// 1. The printed sign (k > 0: suction where the shear perturbation is positive), net mass flux,
//    sharp window [9 pi, 17 pi]: unstable above k* ~ 0.0012 through a mode at the downstream end of
//    the window. Its growth rate in the DNS (linearised closed loop from noise,
//    cfd::proportional_loop_growth, 384 x 33) and the rightmost eigenvalue of the linear channel model
//    closed with the same law (channel::proportional_loop_eigenvalues: finite differences in x,
//    Galerkin in y, no fringe; M = 12, delta = pi/8) agree; below the threshold (k = 0.0005) the DNS
//    loop decays (measured -0.0026). On finer grids the rates converge (bench/bench_proportional: 0.180, 0.166, 0.153 on
//    384 x 33, 768 x 49, 1536 x 65 at k = 0.005).
// 2. The mechanism of the working-sign failure (k < 0 with net flux): the flow-rate mode of the
//    channel, d/dt psi_yy = nu psi_yyyy with psi(-1) = c psi_yy(-1), c < 0, has the real eigenvalue
//    nu beta^2, beta = (1 + sqrt(1 + 2c)) / |c| (two wall layers, exponentially small terms
//    neglected), i.e. ~ 4 nu / c^2: faster the smaller |c|. Chebyshev collocation in (psi, zeta), the
//    DNS's formulation, against that formula.
// 3. The working sign with zero net flux decays in the DNS.
// Deterministic (noise seed 1).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include <Eigen/Eigenvalues>

#include "hinflow/cfd/actuation.hpp"
#include "hinflow/channel/proportional.hpp"
#include "hinflow/numerics/chebyshev.hpp"

using namespace hinflow;
constexpr double kPi = std::numbers::pi;

namespace {

cfd::LoopGrowth dns_growth(double k, bool zero_flux, double t_end) {
  cfd::DnsOptions o;
  o.re = 1e4, o.dt = 0.025, o.length = 60 * kPi, o.fringe.length = 8 * kPi, o.nx = 384, o.ny = 33, o.threads = 1;
  cfd::ProportionalLaw law;
  law.k = k, law.x_start = 9 * kPi, law.x_end = 17 * kPi, law.taper = 0, law.zero_mass_flux = zero_flux;
  return cfd::proportional_loop_growth(o, law, t_end, 1);
}

}  // namespace

TEST(ProportionalLaw, PrintedSignInstabilityDnsAgainstLinearModel) {
  channel::ModelParameters p;
  p.chebyshev_order = 12;
  p.delta = kPi / 8;
  channel::ProportionalLoopOptions o;
  o.k = 0.005, o.upstream = 2 * kPi, o.downstream = 2 * kPi, o.shift = 0.3, o.krylov = 80;
  const auto model = channel::proportional_loop_eigenvalues(p, o);
  const auto dns = dns_growth(0.005, false, 80);
  const double lam = model.eigenvalues.front().real();
  std::printf("k = 0.005 (printed sign, net flux): DNS growth %.4f at x = %.2f; linear model rightmost %.4f%+.4fi at "
              "x = %.2f; ratio %.3f\n",
              dns.rate, dns.x_peak, lam, model.eigenvalues.front().imag(), model.x_peak, dns.rate / lam);
  // measured: DNS 0.194, model 0.160 (ratio 1.22, both grids coarse; converged ~0.15)
  EXPECT_NEAR(dns.rate / lam, 1.0, 0.3);
  // both at the downstream end of the window, x_e = 53.4 (measured 51.7 and 50.3)
  EXPECT_NEAR(dns.x_peak, 17 * kPi, 5.0);
  EXPECT_NEAR(model.x_peak, 17 * kPi, 5.0);
  const auto below = dns_growth(0.0005, false, 150);
  std::printf("k = 0.0005 (below the threshold): DNS growth %.5f\n", below.rate);
  EXPECT_LT(below.rate, 0.0);
}

TEST(ProportionalLaw, FlowRateModeOfTheNetFluxLaw) {
  const double nu = 1e-4;
  for (double c : {-0.05, -0.0095}) {
    const int n = 97, N = n - 1;
    const Eigen::MatrixXd D = numerics::chebyshev_diff(N), D2 = D * D;
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * n, 2 * n), B = A;
    for (int j = 1; j < n - 1; ++j) {
      A.block(j, n, 1, n) = nu * D2.row(j);  // s zeta = nu zeta''
      B(j, n + j) = 1;
      A.block(n + j, 0, 1, n) = D2.row(j);   // psi'' = zeta
      A(n + j, n + j) = -1;
    }
    A(0, 0) = 1;                                   // psi(1) = 0
    A.block(n - 1, 0, 1, n) = -c * D2.row(n - 1);  // psi(-1) = c psi''(-1)
    A(n - 1, n - 1) += 1;
    A.block(n, 0, 1, n) = D.row(0);                // psi'(1) = 0
    A.block(2 * n - 1, 0, 1, n) = D.row(n - 1);    // psi'(-1) = 0
    Eigen::GeneralizedEigenSolver<Eigen::MatrixXd> ges(A, B, false);
    double best = -1e300;
    for (long i = 0; i < ges.betas().size(); ++i)
      if (std::abs(ges.betas()(i)) > 1e-12) {
        const std::complex<double> ev = ges.alphas()(i) / ges.betas()(i);
        if (std::abs(ev) < 1e8) best = std::max(best, ev.real());
      }
    const double beta = (1 + std::sqrt(1 + 2 * c)) / std::abs(c), exact = nu * beta * beta;
    std::printf("c = %.4f: collocation %.6f, nu beta^2 = %.6f (4 nu / c^2 = %.4f), rel. diff %.2e\n", c, best, exact,
                4 * nu / (c * c), std::abs(best / exact - 1));
    EXPECT_NEAR(best / exact, 1.0, 5e-8);  // measured 7.6e-10 (c = -0.05), 8.4e-9 (c = -0.0095)
  }
}

TEST(ProportionalLaw, WorkingSignWithZeroNetFluxDecays) {
  const auto g = dns_growth(-0.005, true, 60);
  std::printf("k = -0.005, zero net flux: DNS growth %.5f\n", g.rate);
  EXPECT_LT(g.rate, 0.0);
}
