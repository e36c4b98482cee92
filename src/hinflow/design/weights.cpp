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

StateSpace weight_w2(double gain) {
  // 2.8e4 (s + 2.135)(s + 0.0248)/(s^2 + 0.2847 s + 0.2) * (s^2 + 2.136 s + 4.7197)/(s^2 + 0.36 s + 0.0529)
  //       * (s^2 + 0.0239 s + 6e-4)/(s^2 + 0.0753 s + 0.014)
  StateSpace a = biquad(2.135 + 0.0248, 2.135 * 0.0248, 0.2847, 0.2);
  StateSpace b = biquad(2.136, 4.7197, 0.36, 0.0529);
  StateSpace c = biquad(0.0239, 6e-4, 0.0753, 0.014);
  return scaled(control::series(control::series(a, b), c), gain);
}

StateSpace weight_W4() {
  // 2 (s^2 + 1.349 s + 1.007)(s^2 + 0.0649 s + 0.0023) / ((s^2 + 0.0382 s + 0.0569)(s^2 + 0.0325 s + 0.0412))
  StateSpace a = biquad(1.349, 1.007, 0.0382, 0.0569);
  StateSpace b = biquad(0.0649, 0.0023, 0.0325, 0.0412);
  return scaled(control::series(a, b), 2.0);
}

StateSpace weight_w3() {
  // w3 = 5.12e5 W4^{-3}: the printed "5.12 * 10^5 W_4(s)^{-3}" read literally. It is the
  // band-stop the text asks for (W4 peaks in the growth band), of order 12.
  StateSpace inv = inverse(weight_W4());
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
