// Weights of Section III-A and the fitting weight of Section II-B, as biquad cascades.
#include <cmath>

#include "hinflow/control/interconnect.hpp"
#include "hinflow/design/design.hpp"

namespace hinflow::design {
namespace {

using control::StateSpace;
using Eigen::MatrixXd;

// (s^2 + a1 s + a0) / (s^2 + b1 s + b0) = 1 + ((a1 - b1) s + (a0 - b0)) / (s^2 + b1 s + b0).
StateSpace biquad(double a1, double a0, double b1, double b0) {
  MatrixXd A(2, 2), B(2, 1), C(1, 2), D(1, 1);
  A << 0, 1, -b0, -b1;
  B << 0, 1;
  C << a0 - b0, a1 - b1;
  D << 1;
  return {A, B, C, D};
}

// The log-frequency stretch of the weights' band (rule (d2) of design.hpp): the monic quadratic
// s^2 + c1 s + c0 with its root magnitudes omega_n moved to centre (omega_n / centre)^k and, for a
// complex pair, its damping zeta times k (a resonance k times as wide in log frequency); a pair of
// real roots has each root moved alone. k = 1 returns the coefficients untouched.
struct Quadratic {
  double c1, c0;
};
Quadratic stretched(Quadratic q, const BandStretch& b) {
  if (b.factor == 1.0) return q;
  auto move = [&](double w) { return b.centre * std::pow(w / b.centre, b.factor); };
  const double disc = q.c1 * q.c1 - 4 * q.c0;
  if (disc < 0) {  // complex pair: omega_n = sqrt(c0), zeta = c1 / (2 omega_n)
    const double wn = std::sqrt(q.c0), zeta = q.c1 / (2 * wn), wm = move(wn);
    return {2 * zeta * b.factor * wm, wm * wm};
  }
  const double r1 = (q.c1 + std::sqrt(disc)) / 2, r2 = (q.c1 - std::sqrt(disc)) / 2;  // roots -r1, -r2
  const double m1 = move(r1), m2 = r2 > 0 ? move(r2) : 0.0;
  return {m1 + m2, m1 * m2};
}

// (s^2 + a1 s + a0) / (s^2 + b1 s + b0), both quadratics stretched by b.
StateSpace biquad(double a1, double a0, double b1, double b0, const BandStretch& b) {
  const Quadratic n = stretched({a1, a0}, b), d = stretched({b1, b0}, b);
  return biquad(n.c1, n.c0, d.c1, d.c0);
}

StateSpace scaled(StateSpace g, double k) {
  g.C *= k;
  g.D *= k;
  return g;
}

// Inverse of a biproper SISO model: (A - B D^{-1} C, B D^{-1}, -D^{-1} C, D^{-1}).
StateSpace inverse(const StateSpace& g) {
  const double d = g.D(0, 0);
  return {g.A - g.B * g.C / d, g.B / d, -g.C / d, MatrixXd::Constant(1, 1, 1.0 / d)};
}

}  // namespace

StateSpace weight_w2(double gain, const BandStretch& st) {
  // 2.8e4 (s + 2.135)(s + 0.0248)/(s^2 + 0.2847 s + 0.2) * (s^2 + 2.136 s + 4.7197)/(s^2 + 0.36 s + 0.0529)
  //       * (s^2 + 0.0239 s + 6e-4)/(s^2 + 0.0753 s + 0.014)
  StateSpace a = biquad(2.135 + 0.0248, 2.135 * 0.0248, 0.2847, 0.2, st);
  StateSpace b = biquad(2.136, 4.7197, 0.36, 0.0529, st);
  StateSpace c = biquad(0.0239, 6e-4, 0.0753, 0.014, st);
  return scaled(control::series(control::series(a, b), c), gain);
}

StateSpace weight_W4(const BandStretch& st) {
  // 2 (s^2 + 1.349 s + 1.007)(s^2 + 0.0649 s + 0.0023) / ((s^2 + 0.0382 s + 0.0569)(s^2 + 0.0325 s + 0.0412))
  StateSpace a = biquad(1.349, 1.007, 0.0382, 0.0569, st);
  StateSpace b = biquad(0.0649, 0.0023, 0.0325, 0.0412, st);
  StateSpace g = scaled(control::series(a, b), 2.0);
  if (st.factor != 1.0) {  // the printed level at the centre kept: the stretch changes the width only
    const auto printed = weight_W4().eval({0.0, st.centre})(0, 0), now = g.eval({0.0, st.centre})(0, 0);
    g = scaled(g, std::abs(printed) / std::abs(now));
  }
  return g;
}

StateSpace weight_w3(const BandStretch& st) {
  // w3 = 5.12e5 W4^{-3}: the printed "5.12 * 10^5 W_4(s)^{-3}" read literally. It is the
  // band-stop the text asks for (W4 peaks in the growth band), of order 12.
  StateSpace inv = inverse(weight_W4(st));
  return scaled(control::series(control::series(inv, inv), inv), 5.12e5);
}

StateSpace frequency_scaled(const StateSpace& g, double a) {
  // g(s / a) = C (s/a I - A)^{-1} B + D = C (s I - a A)^{-1} (a B) + D
  return {a * g.A, a * g.B, g.C, g.D};
}

StateSpace fit_weight() {
  // (30 s + 1) / (2.5 s + 1)^2 = (12 s + 0.4)/(s^2 + 0.8 s + 0.16) in monic form... as a state-space model:
  MatrixXd A(2, 2), B(2, 1), C(1, 2), D(1, 1);
  A << 0, 1, -0.16, -0.8;
  B << 0, 1;
  C << 0.16, 4.8;  // (30 s + 1)/6.25 = 4.8 s + 0.16
  D << 0;
  return {A, B, C, D};
}

}  // namespace hinflow::design
