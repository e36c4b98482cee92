// Against the linear model (the complex value): the DNS wall-shear
// response to a small sinusoidal panel-pair input at omega = 0.22 matches G_uz(j omega, x - x0) of
// the frequency-response engine (channel stage, eqs. (4)–(12), (18)–(20)) in magnitude AND phase
// for x - x0 in [10 pi, 30 pi]: the complex ratio tau/q of the DNS equals G_uz / pump there, to the
// accuracy of the two discretisations (measured below). The DNS is driven with q(t) = A sin(omega t)
// directly, so the pump 100/(s + 1) of G_uz is divided out (complex). Convention of both: responses
// Re[H q_hat e^{+j omega t}]; q = A sin(omega t) has q_hat = -j A, so tau(t) = A (Im H cos + Re H sin).
// Demodulation: least-squares fit of c + a cos(omega t) + b sin(omega t) to the sensor shear at every
// step of one period after t = 330 (the start-up transient has left the measured range); the DNS is
// read at the engine's output points through the solver's own spectral interpolation (point sensors).
// Deterministic (no random input).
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
  channel::ModelParameters p;  // the paper's model: M = 40, delta = pi/50, x0 = 9 pi
  channel::ChannelModel model(p);
  channel::FreqRespOptions fo;
  fo.progress = false;
  const auto fr = channel::frequency_response(model, {w}, fo);
  std::vector<double> xs;  // absolute positions of the engine's output points in [10 pi, 30 pi]
  std::vector<long> cols;
  for (std::size_t q = 0; q < fr.x.size(); ++q)
    if (fr.x[q] >= 10 * kPi - 1e-9 && fr.x[q] <= 30 * kPi + 1e-9) xs.push_back(x0 + fr.x[q]), cols.push_back(long(q));

  cfd::DnsOptions o;
  o.re = 1e4, o.dt = 0.1, o.length = 42 * kPi, o.fringe.length = 8 * kPi, o.nx = 512, o.ny = 41;
  cfd::ChannelDns dns(o);
  cfd::PanelPairGeometry g;
  g.x0 = x0;
  const Eigen::VectorXd shape = cfd::panel_pair_shape(dns, g);
  const auto probe = dns.wall_probe(xs);
  const double period = 2 * kPi / w, t_meas = 330.0;
  // normal equations of the fit [1, cos, sin] at every step in [t_meas, t_meas + period)
  Eigen::Matrix3d N = Eigen::Matrix3d::Zero();
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(3, long(xs.size()));
  int samples = 0;
  while (dns.time() < t_meas + period - 1e-9) {
    dns.set_lower_wall(amp * std::sin(w * (dns.time() + o.dt)) * shape);
    dns.step();
    if (dns.time() < t_meas - 1e-9) continue;
    const Eigen::Vector3d b(1.0, std::cos(w * dns.time()), std::sin(w * dns.time()));
    N += b * b.transpose();
    rhs += b * dns.wall_shear_at(probe).transpose();
    ++samples;
  }
  ASSERT_TRUE(dns.finite());
  const Eigen::MatrixXd coef = N.ldlt().solve(rhs);  // rows: c, a (cos), b (sin)
  const cdouble pump = 100.0 / cdouble(1, w);
  double worst = 0, worst_mag = 0, worst_phase = 0;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const cdouble h(coef(2, long(i)) / amp, coef(1, long(i)) / amp);  // DNS tau / q (complex)
    const cdouble ref = fr.G(0, cols[i]) / pump;
    worst = std::max(worst, std::abs(h / ref - 1.0));
    worst_mag = std::max(worst_mag, std::abs(std::abs(h) / std::abs(ref) - 1));
    worst_phase = std::max(worst_phase, std::abs(std::arg(h / ref)));
    if (i % 40 == 0) std::printf("  x - x0 = %6.2f: |h|/|ref| - 1 = %+.4f, arg(h/ref) = %+.4f\n", xs[i] - x0, std::abs(h) / std::abs(ref) - 1, std::arg(h / ref));
  }
  std::printf("linear model vs DNS at omega 0.22: %zu points in [10pi, 30pi], %d samples over one period; "
              "max |h_DNS / h_model - 1| %.4f (magnitude %.4f, phase %.4f rad)\n",
              xs.size(), samples, worst, worst_mag, worst_phase);
  EXPECT_GT(xs.size(), 10u);
  // The phase difference grows along x (0.009 rad at 10 pi, 0.022 at 26 pi: a wavenumber difference of
  // 8e-4 between the two discretisations), and the last points (x = 39 pi, 3 pi before the fringe) feel
  // the fringe (magnitude -1.7 %). A conjugated convention or a real pump factor fails by > 0.2 rad.
  EXPECT_LT(worst, 0.06);         // measured 0.038
  EXPECT_LT(worst_mag, 0.03);     // measured 0.017
  EXPECT_LT(worst_phase, 0.06);   // measured 0.034 rad
}
