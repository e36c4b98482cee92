// Verification of the nonlinear channel solver in its periodic mode (fringe off):
//  - steady states: Poiseuille stays steady; a uniform lower-wall streamfunction gives the
//    exact cubic steady state (checks the wall conditions (29)-(30) and the implicit solve);
//  - Tollmien–Schlichting growth at Re = 7500 and 10^4 against the temporal Orr–Sommerfeld
//    eigenvalues of REFERENCES.md (Channelflow dnsOrrsommTest / Orszag 1971);
//  - measured convergence orders in time (SBDF2: 2), in y (spectral) and in x (Fourier: > 4, rising).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "hinflow/cfd/solver.hpp"
#include "hinflow/stability/orr_sommerfeld.hpp"

using namespace hinflow;
using cfd::cdouble;

namespace {

cfd::DnsOptions periodic(double re, int nx, int ny, double dt, double lx) {
  cfd::DnsOptions o;
  o.re = re;
  o.dt = dt;
  o.nx = nx;
  o.ny = ny;
  o.length = lx;
  o.fringe.enabled = false;
  return o;
}

// psi' = Re[eps phi(y) exp(i alpha x)] on the grid.
Eigen::MatrixXd mode_field(const cfd::ChannelDns& dns, const stability::OsMode& m, double eps) {
  Eigen::MatrixXd p(dns.nx(), dns.ny());
  for (int j = 0; j < dns.ny(); ++j) {
    const cdouble ph = m.phi(dns.y()(j));
    for (int i = 0; i < dns.nx(); ++i)
      p(i, j) = std::real(eps * ph * std::exp(cdouble(0, 1) * m.alpha * dns.x()(i)));
  }
  return p;
}

struct Growth {
  double rate;   // least-squares slope of ln |psi_hat_1| over [t0, t1]
  Eigen::VectorXcd final_mode;  // psi_hat(1, :) at the end
};

Growth ts_growth(double re, int ny, double dt, double t0, double t1, double eps = 1e-5) {
  stability::OrrSommerfeld os(re);
  const auto mode = os.temporal_mode(1.0);
  cfd::ChannelDns dns(periodic(re, 16, ny, dt, 2 * std::numbers::pi));
  dns.set_state(mode_field(dns, mode, eps), 0.0);
  const long n0 = std::lround(t0 / dt), n1 = std::lround(t1 / dt);
  double st = 0, sl = 0, stt = 0, stl = 0;
  int cnt = 0;
  for (long n = 1; n <= n1; ++n) {
    dns.step();
    if (n >= n0) {
      const double t = dns.time(), l = std::log(dns.psi_hat().row(1).norm());
      st += t, sl += l, stt += t * t, stl += t * l;
      ++cnt;
    }
  }
  EXPECT_TRUE(dns.finite());
  return {(cnt * stl - st * sl) / (cnt * stt - st * st), dns.psi_hat().row(1).transpose()};
}

}  // namespace

TEST(ChannelDns, PoiseuilleStaysSteady) {
  auto o = periodic(1e4, 32, 33, 0.025, 4 * std::numbers::pi);
  o.fringe.enabled = true;
  o.fringe.length = std::numbers::pi;
  cfd::ChannelDns dns(o);
  for (int n = 0; n < 200; ++n) dns.step();
  EXPECT_EQ(dns.psi().cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(dns.wall_shear().cwiseAbs().maxCoeff(), 0.0);
}

// A uniform lower-wall value psi'(-1) = g0 has the exact steady solution
// psi' = g0 (1 - y)^2 (2 + y) / 4 (biharmonic in y, clamped at y = 1, psi_y(-1) = 0):
// a Poiseuille profile of different flux. Reached from rest at Re = 10 (viscous time ~ 10).
TEST(ChannelDns, UniformTranspirationSteadyState) {
  cfd::ChannelDns dns(periodic(10.0, 16, 25, 0.02, 2 * std::numbers::pi));
  const double g0 = 0.1;
  dns.set_lower_wall(Eigen::VectorXd::Constant(dns.nx(), g0));
  for (int n = 0; n < 5000; ++n) dns.step();
  const Eigen::MatrixXd p = dns.psi();
  double err = 0;
  for (int j = 0; j < dns.ny(); ++j) {
    const double y = dns.y()(j), exact = g0 * (1 - y) * (1 - y) * (2 + y) / 4;
    for (int i = 0; i < dns.nx(); ++i) err = std::max(err, std::abs(p(i, j) - exact));
  }
  std::printf("uniform transpiration: max |psi - exact| = %.3e\n", err);
  EXPECT_LT(err, 5e-13);  // measured 8.4e-14
}

// REFERENCES.md: Re = 7500, alpha = 1: omega = 0.24989153647 + 0.00223497575i.
TEST(ChannelDns, TollmienSchlichtingGrowthRe7500) {
  const auto g = ts_growth(7500, 65, 0.02, 5.0, 40.0);
  const double ref = 0.00223497575;
  std::printf("Re 7500: growth %.10f, reference %.10f, rel. error %.2e\n", g.rate, ref, std::abs(g.rate / ref - 1));
  EXPECT_NEAR(g.rate / ref, 1.0, 2e-4);  // measured 2.8e-5
}

// REFERENCES.md: Re = 10^4, alpha = 1: c = 0.23752649 + 0.00373967i (Orszag 1971).
TEST(ChannelDns, TollmienSchlichtingGrowthRe10000) {
  const auto g = ts_growth(1e4, 65, 0.02, 5.0, 40.0);
  const double ref = 0.0037396691;
  std::printf("Re 1e4: growth %.10f, reference %.10f, rel. error %.2e\n", g.rate, ref, std::abs(g.rate / ref - 1));
  EXPECT_NEAR(g.rate / ref, 1.0, 2e-4);  // measured 2.4e-5
}

// Temporal order: the state at t = 10 for dt = 0.08, 0.04, 0.02 against dt = 0.005.
TEST(ChannelDns, TimeConvergenceOrder) {
  const auto ref = ts_growth(7500, 41, 0.005, 0.0, 10.0).final_mode;
  double prev = 0;
  for (double dt : {0.08, 0.04, 0.02}) {
    const double e = (ts_growth(7500, 41, dt, 0.0, 10.0).final_mode - ref).norm() / ref.norm();
    if (prev > 0) {
      const double order = std::log2(prev / e);
      std::printf("dt = %.3f: rel. error %.3e, observed order %.2f\n", dt, e, order);
      EXPECT_GT(order, 1.8);
      EXPECT_LT(order, 2.3);
    } else {
      std::printf("dt = %.3f: rel. error %.3e\n", dt, e);
    }
    prev = e;
  }
}

// y-convergence (spectral): the growth-rate error falls faster than any power of Ny.
TEST(ChannelDns, SpaceConvergenceInY) {
  const double ref = 0.00223497575;
  double prev = 1;
  for (int ny : {33, 41, 49}) {
    const double e = std::abs(ts_growth(7500, ny, 0.02, 5.0, 25.0).rate / ref - 1);
    std::printf("Ny = %d: growth rel. error %.3e\n", ny, e);
    if (ny > 33) {
      EXPECT_LT(e, prev);
    }
    prev = e;
  }
  EXPECT_LT(prev, 5e-4);  // Ny = 49: measured 5.7e-5
}

// x-convergence (Fourier, spectral): a finite-amplitude TS wave (amplitude 0.05 of the
// alpha = 1 mode, Re = 7500) generates harmonics through the nonlinear terms; the state at t = 10
// on Nx = 8, 14, 20 points (2, 4, 6 retained harmonics after the 2/3 rule) against Nx = 48. The
// error falls by far more than a 4th-order method would give (factor 1.75^4 = 9.4 from 8 to 14,
// 1.43^4 = 4.2 from 14 to 20). Asserted: observed order > 4 (required: at least 4th order in
// space) and rising with Nx (the spectral signature; measured 5.2, then 6.8). Compared: the retained coefficients divided
// by Nx (the solver's FFT is unnormalised) and the harmonics the coarse grid drops.
TEST(ChannelDns, SpaceConvergenceInX) {
  stability::OrrSommerfeld os(7500);
  const auto mode = os.temporal_mode(1.0);
  auto run = [&](int nx) {
    cfd::ChannelDns dns(periodic(7500, nx, 33, 0.02, 2 * std::numbers::pi));
    dns.set_state(mode_field(dns, mode, 0.05), 0.0);
    for (int n = 0; n < 500; ++n) dns.step();
    EXPECT_TRUE(dns.finite());
    return Eigen::MatrixXcd(dns.psi_hat() / double(nx));
  };
  const Eigen::MatrixXcd ref = run(48);
  const int kref = 48 / 3;
  double prev = 0, prev_dx = 0, prev_order = 0;
  for (int nx : {8, 14, 20}) {
    const Eigen::MatrixXcd c = run(nx);
    const int kc = nx / 3;
    const double e = std::sqrt((c.topRows(kc + 1) - ref.topRows(kc + 1)).squaredNorm() +
                               ref.middleRows(kc + 1, kref - kc).squaredNorm()) / ref.topRows(kref + 1).norm();
    const double dx = 2 * std::numbers::pi / nx;
    if (prev > 0) {
      const double order = std::log(prev / e) / std::log(prev_dx / dx);
      std::printf("Nx = %d: rel. error %.3e, observed order %.1f\n", nx, e, order);
      EXPECT_GT(order, 4.0);
      EXPECT_GT(order, prev_order);
      prev_order = order;
    } else {
      std::printf("Nx = %d: rel. error %.3e\n", nx, e);
    }
    prev = e, prev_dx = dx;
  }
  EXPECT_LT(prev, 1e-4);  // Nx = 20: measured 4.7e-5
}
