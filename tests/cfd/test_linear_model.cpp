// Against the linear model (issue 4): the DNS wall-shear response to a small sinusoidal
// panel-pair input at omega = 0.22 matches |G_uz(j omega, x - x0)| of the frequency-response
// engine (channel stage, eqs. (4)–(12), (18)–(20)) within 3 % for x - x0 in [10 pi, 30 pi].
// The DNS is driven with q(t) = A sin(omega t) directly, so the pump 100/(s + 1) of G_uz is
// divided out. Demodulation over one period sampled at 20 instants.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "hinflow/cfd/actuation.hpp"
#include "hinflow/cfd/solver.hpp"
#include "hinflow/channel/freqresp.hpp"
#include "hinflow/channel/model.hpp"

using namespace hinflow;
using cfd::cdouble;
constexpr double kPi = std::numbers::pi;

TEST(LinearModel, PanelPairResponseMatchesFrequencyResponse) {
  const double w = 0.22, amp = 1e-6, x0 = 9 * kPi;
  cfd::DnsOptions o;
  o.re = 1e4, o.dt = 0.1, o.length = 42 * kPi, o.fringe.length = 8 * kPi, o.nx = 512, o.ny = 41;
  cfd::ChannelDns dns(o);
  cfd::PanelPairGeometry g;
  g.x0 = x0;
  const Eigen::VectorXd shape = cfd::panel_pair_shape(dns, g);
  const double period = 2 * kPi / w, t_meas = 330.0;
  const int nsamp = 20;
  Eigen::VectorXcd acc = Eigen::VectorXcd::Zero(dns.nx());
  int next = 0;
  while (next < nsamp) {
    dns.set_lower_wall(amp * std::sin(w * (dns.time() + o.dt)) * shape);
    dns.step();
    const double ts = t_meas + next * period / nsamp;
    if (dns.time() >= ts - 1e-9) {  // samples at the step nearest above ts (dt = 0.1)
      acc += dns.wall_shear().cast<cdouble>() * std::exp(cdouble(0, w * dns.time()));
      ++next;
    }
  }
  ASSERT_TRUE(dns.finite());
  const Eigen::VectorXcd h = acc * (2.0 / nsamp) / cdouble(0, amp);  // tau / q
  channel::ModelParameters p;  // the paper's model: M = 40, delta = pi/50, x0 = 9 pi
  channel::ChannelModel model(p);
  channel::FreqRespOptions fo;
  fo.progress = false;
  const auto fr = channel::frequency_response(model, {w}, fo);
  const double pump = std::abs(100.0 / cdouble(1, w));
  double worst = 0;
  int n = 0;
  for (std::size_t q = 0; q < fr.x.size(); ++q) {
    const double xr = fr.x[q];
    if (xr < 10 * kPi - 1e-9 || xr > 30 * kPi + 1e-9) continue;
    // DNS magnitude at x0 + xr by linear interpolation on the grid
    const double xa = x0 + xr, dx = dns.lx() / dns.nx();
    const int i = int(xa / dx);
    const double f = xa / dx - i;
    const double hd = (1 - f) * std::abs(h(i)) + f * std::abs(h(i + 1));
    worst = std::max(worst, std::abs(hd / (std::abs(fr.G(0, long(q))) / pump) - 1));
    ++n;
  }
  std::printf("linear model vs DNS at omega 0.22: %d points in [10pi, 30pi], max rel. diff of |tau/q| %.4f\n", n, worst);
  EXPECT_GT(n, 10);
  EXPECT_LT(worst, 0.03);
}
