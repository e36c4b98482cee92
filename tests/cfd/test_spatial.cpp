// Non-periodic channel (fringe inflow/outflow): an Orr–Sommerfeld inlet mode of small
// amplitude at omega = 0.22 and 0.25, Re = 10^4. The time-harmonic lower-wall shear
// tau(x) (demodulated at omega over the last periods) must grow and turn like the spatial
// Orr–Sommerfeld eigenvalue alpha of the stability stage: growth -Im alpha and wavelength
// 2 pi / Re alpha within 10x of the accuracy measured (4e-5 .. 5e-4). The reflection from the outflow (fringe) is
// measured as the ripple of |tau(x)| about the fitted exponential (a reflected wave of
// relative amplitude r gives a ripple of about r).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "hinflow/cfd/disturbance.hpp"
#include "hinflow/cfd/solver.hpp"
#include "hinflow/stability/orr_sommerfeld.hpp"

using namespace hinflow;
using cfd::cdouble;
constexpr double kPi = std::numbers::pi;

namespace {

// Re = 10^4, dt = 0.05: a channel of the given length with a fringe, on nx x ny points.
cfd::DnsOptions fringe_channel(double length, double fringe, int nx, int ny) {
  cfd::DnsOptions o;
  o.re = 1e4;
  o.dt = 0.05;
  o.length = length;
  o.fringe.length = fringe;
  o.nx = nx;
  o.ny = ny;
  return o;
}

struct SpatialFit {
  double alpha_r, alpha_i, ripple;
};

SpatialFit run(double omega, stability::OsMode& mode) {
  stability::OrrSommerfeld os(1e4);
  mode = os.spatial_mode(omega);
  const cfd::DnsOptions o = fringe_channel(16 * kPi, 8 * kPi, 240, 49);
  cfd::ChannelDns dns(o);
  std::vector<cfd::InflowMode> modes{cfd::inflow_mode(mode, dns.y(), 1e-5)};
  dns.set_inflow(modes);
  dns.set_state(cfd::mode_field(dns, modes, 0.0), 0.0);
  const double period = 2 * kPi / omega;
  const long nper = std::lround(period / o.dt);
  const double dtd = period / nper;  // not exactly o.dt: demodulate with the actual samples
  (void)dtd;
  const long total = std::lround(200.0 / o.dt) + 4 * nper;
  Eigen::VectorXcd acc = Eigen::VectorXcd::Zero(dns.nx());
  long cnt = 0;
  for (long n = 1; n <= total; ++n) {
    dns.step();
    if (n > total - 4 * nper) {
      const Eigen::VectorXd tau = dns.wall_shear();
      acc += tau.cast<cdouble>() * std::exp(cdouble(0, omega * dns.time()));
      ++cnt;
    }
  }
  EXPECT_TRUE(dns.finite());
  acc *= 2.0 / cnt;
  // Fit ln|tau| and the unwrapped phase on x in [2 pi, 14 pi].
  double sx = 0, sa = 0, sp = 0, sxx = 0, sxa = 0, sxp = 0, prev_phase = 0, unwrap = 0;
  int c = 0;
  std::vector<double> xs, la;
  for (int i = 0; i < dns.nx(); ++i) {
    const double x = dns.x()(i);
    if (x < 2 * kPi || x > 14 * kPi) continue;
    double ph = std::arg(acc(i));
    if (c > 0) {
      while (ph + unwrap - prev_phase > kPi) unwrap -= 2 * kPi;
      while (ph + unwrap - prev_phase < -kPi) unwrap += 2 * kPi;
    }
    ph += unwrap;
    prev_phase = ph;
    const double a = std::log(std::abs(acc(i)));
    xs.push_back(x), la.push_back(a);
    sx += x, sa += a, sp += ph, sxx += x * x, sxa += x * a, sxp += x * ph;
    ++c;
  }
  const double den = c * sxx - sx * sx;
  const double ga = (c * sxa - sx * sa) / den, gp = (c * sxp - sx * sp) / den;
  const double a0 = (sa - ga * sx) / c;
  double ripple = 0;
  for (std::size_t q = 0; q < xs.size(); ++q) ripple = std::max(ripple, std::abs(std::exp(la[q] - a0 - ga * xs[q]) - 1));
  return {gp, -ga, ripple};
}

// Tolerances per frequency, each within 10x of the value measured (printed): growth, wavelength, ripple.
void check(double omega, double tol_growth, double tol_wavelength, double tol_ripple) {
  stability::OsMode mode;
  const auto f = run(omega, mode);
  const double wl = 2 * kPi / f.alpha_r, wl_ref = 2 * kPi / mode.alpha.real();
  std::printf("omega %.2f: alpha DNS = %.6f %+.6fi, OS = %.6f %+.6fi; growth rel. err %.2e, "
              "wavelength rel. err %.2e, ripple (reflection) %.2e\n",
              omega, f.alpha_r, f.alpha_i, mode.alpha.real(), mode.alpha.imag(),
              std::abs(f.alpha_i / mode.alpha.imag() - 1), std::abs(wl / wl_ref - 1), f.ripple);
  EXPECT_NEAR(f.alpha_i / mode.alpha.imag(), 1.0, tol_growth);
  EXPECT_NEAR(wl / wl_ref, 1.0, tol_wavelength);
  EXPECT_LT(f.ripple, tol_ripple);
}

}  // namespace

// measured: growth 4.2e-5, wavelength 2.8e-5, ripple 3.6e-4
TEST(SpatialChannel, OrrSommerfeldInletOmega022) { check(0.22, 3e-4, 2e-4, 2e-3); }
// measured: growth 5.1e-4, wavelength 3.7e-5, ripple 7.0e-4
TEST(SpatialChannel, OrrSommerfeldInletOmega025) { check(0.25, 3e-3, 3e-4, 5e-3); }

// The sparse-direct-LU baseline (DnsOptions::implicit = SparseLu, the solver bench_cfd times the
// default against) solves the same discrete systems: after 80 steps of a fringe channel with an
// inlet mode of finite amplitude (nonlinear terms active) and a moving lower wall, both give the
// same state to round-off. Deterministic (no random input).
TEST(SpatialChannel, SparseLuBaselineMatchesPrecomputedOperators) {
  stability::OrrSommerfeld os(1e4);
  const auto mode = os.spatial_mode_for_alpha_r(1.0);
  cfd::DnsOptions o = fringe_channel(8 * kPi, 4 * kPi, 96, 25);
  Eigen::MatrixXcd psih[2];
  for (int v = 0; v < 2; ++v) {
    o.implicit = v == 0 ? cfd::ImplicitSolve::Precomputed : cfd::ImplicitSolve::SparseLu;
    cfd::ChannelDns dns(o);
    std::vector<cfd::InflowMode> modes{cfd::inflow_mode(mode, dns.y(), 1e-2)};
    dns.set_inflow(modes);
    dns.set_state(cfd::mode_field(dns, modes, 0.0), 0.0);
    for (int n = 0; n < 80; ++n) {
      Eigen::VectorXd g(dns.nx());
      for (int i = 0; i < dns.nx(); ++i)
        g(i) = 1e-3 * std::sin(0.3 * dns.time()) * std::exp(-std::pow(dns.x()(i) - 10.0, 2));
      dns.set_lower_wall(g);
      dns.step();
    }
    ASSERT_TRUE(dns.finite());
    psih[v] = dns.psi_hat();
  }
  const double rel = (psih[1] - psih[0]).cwiseAbs().maxCoeff() / psih[0].cwiseAbs().maxCoeff();
  std::printf("sparse LU vs precomputed operators after 80 steps: relative difference %.3e\n", rel);
  EXPECT_LT(rel, 5e-11);  // measured 6.3e-12 (the two factorisations of these ill-conditioned systems)
  EXPECT_GT(psih[0].cwiseAbs().maxCoeff(), 1e-4);  // the state is not trivially zero
}
