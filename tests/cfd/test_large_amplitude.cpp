// Large-amplitude disturbances (paper Section III-C: the upstream panel pair
// driven "several orders of magnitude" harder, up to a shear perturbation above 25 % of the
// mean wall shear dU/dy(-1) = 2).
//
// A zero-mass-flux pair (eq. (20)) at x0 = 3 pi is driven with q(t) = A sin(omega t), omega = 2 pi/28.5 = 0.2205, in a 16 pi
// channel (+ 8 pi fringe). Checked, each a property that can fail:
//   1. at A = 4e-3 the wall-shear perturbation downstream of the pair (x in [6 pi, 14 pi]) exceeds
//      0.5 = 25 % of the mean, and the run stays finite;
//   2. the nonlinear terms act, and at the right order: the departure from linearity
//      D(A) = max |tau_A / A - tau_lin / A_lin| / max |tau_lin / A_lin| over x in [6 pi, 14 pi] and
//      the last period (A_lin = 4e-6 is the linear reference; start-up transients cancel, as they
//      scale with A too) exceeds 5 % at A = 4e-3 (strongly nonlinear), and in the weakly nonlinear
//      range it follows the leading, quadratic interaction: with tau_A / A = L + A Q + O(A^2),
//      D(A) ~ (A - A_lin) |Q|, so D(4e-4) / D(4e-5) = 396/36 = 11 (within 5 %: cubic terms);
//      the 2 omega harmonic is > 1 % of the omega part at A = 4e-3;
//   3. at A = 4e-3 the solution is resolved in time: dt = 0.05 and dt = 0.025 give the same
//      omega-amplitude of the wall shear along x within 0.05 % (measured 5.6e-5; SBDF2, error ~ 4x
//      smaller per halving).
// Deterministic (no random input).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "hinflow/cfd/actuation.hpp"
#include "hinflow/cfd/solver.hpp"

using namespace hinflow;
using cfd::cdouble;
constexpr double kPi = std::numbers::pi;

namespace {

struct Harmonics {
  Eigen::VectorXd h1, h2;      // |omega|, |2 omega| parts of the wall shear along x
  Eigen::VectorXd x;
  Eigen::MatrixXd tau;         // wall shear over the last period (Nx x steps per period)
  double max_shear = 0;        // max |tau'| over [6 pi, 14 pi] during the last period
  bool finite = true;
};

Harmonics drive(double amp, double dt) {
  const double period = 28.5, w = 2 * kPi / period;  // omega = 0.2205: whole number of steps per period
  cfd::DnsOptions o;
  o.re = 1e4, o.dt = dt, o.length = 16 * kPi, o.fringe.length = 8 * kPi, o.nx = 288, o.ny = 41;
  cfd::ChannelDns dns(o);
  cfd::PanelPairGeometry g;
  g.x0 = 3 * kPi;
  const Eigen::VectorXd shape = cfd::panel_pair_shape(dns, g);
  // t in [0, 120]: the front has left the channel; then one period sampled at every step.
  const long n_settle = std::lround(120.0 / dt), n_per = std::lround(period / dt);
  Harmonics h;
  h.x = dns.x();
  Eigen::VectorXcd a1 = Eigen::VectorXcd::Zero(dns.nx()), a2 = a1;
  h.tau.resize(dns.nx(), n_per);
  for (long n = 0; n < n_settle + n_per; ++n) {
    dns.set_lower_wall(amp * std::sin(w * (dns.time() + dt)) * shape);
    dns.step();
    if (!dns.finite()) {
      h.finite = false;
      return h;
    }
    if (n >= n_settle) {
      const Eigen::VectorXd tau = dns.wall_shear();
      h.tau.col(n - n_settle) = tau;
      const double t = dns.time();
      a1 += tau.cast<cdouble>() * std::exp(cdouble(0, w * t));
      a2 += tau.cast<cdouble>() * std::exp(cdouble(0, 2 * w * t));
      for (int i = 0; i < dns.nx(); ++i)
        if (h.x(i) > 6 * kPi && h.x(i) < 14 * kPi) h.max_shear = std::max(h.max_shear, std::abs(tau(i)));
    }
  }
  h.h1 = (a1 * (2.0 / double(n_per))).cwiseAbs();
  h.h2 = (a2 * (2.0 / double(n_per))).cwiseAbs();
  return h;
}

// max over x in [6 pi, 14 pi] of part / |omega part|
double ratio(const Harmonics& h, const Eigen::VectorXd& part) {
  double r = 0;
  for (int i = 0; i < h.x.size(); ++i)
    if (h.x(i) > 6 * kPi && h.x(i) < 14 * kPi) r = std::max(r, part(i) / h.h1(i));
  return r;
}

// D(A) of item 2: departure of tau_a / a from the linear reference
double departure(const Harmonics& h, double a, const Harmonics& lin, double a_lin) {
  double d = 0, ref = 0;
  for (int i = 0; i < h.x.size(); ++i)
    if (h.x(i) > 6 * kPi && h.x(i) < 14 * kPi) {
      d = std::max(d, (h.tau.row(i) / a - lin.tau.row(i) / a_lin).cwiseAbs().maxCoeff());
      ref = std::max(ref, (lin.tau.row(i) / a_lin).cwiseAbs().maxCoeff());
    }
  return d / ref;
}

}  // namespace

TEST(LargeAmplitude, UpstreamPairBeyondQuarterOfMeanShear) {
  const Harmonics big = drive(4e-3, 0.05), mid = drive(4e-4, 0.05), weak = drive(4e-5, 0.05), lin = drive(4e-6, 0.05),
                  fine = drive(4e-3, 0.025);
  ASSERT_TRUE(big.finite && mid.finite && weak.finite && lin.finite && fine.finite);
  const double d_big = departure(big, 4e-3, lin, 4e-6), d_mid = departure(mid, 4e-4, lin, 4e-6),
               d_weak = departure(weak, 4e-5, lin, 4e-6);
  const double r2b = ratio(big, big.h2);
  double dtdiff = 0, peak = 0;
  for (int i = 0; i < big.x.size(); ++i)
    if (big.x(i) > 6 * kPi && big.x(i) < 14 * kPi) {
      dtdiff = std::max(dtdiff, std::abs(big.h1(i) - fine.h1(i)));
      peak = std::max(peak, fine.h1(i));
    }
  std::printf("A = 4e-3: max |tau'| on [6pi, 14pi] = %.3f (mean wall shear 2); 2w/w = %.3e\n", big.max_shear, r2b);
  std::printf("departure from linearity D: A = 4e-3: %.3e, 4e-4: %.3e, 4e-5: %.3e (D(4e-4)/D(4e-5) = %.3f, quadratic: 11)\n",
              d_big, d_mid, d_weak, d_mid / d_weak);
  std::printf("A = 4e-3: dt 0.05 vs 0.025, max |omega-amplitude difference| / peak = %.3e\n", dtdiff / peak);
  EXPECT_GT(big.max_shear, 0.5);
  EXPECT_GT(d_big, 5e-2);
  EXPECT_NEAR(d_mid / d_weak / 11.0, 1.0, 0.05);
  EXPECT_GT(r2b, 1e-2);
  EXPECT_LT(dtdiff / peak, 5e-4);  // measured 5.6e-5
}
