// bench_proportional — where the proportional law (33) loses stability, and why.
//
// The law v_w = -k du'/dy(x, -1) on the sharp window x in [9 pi, 17 pi] of the paper's channel
// (60 pi + 8 pi fringe, Re = 1e4), with its net mass flux as printed unless "zero flux" is said.
// Printed, each a number the README quotes:
//   A. DNS (hinflow::cfd, the implicit coupling of simulate): linear growth rate of the closed loop
//      from noise (cfd::proportional_loop_growth) and where it grows, for
//        - the printed sign (k > 0: suction where the shear is high), several k, three grids
//          (384 x 33, 768 x 49, 1536 x 65) and two time steps: converged rates = physical;
//        - the working sign (k < 0, blowing where the shear is high, the sign that reduces the
//          shear) with the net flux: rates that grow with the resolution = not a converged property;
//        - the working sign with zero net flux.
//   B. The linear channel model (hinflow::channel, finite differences in x, Galerkin in y: an
//      independent discretisation, no fringe) closed with the same law: its rightmost eigenvalues
//      (channel::proportional_loop_eigenvalues, shift-invert Arnoldi), the same cases.
//   C. The mechanism of the working-sign failure in one dimension: the flow-rate mode of the
//      channel, d/dt psi_yy = nu psi_yyyy, whose wall value is tied to its wall shear by the net flux
//      of the law, psi(-1) = c psi_yy(-1) (c = flux injected per unit shear, c < 0 for k < 0), has
//      the real eigenvalue 4 nu / c^2 (boundary-layer analysis) for every c < 0: the thinner the
//      layer a discretisation resolves (the smaller |c| it can realise), the faster the growth.
//      Chebyshev collocation (the DNS's (psi, zeta) system) against 4 nu / c^2.
// Run: build/bench/bench_proportional [quick=0]   (quick=1: the 768 x 49 DNS rows and the M = 12 model only)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "hinflow/cfd/actuation.hpp"
#include "hinflow/channel/proportional.hpp"
#include "hinflow/numerics/chebyshev.hpp"

using namespace hinflow;
constexpr double kPi = std::numbers::pi;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void dns_row(int nx, int ny, double dt, double k, bool zero_flux, double t_end) {
  cfd::DnsOptions o;
  o.re = 1e4, o.dt = dt, o.length = 60 * kPi, o.fringe.length = 8 * kPi, o.nx = nx, o.ny = ny, o.threads = 1;
  cfd::ProportionalLaw law;
  law.k = k, law.x_start = 9 * kPi, law.x_end = 17 * kPi, law.taper = 0, law.zero_mass_flux = zero_flux;
  const auto t0 = std::chrono::steady_clock::now();
  const auto g = cfd::proportional_loop_growth(o, law, t_end, 1);
  std::printf("  DNS %4d x %2d, dt %.4f, k = %+.4f%s: growth rate %+9.4f per unit time (fit t = %.2f..%.2f), "
              "max |tau| at x = %.2f  [%.0f s]\n",
              nx, ny, dt, k, zero_flux ? " zero flux" : "", g.rate, g.t_fit_begin, g.t_fit_end, g.x_peak, seconds_since(t0));
  std::fflush(stdout);
}

void model_row(int m, double delta_div, double k, bool zero_flux, double shift) {
  channel::ModelParameters p;
  p.chebyshev_order = m;
  p.delta = kPi / delta_div;
  channel::ProportionalLoopOptions o;
  o.k = k, o.zero_mass_flux = zero_flux, o.upstream = 2 * kPi, o.downstream = 2 * kPi, o.shift = shift, o.krylov = 80;
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = channel::proportional_loop_eigenvalues(p, o);
  std::printf("  model M = %2d, delta = pi/%-3.0f k = %+.4f%s (%d states, shift %g): rightmost", m, delta_div, k,
              zero_flux ? " zero flux" : "", r.states, shift);
  for (std::size_t i = 0; i < 3 && i < r.eigenvalues.size(); ++i)
    std::printf(" %+.4f%+.4fi", r.eigenvalues[i].real(), r.eigenvalues[i].imag());
  std::printf("; its wall shear peaks at x = %.2f  [%.0f s]\n", r.x_peak, seconds_since(t0));
  std::fflush(stdout);
}

// C: the flow-rate mode with psi(-1) = c psi''(-1), Chebyshev collocation in (psi, zeta) as the DNS.
double flux_mode_rate(int n1, double c, double nu) {
  const int N = n1 - 1, n = n1;
  const Eigen::MatrixXd D = numerics::chebyshev_diff(N), D2 = D * D;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * n, 2 * n), B = A;
  for (int j = 1; j < n - 1; ++j) {
    A.block(j, n, 1, n) = nu * D2.row(j);  // s zeta = nu zeta''
    B(j, n + j) = 1;
    A.block(n + j, 0, 1, n) = D2.row(j);   // psi'' = zeta
    A(n + j, n + j) = -1;
  }
  A(0, 0) = 1;                                       // psi(1) = 0
  A.block(n - 1, 0, 1, n) = -c * D2.row(n - 1);      // psi(-1) - c psi''(-1) = 0
  A(n - 1, n - 1) += 1;
  A.block(n, 0, 1, n) = D.row(0);                    // psi'(1) = 0
  A.block(2 * n - 1, 0, 1, n) = D.row(n - 1);        // psi'(-1) = 0
  Eigen::GeneralizedEigenSolver<Eigen::MatrixXd> ges(A, B, false);
  double best = -1e300;
  for (long i = 0; i < ges.betas().size(); ++i) {
    if (std::abs(ges.betas()(i)) < 1e-12) continue;
    const std::complex<double> ev = ges.alphas()(i) / ges.betas()(i);
    if (std::abs(ev) < 1e8) best = std::max(best, ev.real());
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::atoi(argv[1]) != 0;
  std::printf("A. DNS, printed sign (k > 0), net flux, sharp window [9 pi, 17 pi]\n");
  for (double k : {0.001, 0.0015, 0.002, 0.0025, 0.005}) dns_row(768, 49, 0.025, k, false, k < 0.0014 ? 150 : 80);
  if (!quick) {
    for (double k : {0.0025, 0.005}) {
      dns_row(384, 33, 0.025, k, false, 80);
      dns_row(1536, 65, 0.025, k, false, 80);
      dns_row(768, 49, 0.05, k, false, 80);
    }
  }
  std::printf("A. DNS, working sign (k < 0), net flux\n");
  for (double k : {-0.0025, -0.005, -0.01, -0.02}) {
    if (!quick) dns_row(384, 33, 0.025, k, false, 3);
    dns_row(768, 49, 0.025, k, false, 3);
    if (!quick) {
      dns_row(768, 49, 0.0125, k, false, 3);
      dns_row(1536, 65, 0.025, k, false, 3);
    }
  }
  std::printf("A. DNS, working sign, zero net flux\n");
  for (double k : {-0.0025, -0.005, -0.01, -0.02}) dns_row(768, 49, 0.025, k, true, 60);

  std::printf("B. linear channel model with the same law\n");
  for (double k : {0.001, 0.0015, 0.002, 0.0025, 0.005}) model_row(12, 8, k, false, 0.3);
  if (!quick) model_row(16, 12, 0.005, false, 0.3);
  for (int m : quick ? std::vector<int>{12} : std::vector<int>{12, 24, 40})
    for (double shift : {1.0, 5.0}) model_row(m, 8, -0.005, false, shift);
  if (!quick)
    for (double shift : {1.0, 5.0}) model_row(40, 16, -0.005, false, shift);
  model_row(12, 8, -0.005, true, 0.3);

  std::printf("C. flow-rate mode psi(-1) = c psi''(-1), nu = 1e-4: collocation eigenvalue vs 4 nu / c^2\n");
  for (double c : {-0.05, -0.02, -0.0095, -0.005, 0.0095})
    for (int n1 : {65, 129}) {
      const double r = flux_mode_rate(n1, c, 1e-4);
      std::printf("  c = %+.4f, %3d points: largest real part %+.5f; 4 nu / c^2 = %.5f%s\n", c, n1, r, 4e-4 / (c * c),
                  c > 0 ? " (c > 0: no such mode)" : "");
    }
  return 0;
}
