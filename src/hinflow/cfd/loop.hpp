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
// Errors
//   InputError for a controller file that does not match the routing (names the key), for a
//   checkpoint that does not match the configuration (names the file and the dataset).
// References
//   Baramov, Tutty & Rogers, IEEE TCST 12(5), 2004, Section III-C, eqs. (18)–(20), (27)–(33).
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
  /// True when a state-space controller, a static gain or the FXLMS controller runs inside.
  bool controller_inside() const { return loop_on_ || fx_ != nullptr; }
  /// cfd.control.type = "fxlms": the resolved choices and the weight norm now (nullopt otherwise).
  std::optional<FxlmsSummary> fxlms_summary() const;
  /// The FXLMS controller (nullptr unless cfd.control.type = "fxlms").
  const control::Fxlms* fxlms() const { return fx_.get(); }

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

  SimulationConfig cfg_;
  ChannelDns dns_;
  std::vector<stability::OsMode> os_modes_;  // the inlet modes' Orr-Sommerfeld solutions, solved once
  std::vector<Eigen::VectorXd> shapes_;  // panel-pair wall shapes l(x) of the actuators
  Eigen::VectorXd dshape_;               // the disturbance pair's
  bool loop_on_ = false;
  DiscreteLoop loop_;                    // [controller; pumps]
  Eigen::MatrixXd resp1_, resp2_;        // routed sensors x routed actuators: SBDF1 / SBDF2 step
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
};

}  // namespace hinflow::cfd
