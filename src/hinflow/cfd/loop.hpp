#pragma once
// hinflow::cfd::ClosedLoop — the channel with everything in its loop, one time step at a time.
//
// Purpose
//   The state of a run between two time steps and the step itself: the solver (solver.hpp) with
//   its inlet Orr–Sommerfeld modes (eq. (31)), the upstream disturbance pair, the actuator pairs
//   with their pumps (eqs. (18)–(20)), the point sensors and the controller (none, a state-space
//   file, a static gain, or the proportional law (33)), solved together with the flow at t^{n+1}
//   (the implicit coupling of DiscreteLoop::solve_implicit and ProportionalLoop). run_simulation
//   (simulate.hpp) drives it to t_end and writes the outputs; the Python stepping interface
//   (python/, ChannelEnv) drives it one action at a time.
//
//   FXLMS (cfd.control.type = "fxlms", control/fxlms.hpp): every cfd.control.fxlms.sample_every steps
//   (step counts divisible by it) the controller takes the reference and error sensor samples and
//   gives pump inputs, held over the next sample_every steps (zero-order hold) and integrated
//   exactly by pumps of its own, like the external actions below. Its secondary-path model is the
//   u -> y block of the design's plant, discretised at Ts = sample_every dt; the taps and the step
//   size default to the rules of the schema (cfd/schema.cpp), resolved here (fxlms_summary()).
//
//   External actions (enable_external_actions): pump inputs u_a given from outside, one per
//   actuator, held constant over each step (zero-order hold), in the units of a controller's
//   output (the .mat controllers' u). Their pumps are integrated exactly and their panel
//   amplitudes are added to the wall value before the step, so with a controller inside they add
//   to its pump inputs (the pumps are linear: q = q_K + q_a). With u_a = 0 the run is the run
//   without external actions, bit for bit.
//
//   Reynolds drift (cfd.reynolds_drift, simulate.hpp: the update rule). At an operator update the
//   solver's nu-dependent operators are rebuilt (ChannelDns::set_reynolds), and with them
//   everything in the loop that depends on them: the implicit-coupling matrices resp1_/resp2_
//   (the sensors' answer to a unit panel amplitude within one step) and the proportional law's
//   factorised coupling. The inlet modes: the upstream source that forces the channel does not
//   know Re, so its FREQUENCY omega stays fixed (the omega that cfd.inflow.alpha_r gives at the
//   initial Re); the inflow at the new Re is the spatial Orr–Sommerfeld TS mode at the same omega
//   (stability::OrrSommerfeld(re).spatial_mode(omega): a new complex alpha and shape phi), with
//   the same amplitude (max |u'| at the inlet) and phase. The update is a function of the step
//   count alone (Re(t^{n+1}) with t^{n+1} = (n + 1) dt, checked every update_every steps), and the
//   checkpoint holds the Re of the operators, so a restart rebuilds exactly the operators of the
//   straight run and continues bit-identically.
//
//   Scheduled control (cfd.control.type = "scheduled"). Members K_0 .. K_{M-1}, designed at
//   Re_0 < ... < Re_{M-1}, all with the routing of cfd.control.sensor_order / actuator_order. The
//   scheduler reads the measured Re, Re_m = Re_op (1 + measurement_error) (Re_op: the Re of the
//   solver's current operators, the rig's Re from its flow rate and temperature), before every
//   step. Member i is active on [b_{i-1}, b_i] with b_i = (Re_i + Re_{i+1}) / 2, the midpoints of
//   neighbouring design points; a switch from i to i + 1 happens when Re_m > b_i (1 + h), from i to
//   i - 1 when Re_m < b_{i-1} (1 - h) (h = cfd.control.schedule.hysteresis, default 1 %): Re
//   hovering at a boundary does not make the scheduler chatter. The first member is the one whose
//   interval holds Re_m(0). At a switch the pumps continue (their state is physical) and the
//   incoming controller starts (cfd.control.schedule.transfer; the default, auto, is warm_bumpless
//   when every member is stable and bumpless otherwise: measured best, docs/results.md):
//     bumpless: its state x solves C_new x + D_new y = u_old (the pump input u is continuous at the
//               switch when C_new has full row rank) and, among those, gives the least energy of
//               the new controller's own free response C_new e^{A_new t} x
//               (DiscreteLoop::bumpless_map: realisation-independent);
//     min_norm: the minimum-norm solution of the same equation, for comparison: continuous u, but
//               it depends on the realisation, and in full-order realisations its free response
//               can grow by orders of magnitude (bench/bumpless_free_response.py, docs/results.md);
//     warm:     every member runs in parallel on the measured sensor signal all the time (each
//               advanced exactly like the active one, only the active one's u reaches the pumps),
//               so the incoming one starts from the state it reached on the measured signal, with
//               no transient of its own; needs members that are stable themselves (checked:
//               InputError otherwise), since the inactive ones run open loop. u jumps by the
//               difference of the two members' outputs (measured: more than bumpless, see
//               tests/cfd/test_drift.cpp);
//     warm_bumpless: warm, and at the switch the incoming state x_w moved by the least-energy
//               correction that makes u continuous (DiscreteLoop::Transfer::Correct):
//               x = x_w + T (u_old - D_new y - C_new x_w), T = DiscreteLoop::bumpless_map;
//     none:     its state at rest (cold start), for comparison: u jumps to D_new y.
//   Interpolation (cfd.control.schedule.method = "interpolate") instead of switching: every member
//   runs on the measured sensor signal (stable members only, checked), and the pumps get
//     u = (1 - l) u_i + l u_{i+1},  Re_i <= Re_m <= Re_{i+1},  l = (Re_m - Re_i) / (Re_{i+1} - Re_i)
//   (member 0 below Re_0, the last above its Re; with cfd.control.schedule.blend = b < 1, l goes from
//   0 to 1 across the zone of width b (Re_{i+1} - Re_i) centred on the midpoint, and each member
//   runs alone on the rest of its interval). That is ONE controller in a common realisation,
//   K(Re) = (A, B, C(Re), D(Re)) with A = blockdiag(A_i), B = [B_i] fixed and C, D piecewise linear
//   in Re (DiscreteLoop::interpolated), equal to member i at Re_i. Nothing is switched: when Re_m
//   changes (at an operator update) only the output rows change, the state runs on, and u moves by
//   (dC x + dD y), proportional to the change of Re. Its frozen-Re guarantee is not a member's: at Re
//   between Re_i and Re_{i+1}, K(Re) is guaranteed where gamma(P_j, K(Re)) < 1 on the generalised
//   plant of the member j whose sub-interval holds Re (bench/schedule_interpolation_gamma.py
//   computes it on a grid of l; for the bench's dense families it is finite, so the frozen loop
//   with the nominal plant is stable, but above 1 between the members: no robustness certificate
//   there, docs/results.md); with blend b < 1 the members run alone outside the blend zones,
//   where their own certificates hold, so the uncertified part shrinks to the zones (a fraction b
//   of the range). Slowly varying: with every frozen loop exponentially stable and
//   K(Re) Lipschitz in Re, the loop is exponentially stable for |dRe/dt| below a bound
//   (slowly varying systems; Desoer 1969, Ilchmann, Owens & Pratzel-Wolters 1987); no dwell-time
//   condition arises, since nothing jumps.
//   Why the switched loop stays stable while Re drifts slowly. For a frozen Re in member i's
//   interval, the loop with K_i is exponentially stable (each member is designed to stabilise the
//   plant near its design Re, and its robustness margin covers the interval, by design of the
//   family), so it has a quadratic Lyapunov function V_i with
//   c1 |z|^2 <= V_i <= c2 |z|^2 and dV_i/dt <= -2 lambda_0 V_i. At a switch the state z (flow,
//   pumps, controller) is continuous except for the controller part, which the transfer resets;
//   V jumps at most by a factor mu >= 1 (V_j <= mu V_i at the switch; mu contains c2/c1 and, with
//   bumpless transfer, the norm of the reset map). Hespanha & Morse (1999): the switched system is
//   exponentially stable for every switching signal with average dwell time
//   tau_a > ln(mu) / (2 lambda_0), i.e. N(t0, t) <= N0 + (t - t0) / tau_a switches in any interval.
//   The Re(t) drift itself adds a slowly varying plant; with |dRe/dt| small the frozen-time
//   argument holds (slowly varying systems, the rate below a bound set by lambda_0 and the
//   sensitivity of V to Re). A slow drift crosses each boundary once per passage, and the
//   hysteresis band keeps a noisy or hovering Re_m from switching back within the time Re needs to
//   move by 2 h b_i, so the number of switches is far below the dwell-time bound: over a ramp of
//   duration T from Re_a to Re_b there are at most M - 1 switches, tau_a = T / (M - 1). The bound
//   is a sufficient condition, not computed here (lambda_0 and mu are not known for the DNS); it
//   says what to keep small: the drift rate and the jump of u at a switch (bumpless transfer).
// Errors
//   InputError for a controller file that does not match the routing (names the key), for a
//   checkpoint that does not match the configuration (names the file and the dataset).
// References
//   Baramov, Tutty & Rogers, IEEE TCST 12(5), 2004, Section III-C, eqs. (18)–(20), (27)–(33).
//   Hespanha & Morse, Stability of switched systems with average dwell-time, Proc. 38th IEEE CDC,
//   1999, 2655–2660.
//   Desoer, Slowly varying system x' = A(t) x, IEEE TAC 14 (1969) 780–781; Ilchmann, Owens &
//   Pratzel-Wolters, Sufficient conditions for stability of linear time-varying systems, Systems &
//   Control Letters 9 (1987) 157–163.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "hinflow/cfd/actuation.hpp"
#include "hinflow/cfd/simulate.hpp"
#include "hinflow/cfd/solver.hpp"
#include "hinflow/control/fxlms.hpp"
#include "hinflow/io/h5.hpp"
#include "hinflow/stability/orr_sommerfeld.hpp"

namespace hinflow::cfd {

/// Where and how a state failed the divergence test (NaN, or |wall shear perturbation| above
/// cfd.divergence.max_shear).
struct Divergence {
  double t = 0, x = 0, max_shear = 0;
  long step = 0;
};

class ClosedLoop {
 public:
  /// Builds the solver, inlet modes, panels, pumps, sensors and controller of cfg and sets the
  /// initial state (the inlet modes continued downstream when cfd.inflow.initialise).
  explicit ClosedLoop(const SimulationConfig& cfg);

  const SimulationConfig& config() const { return cfg_; }
  const ChannelDns& dns() const { return dns_; }
  double time() const { return dns_.time(); }
  long step_count() const { return dns_.step_count(); }
  int sensors() const { return int(cfg_.sensor_x.size()); }
  int actuators() const { return int(cfg_.actuators.size()); }
  /// The frequencies the flow is forced at: the inlet modes' omega (those of nonzero amplitude)
  /// and the disturbing pair's, in that order (probes.hpp).
  std::vector<double> forcing_omega() const;
  /// Per sensor: read by the controller (statespace/gain: listed in cfd.control.sensor_order).
  std::vector<bool> fed_back() const;
  /// True when a state-space controller (scheduled or not), a static gain or the FXLMS controller runs inside.
  bool controller_inside() const { return loop_on_ || fx_ != nullptr; }
  /// cfd.control.type = "fxlms": the resolved choices and the weight norm now (nullopt otherwise).
  std::optional<FxlmsSummary> fxlms_summary() const;
  /// The FXLMS controller (nullptr unless cfd.control.type = "fxlms").
  const control::Fxlms* fxlms() const { return fx_.get(); }
  /// The Reynolds number of the solver's current operators.
  double reynolds() const { return dns_.reynolds(); }
  /// Type scheduled: the active member (index into cfd.control.schedule.files); -1 otherwise.
  int active_member() const { return active_; }
  /// Operator updates so far (cfd.reynolds_drift; restarts included), and the count and wall time
  /// of those done in this process.
  long reynolds_updates() const { return re_updates_; }
  long reynolds_updates_timed() const { return re_timed_; }
  double reynolds_update_seconds() const { return re_seconds_; }
  /// Type scheduled: the switches so far (time of the state the switch happened at, new member).
  const std::vector<double>& switch_times() const { return switch_t_; }
  /// The state transfer at a switch (cfg.schedule.transfer with Auto resolved).
  ScheduleTransfer transfer() const { return transfer_; }
  const std::vector<int>& switch_members() const { return switch_to_; }

  /// Sensor shears du'/dy at every cfd.sensors.x, at the current state.
  Eigen::VectorXd sensor_shear() const { return dns_.wall_shear_at(probe_); }
  /// The controller's inputs routed from the sensor shears (zeros without a controller inside).
  Eigen::VectorXd controller_input(const Eigen::VectorXd& sensor_shear) const;
  /// Panel amplitude q and pump input u of each actuator (summed over the routing), at the
  /// current state for the sensor sample y (of sensor_shear()); the external actions included.
  void actuator_state(const Eigen::VectorXd& sensor_shear, Eigen::VectorXd& q, Eigen::VectorXd& u) const;
  /// The divergence test on the current state, with its wall shear tau (dns().wall_shear()).
  std::optional<Divergence> divergence(const Eigen::VectorXd& tau) const;

  /// Advances one step dt; sensor_shear is sensor_shear() at the current state.
  void step(const Eigen::VectorXd& sensor_shear);

  /// External pump inputs (see above); from then on step() takes them from set_external_action.
  void enable_external_actions();
  bool external_actions() const { return ext_ != nullptr; }
  /// u_a for the next steps, one per actuator (InputError for the wrong count or a NaN).
  void set_external_action(const Eigen::VectorXd& u);
  const Eigen::VectorXd& external_action() const { return ext_u_; }

  /// Back to the initial state (time 0, pumps and controller at rest). With phases (one per inlet
  /// mode) the inlet modes get these phases (the initial field and the fringe's inflow state).
  void reset(const std::vector<double>* phases = nullptr);
  /// The inlet modes' phases (one per mode) from now on, the state unchanged.
  void set_phases(const std::vector<double>& phases);

  /// Writes / reads the complete state (solver, controller, pumps, external pumps) into / from an
  /// open checkpoint file; a restored run continues bit-identically. read_state checks every
  /// dataset against this configuration (InputError naming path and dataset).
  void write_state(io::H5Writer& w) const;
  void read_state(const io::H5Reader& r, const std::string& path);

 private:
  std::vector<InflowMode> inflow_modes(const std::vector<double>& phases) const;
  void setup_fxlms();
  void build_responses(bool sbdf1);
  void update_reynolds(double re, bool timed);
  int schedule_target(double re_measured, int current) const;
  /// Type scheduled: the Re the scheduler sees (the operators' Re with cfd.control.schedule.measurement_error).
  double measured_re() const;
  std::vector<double> schedule_weights(double re_measured) const;
  /// Method interpolate: loop_ becomes the members' weighted sum at re_measured, its state kept.
  void interpolate_at(double re_measured);
  void switch_member(int j, const Eigen::VectorXd& yin);

  SimulationConfig cfg_;
  ChannelDns dns_;
  std::vector<stability::OsMode> os_modes_;  // the inlet modes' Orr-Sommerfeld solutions at the current Re
  std::vector<double> os_omega_;             // their frequencies, fixed while Re drifts
  std::vector<double> phases_;               // the inlet modes' current phases
  std::vector<Eigen::VectorXd> shapes_;  // panel-pair wall shapes l(x) of the actuators
  Eigen::VectorXd dshape_;               // the disturbance pair's
  bool loop_on_ = false;
  DiscreteLoop loop_;                    // [controller; pumps]
  Eigen::MatrixXd resp1_, resp2_;        // routed sensors x routed actuators: SBDF1 / SBDF2 step
  bool resp1_stale_ = false;             // after a Re update, until the next SBDF1 step needs it
  std::unique_ptr<ProportionalLoop> prop_;
  ChannelDns::WallProbe probe_;
  Eigen::VectorXd q_;                    // the routed actuators' q of the last feedback solve
  std::unique_ptr<DiscreteLoop> ext_;    // pumps of the external actions
  Eigen::VectorXd ext_u_;
  std::unique_ptr<control::Fxlms> fx_;   // FXLMS controller
  std::unique_ptr<DiscreteLoop> fx_pumps_;  // its pumps, one per actuator
  Eigen::VectorXd fx_u_;                 // its pump inputs, per actuator, held over a sample
  std::vector<int> fx_err_;              // error sensors (indices into sensor_x)
  FxlmsSummary fx_info_;
  ChannelDns::State initial_;
  // type scheduled: every member's [controller; pumps]; loop_ is the active one (bank_[active_] is
  // its state at the last switch away from it)
  std::vector<DiscreteLoop> bank_;
  int active_ = -1, initial_member_ = -1;
  ScheduleTransfer transfer_ = ScheduleTransfer::Bumpless;
  bool interpolate_ = false;        // cfd.control.schedule.method = "interpolate"
  double interp_re_ = -1;           // the measured Re loop_'s weights were computed at
  std::vector<double> switch_t_;
  std::vector<int> switch_to_;
  long re_updates_ = 0, re_timed_ = 0;
  double re_seconds_ = 0;
};

}  // namespace hinflow::cfd
