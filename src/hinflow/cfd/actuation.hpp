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
  /// 0: eq. (20), dl/dx a top hat on each panel (kinks in l, the wall streamfunction). > 0: each
  /// edge of the top hat spread over this width, centred on the edge, by the C2 step
  /// S(t) = t - sin(2 pi t) / (2 pi) (the panel's flux and centre unchanged).
  double edge_width = 0;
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
  /// Zero-order hold: the input is y over the whole step (z = Phi z + G0 y); returns q^{n+1}.
  Eigen::VectorXd hold(const Eigen::VectorXd& y);
  /// Controller and pumps at rest (state and the last sample zero).
  void rest();
  /// Scheduled control (loop.hpp): this loop's controller takes over from `from` (same inputs and
  /// outputs) at the current time, y = the current sensor sample. The pumps are physical and
  /// continue: their state and the last sensor sample are copied from `from`. The controller state:
  ///   Transfer::Bumpless: x minimises the incoming controller's own free-response output energy
  ///     x^T W x subject to C x = u_from - D y (see bumpless_map()), so that the pump input u = C x
  ///     + D y equals the outgoing controller's u exactly when C has full row rank, and the state
  ///     that achieves it starts the smallest transient the controller can give on its own;
  ///   Transfer::MinimumNorm: x is the minimum-norm least-squares solution of the same equation
  ///     (complete orthogonal decomposition of C); depends on the realisation (kept for comparison);
  ///   Transfer::Correct: the state it has (warm: it ran in parallel on the measured signal) plus
  ///     the least-energy correction that makes u continuous: x + T (u_from - D y - C x), T =
  ///     bumpless_map();
  ///   Transfer::Keep: the controller state is kept as it is (at rest for a cold start, or warm
  ///     when it ran in parallel).
  /// A static gain (no states) keeps its D y.
  /// Errors: InputError ("cfd.control.schedule.files") when the sizes differ.
  enum class Transfer { Bumpless, MinimumNorm, Correct, Keep };
  void take_over(const DiscreteLoop& from, const Eigen::VectorXd& y, Transfer transfer);
  /// The bumpless transfer's map T (states x outputs): x = T r is the solution of
  ///   minimise x^T W x subject to C x = r,   W = int_0^inf e^{-2 s t} e^{A^T t} C^T C e^{A t} dt,
  /// the energy of the controller's free response u(t) = C e^{A t} x, discounted at the rate
  /// 2 s with s = max(0, alpha(A) + kBumplessDiscountMargin) (alpha: the spectral abscissa; s = 0,
  /// the plain output energy, for a stable controller). The result does not depend on the
  /// controller's realisation (W transforms as a quadratic form). Computed on first use, by the
  /// null-space method (W is never inverted: it is nearly singular along weakly observable
  /// directions): T = C^+ - N (N^T W N)^+ N^T W C^+, N an orthonormal basis of ker C. Why not the
  /// minimum-norm state C^+ r alone: in the unbalanced realisations of full-order controllers,
  /// C^+ r can excite directions whose free response grows by orders of magnitude after the
  /// switch, enough to drive the flow nonlinear (bench/bumpless_free_response.py prints both
  /// states' growth for a family; docs/results.md).
  /// References: Turner & Walker, Linear quadratic bumpless transfer, Automatica 36 (2000)
  /// 1089–1101 (a quadratic cost on the incoming controller's output after the switch).
  const Eigen::MatrixXd& bumpless_map() const;
  /// s - alpha(A) for an unstable controller (1 / time unit): its growth discounted with a margin.
  static constexpr double kBumplessDiscountMargin = 1e-2;
  /// Scheduled control by interpolation (loop.hpp): the loop of the controller
  ///   K(w) = sum_i w_i K_i   (parallel connection: x = [x_0; ...; x_{n-1}], A = blockdiag(A_i),
  ///                           B = [B_i], C = [w_0 C_0 ... w_{n-1} C_{n-1}], D = sum_i w_i D_i)
  /// in series with the common pumps, assembled from the members' own discretisations without a
  /// new matrix exponential: over a step the controller rows do not depend on (C, D), and the pump
  /// rows are linear in them, so they are the w-weighted sums of the members' pump rows (exact
  /// for the same pumps and dt). The state is at rest. Members: loops built with the same pump
  /// model and dt, the same inputs and outputs; w: one weight per member.
  /// Errors: InputError ("cfd.control.schedule.files") when the sizes differ.
  static DiscreteLoop interpolated(const std::vector<DiscreteLoop>& members, const std::vector<double>& w);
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
  Eigen::MatrixXd ak_, ck_, dk_, bk_;
  mutable Eigen::MatrixXd bumpless_map_;  // on first use (bumpless_map())
  Eigen::MatrixXd phi_, gam0_, gam1_;
  Eigen::VectorXd pending_a_;
  double pc_;
  DiscreteLoop() = default;
};

// The proportional law of eq. (33), v_w = -k tau (tau = lower-wall shear perturbation).
//
// SIGN and NET FLUX (reading of the paper, measured; hinflow keeps eq. (33) literally, the user picks k;
// bench/bench_proportional prints every number here, README "The nonlinear solver" discusses them):
//   * k > 0, the printed "v_w = -0.005 du/dy" with the paper's conventions (eq. (5): v = -psi_x,
//     v_w > 0 blowing): suction where the shear is high. With its net flux and a sharp window over
//     [9 pi, 17 pi] it runs at every resolution, but is physically unstable above k* ~ 0.0012: a mode at
//     the downstream end of the window grows at 0.05 (k = 0.0025) and 0.15-0.19 (k = 0.005) per unit
//     time, converged on 384 x 33 ... 1536 x 65 and independent of dt, and the linear channel model
//     closed with the same law has the same eigenvalue (0.052, 0.16). It does not reduce the shear.
//   * k < 0 (blowing where the shear is high) reduces the shear. With zero net flux it is stable for
//     every gain tried (0.0025 ... 0.1 in magnitude). With the net flux, the DNS fails within a few time
//     units at every gain and resolution, at the downstream end of the window, with growth rates that
//     rise with the resolution (1.4-4.7, 2.5-18, 2-114 per unit time on 384 x 33, 768 x 49, 1536 x 65);
//     the linear channel model with the same law has no such eigenvalue (M up to 40, delta down to
//     pi/24): a property of this discretisation of the law, not of the linear flow. The growing mode is
//     the flow-rate mode of the channel, whose wall value the law ties to its wall shear.
//   The examples use k = -0.005 with zero net flux (cfd_proportional.toml, a DEVIATION from the paper) and
//   keep the printed law in cfd_proportional_printed.toml; the divergence test uses the printed law's
//   real threshold (tests/cli/test_simulate.sh).
struct ProportionalLaw {
  double k = 0.005;       ///< v_w = -k tau
  double x_start = 0, x_end = 8.0 * 3.14159265358979323846;
  /// Length of a smooth (C-infinity) taper of the gain at both ends of [x_start, x_end]; 0 = sharp
  /// (eq. (33) as written: the jump of v_w makes the wall shear singular at the window ends, which the
  /// implicit coupling handles; its Fourier representation converges slowly, test_mass_balance).
  double taper = 3.14159265358979323846 / 2;
  /// Remove the net mass flux of v_w over the window (subtract w(x) * mean). The paper's law has a
  /// net flux, which leaves through the fringe (close_in_fringe; tests/cfd/test_mass_balance.cpp);
  /// with k < 0 it fails in this solver (see above).
  bool zero_mass_flux = false;
};

/// g(x_i) = -int_0^x v_w dx with v_w = -k w(x) tau on [x_start, x_end] (w: taper) (trapezoidal rule), closed in the fringe.
Eigen::VectorXd proportional_wall(const ChannelDns& dns, const ProportionalLaw& law, const Eigen::VectorXd& tau);

/// The law (33) solved together with the flow at t^{n+1} (implicit coupling): after a step with the
/// known part of the wall value, the wall shear on the window points is tau = tau0 + R tau (R: the
/// step's exact wall response to the law's own wall value, one matrix per step kind), so
/// tau = (I - R)^{-1} tau0 and the law's wall value is added by superposition.
/// Errors: InputError ("cfd.control.x_start/x_end") when no grid point lies in the window.
/// Linear growth rate of the closed loop flow + law: from random noise of amplitude
/// 1e-12 in psi' (seed given), no inlet disturbance, the nonlinear terms negligible; the rate is the
/// least-squares slope of ln max_x |tau| over the second half of the run, which ends at t_end or when
/// max |tau| exceeds 1e-4 (still linear). x_peak: where max |tau| sits at the end.
struct LoopGrowth {
  double rate = 0, x_peak = 0, t_fit_begin = 0, t_fit_end = 0;
};
LoopGrowth proportional_loop_growth(const DnsOptions& o, const ProportionalLaw& law, double t_end, unsigned seed);

class ProportionalLoop {
 public:
  ProportionalLoop(const ChannelDns& dns, const ProportionalLaw& law);
  /// After dns.step(): adds the law's wall value for t^{n+1}; bdf2 = the kind of the step just taken.
  void apply(ChannelDns& dns, bool bdf2) const;
  const std::vector<int>& window() const { return window_; }

 private:
  ProportionalLaw law_;
  std::vector<int> window_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu1_, lu2_;
};

}  // namespace hinflow::cfd
