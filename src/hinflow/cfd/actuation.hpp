#pragma once
// hinflow::cfd — wall actuation, sensors and controllers in the loop
// (paper Section II-A eqs. (18)–(20), (29); Section III-C eq. (33)).
//
// Purpose
//   panel_pair_shape(): the wall streamfunction shape l(x) of one panel pair, eq. (20)
//     (dl/dx = +1 on the first panel, -1 on the second, zero mass flux), or of a single
//     panel (nonzero mass flux). On the Fourier grid l(x) must be periodic: when l(L) != 0
//     (net mass flux) it is returned to zero smoothly inside the fringe (documented fluid
//     source hidden in the buffer zone, where the solution is discarded anyway).
//   DiscreteLoop: a continuous LTI controller K (x' = A x + B y, u = C x + D y; y = sensor
//     shears, u = pump inputs) in series with the pumps of eqs. (18)–(19)
//     (x_p' = Ap x_p + Bp u, q = Cp x_p, one pump per actuator), integrated EXACTLY over
//     each time step for a sensor signal that is linear in time over the step, extrapolated
//     from the last two samples (first-order hold with extrapolation: second order in dt,
//     like the flow solver). The pump is strictly proper, so q^{n+1} depends on sensor
//     samples up to t^n only: no algebraic loop.
//   proportional_wall(): the proportional law (33), v_w(x) = -k tau(x) on [x_start, x_end],
//     converted to the wall streamfunction g(x) = -int_0^x v_w dx (eq. (28)).
// Errors
//   InputError for inconsistent sizes (names the configuration key given as `what`).
// References
//   Baramov, Tutty & Rogers, IEEE TCST 12(5), 2004, eqs. (18)–(20), (29), (33).
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "hinflow/cfd/solver.hpp"
#include "hinflow/control/statespace.hpp"

namespace hinflow::cfd {

struct PanelPairGeometry {
  double x0 = 9.0 * 3.14159265358979323846;        ///< eq. (20): end of the first panel
  double panel_length = 3.14159265358979323846 / 2;  ///< eq. (20): pi/2
  double spacing = 3.14159265358979323846;         ///< start-to-start distance of the panels, eq. (20): pi
  bool single = false;  ///< true: one panel [x0 - panel_length, x0], nonzero mass flux
};

/// l(x_i) on the solver's grid (eq. (20) integrated from l(0) = 0).
Eigen::VectorXd panel_pair_shape(const ChannelDns& dns, const PanelPairGeometry& g);

/// Returns a wall function with net value at x = L to zero inside the fringe (see above).
void close_in_fringe(const ChannelDns& dns, Eigen::VectorXd& g);

struct PumpModel {  // eqs. (18)–(19), paper: Ap = -1, Bp = 100, Cp = 1
  double a = -1.0, b = 100.0, c = 1.0;
};

class DiscreteLoop {
 public:
  /// Purpose: exact step-dt discretisation of [controller; pumps] (see above).
  /// Arguments: k: controller (inputs = sensors, outputs = actuators), dt: time step.
  /// Errors: InputError if k is inconsistent ("cfd.control.file").
  DiscreteLoop(const control::StateSpace& k, const PumpModel& pump, double dt);
  /// Advances from t^n to t^{n+1} with the sensor sample y^n; returns q^{n+1} (one per actuator).
  /// Explicit variant: the input is extrapolated linearly from y^{n-1}, y^n over the step.
  Eigen::VectorXd advance(const Eigen::VectorXd& y);
  /// Implicit variant, used in the loop: the input is interpolated linearly between y^n and
  /// y^{n+1}, with y^{n+1} = y0 + R q^{n+1} (y0: the sensors after a step with q = 0 on the
  /// actuators, R: sensor response to unit q, from ChannelDns::wall_shear_response). Solves
  /// (I - Cq G1 R) q = Cq (Phi z + (G0 - G1) y^n) + Cq G1 y0, returns q^{n+1}; commit(y^{n+1}) after.
  Eigen::VectorXd solve_implicit(const Eigen::VectorXd& yn, const Eigen::VectorXd& y0, const Eigen::MatrixXd& r);
  void commit(const Eigen::VectorXd& y_next);
  /// Pump input u at the current state for sensor sample y (for output).
  Eigen::VectorXd pump_input(const Eigen::VectorXd& y) const;
  Eigen::VectorXd q() const;
  int inputs() const { return static_cast<int>(bk_.cols()); }
  int outputs() const { return m_; }
  // checkpoint
  Eigen::VectorXd state_, y_prev_;
  bool have_prev_ = false;

 private:
  int nk_, m_;
  Eigen::MatrixXd ck_, dk_, bk_;
  Eigen::MatrixXd phi_, gam0_, gam1_;
  Eigen::VectorXd pending_a_;
  double pc_;
};

// The proportional law of eq. (33), v_w = -k tau (tau = lower-wall shear perturbation).
//
// SIGN (reading of the paper, measured; hinflow keeps eq. (33) literally, the user picks k):
//   With the paper's own conventions (eq. (5): v = -psi_x, v_w = -q dl/dx > 0 is blowing), the
//   printed gain k = +0.005 ("v_w = -0.005 du/dy") is NOT stable here: with the 8 pi window of
//   examples/cfd_proportional.toml (768 x 49 grid, single mode alpha_r = 1) the run diverges at
//   t = 85.8 (k = 0.0025), 20.3 (0.005), 16.6 (0.0075, net flux), growing inside the window.
//   The opposite sign, k < 0, is stable and reduces the shear downstream (zero net flux:
//   stable for |k| = 0.005 ... 0.1; sensor-4 rms 5.4e-4, 2.5e-4, 1.4e-4, 6.4e-5 for
//   k = -0.005, -0.0075, -0.01, -0.02). So the physical reading of the paper's "-0.005" is
//   k = -0.005 here, and its remark that |k| = 0.0075 destabilises the system is reproduced
//   only in the literal sign (the divergence test, tests/cli/test_simulate.sh, uses k = +0.0075).
struct ProportionalLaw {
  double k = 0.005;       ///< v_w = -k tau
  double x_start = 0, x_end = 8.0 * 3.14159265358979323846;
  /// Length of a smooth (C-infinity) taper of the gain at both ends of [x_start, x_end].
  /// With a sharp cut-off the wall shear is singular at the window ends (a jump of v_w) and
  /// the implicit loop blows up there at the first step; 0 = sharp (paper's eq. (33) as written).
  double taper = 3.14159265358979323846 / 2;
  /// Remove the net mass flux of v_w over the window (subtract w(x) * mean). The paper's law
  /// has a net flux. With it and k < 0 (the stabilising sign), blowing raises the flow rate
  /// downstream of each window point, whose wall shear answers like a Stokes layer,
  /// ~ flux / sqrt(nu t): a positive feedback whose gain grows without bound at short times.
  /// The discrete loop then blows up at the first step once the wall layer of one step is
  /// resolved (768 x 49, k = -0.005: diverged at t = 0.025; the coarse 120 x 25 test grid:
  /// stable). With zero net flux (and for k > 0) this mechanism is absent.
  bool zero_mass_flux = false;
};

/// g(x_i) = -int_0^x v_w dx with v_w = -k w(x) tau on [x_start, x_end] (w: taper) (trapezoidal rule), closed in the fringe.
Eigen::VectorXd proportional_wall(const ChannelDns& dns, const ProportionalLaw& law, const Eigen::VectorXd& tau);

}  // namespace hinflow::cfd
