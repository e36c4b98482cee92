#pragma once
// hinflow::cfd — closed-loop simulation driver: configuration, run, outputs, checkpoints.
//
// Purpose
//   read_simulation_config() reads the [cfd] section (every key documented in
//   examples/cfd_*.toml); run_simulation() builds the solver (solver.hpp), the inlet
//   Orr–Sommerfeld modes (eq. (31)), the upstream disturbance panel pair, the actuator
//   panel pairs with pumps (eqs. (18)–(20)), the sensors and the controller (none, a
//   state-space file, a static gain, the proportional law (33), or the adaptive FXLMS feedforward
//   controller of control/fxlms.hpp), and integrates.
// Outputs (all with provenance: configuration, version, git revision)
//   OUT/simulation.h5  time series /series/{t, sensor_shear, q, u, max_abs_wall_velocity,
//                      max_abs_wall_shear (both over x < L), re (the Re of the solver's operators),
//                      active_member (type scheduled)}, wall profiles
//                      /wall/{x, t, shear, v} at cfd.output.wall_times, grid, summary attributes
//   OUT/fields.h5 + OUT/fields.xmf   field snapshots (u', v', psi', u total) for ParaView
//   OUT/checkpoint.h5  complete state (solver, controller, time series so far); restart with
//                      RunOptions::restart continues bit-identically
//   OUT/summary.json   status, timings, sensor rms and max |v_w|, max |tau| (x < L) over the
//                      last quarter of the run; the amplitude at each forcing omega per sensor
//                      and, with cfd.output.reference, the reduction against it (probes.hpp)
//                      With cfd.reynolds_drift: "reynolds" (initial, final, min, max Re of the series,
//                      the number of operator updates, the mean wall time of one update); type
//                      scheduled: "schedule" (switch times, the member switched to, and per quarter
//                      of the series the member active longest and every member's fraction)
// Errors
//   InputError for configuration problems (names the key) and for an output folder that cannot
//   be created or written (checked before the solver is set up); divergence is not an exception:
//   RunResult::diverged with time and place, the last checkpoint is kept.
//   io::Interrupted after SIGINT/SIGTERM (io/interrupt.hpp): the flag is checked between time
//   steps; the run stops there, writes the checkpoint and every output so far (status
//   "interrupted"), then throws (the CLI exits with 128 + signal).
// Faults
//   Every file is written under a hidden temporary name and renamed when complete, so a run killed
//   at any moment (SIGKILL) leaves only complete files; --restart DIR/checkpoint.h5 continues from
//   the last checkpoint bit-identically (field snapshots taken before it included).
// References
//   Baramov, Tutty & Rogers, IEEE TCST 12(5), 2004, Section III-C, eqs. (18)–(20), (27)–(33).
#include <string>
#include <vector>

#include "hinflow/cfd/actuation.hpp"
#include "hinflow/cfd/solver.hpp"
#include "hinflow/io/config.hpp"

namespace hinflow::cfd {

enum class ControlType { None, StateSpace, Gain, Proportional, Fxlms, Scheduled };

/// [cfd.reynolds_drift]: a Reynolds number that changes during the run, Re(t) piecewise linear
/// through (times[i], re[i]), constant before the first and after the last point. Empty: the run
/// stays at cfd.re. With a drift, cfd.re is not used: the run starts at Re(0).
/// Operator update rule (ClosedLoop): every update_every solver steps n, Re_new = Re(t^{n+1}) (the
/// time the implicit step solves at, t^{n+1} = (n + 1) dt) is compared with the Re of the current
/// operators; they are rebuilt at Re_new when |Re_new - Re_op| > tolerance Re_op (tolerance 0:
/// whenever Re has changed at all). The operators then lag Re(t) by at most the tolerance.
struct ReynoldsDrift {
  std::vector<double> times, re;
  int update_every = 1;
  double tolerance = 0.005;
  bool enabled() const { return !times.empty(); }
  /// Re(t) (piecewise linear); re_constant when there is no drift.
  double at(double t, double re_constant) const;
};

/// How the incoming member of a scheduled controller starts at a switch (see loop.hpp).
enum class ScheduleTransfer { Auto, Bumpless, MinimumNorm, Warm, WarmBumpless, None };
/// Every transfer, in the order cfd.control.schedule.transfer lists their names.
inline constexpr ScheduleTransfer kScheduleTransfers[] = {ScheduleTransfer::Auto,        ScheduleTransfer::Bumpless,
                                                          ScheduleTransfer::MinimumNorm, ScheduleTransfer::Warm,
                                                          ScheduleTransfer::WarmBumpless, ScheduleTransfer::None};
/// The configuration's name of a transfer (cfd.control.schedule.transfer).
std::string schedule_transfer_name(ScheduleTransfer t);
/// Warm and WarmBumpless run every member in parallel on the measured signal.
inline bool runs_warm(ScheduleTransfer t) { return t == ScheduleTransfer::Warm || t == ScheduleTransfer::WarmBumpless; }

/// How a scheduled controller follows the measured Re (loop.hpp): switch between members at the
/// midpoints of their design Re (with a state transfer), or interpolate between neighbouring members.
enum class ScheduleMethod { Switch, Interpolate };

/// [cfd.control.schedule]: a family of state-space controllers, member i designed at re[i]
/// (increasing), switched or interpolated on the measured Reynolds number (loop.hpp).
struct ScheduleOptions {
  std::vector<std::string> files;
  std::vector<double> re;
  ScheduleMethod method = ScheduleMethod::Switch;
  /// method interpolate: the fraction of each interval between neighbouring design Re over which
  /// the members are blended, centred on its midpoint (1: linear over the whole interval; below 1
  /// each member runs alone on the rest of its own half, where its certificate holds)
  double blend = 1.0;
  double hysteresis = 0.01;         ///< relative half-width of the band around each switching Re
  double measurement_error = 0.0;   ///< the scheduler sees Re (1 + measurement_error)
  ScheduleTransfer transfer = ScheduleTransfer::Auto;  ///< Auto: warm_bumpless if every member is stable, else bumpless
  /// a measured Re outside [re.front(), re.back()] (cfd.re, cfd.reynolds_drift.re, with the
  /// measurement error): false (default) refuses the run naming the key, true runs the nearest
  /// member there with a warning (stderr, summary.json "warnings")
  bool nearest_outside = false;
};

/// [cfd.control.fxlms]: the adaptive feedforward controller (control/fxlms.hpp) in the loop. The
/// secondary-path model is the u -> y block of the design's generalised plant (plant.mat: its last
/// ncon inputs, its last nmeas outputs): plant measurement row i <-> cfd.sensors.x[sensor_order[i]],
/// plant input j <-> the pump of cfd.actuators.x0[actuator_order[j]], the routing of a state-space
/// controller. Its outputs drive the pumps held over sample_every steps (zero-order hold).
struct FxlmsConfig {
  std::string plant;
  int reference_sensor = 0;        ///< index into cfd.sensors.x
  std::vector<int> error_sensors;  ///< indices into cfd.sensors.x, each routed in sensor_order
  int taps = 0;                    ///< 0: the rule (loop.cpp, schema)
  double step_size = 0;            ///< 0: the rule
  double step_fraction = 0.15;     ///< the rule's step_size = step_fraction * control::step_bound
  int sample_every = 10;
  double leakage = 0;
  bool neutralise_feedback = true;
  double start = 0;                ///< adaptation starts at this time
};

/// What the FXLMS controller of a run resolved to (summary.json "fxlms").
struct FxlmsSummary {
  int taps = 0, sample_every = 0, model_states = 0, settling = 0;
  double step_size = 0, step_bound = 0, ts = 0, delay = 0, group_velocity = 0, primary_delay = 0, start = 0;
  bool neutralise = false, taps_rule = false, step_rule = false;
  int reference_sensor = 0;
  std::vector<int> error_sensors;
  double weight_norm = 0;  ///< Frobenius norm of the weights at the end
};

/// [cfd.env]: the stepping interface of the Python module (python/hinflow, ChannelEnv).
struct EnvOptions {
  int steps_per_action = 10;     ///< solver steps per action (the action is held over them)
  double action_bound = 1e-5;    ///< pump inputs are clipped to [-bound, bound]
  double reward_x_start = 0;     ///< reward window: -mean tau'^2 over [start, end] on the grid
  double reward_x_end = 0;
  bool random_phase = false;     ///< reset draws the inlet modes' phases
};

/// One block of a cascade ([cfd.blocks]): a copy of the configuration's own routed sensors and
/// actuators (block 1) shifted downstream by `shift`, with its own state-space controller.
/// read_simulation_config appends every block's sensors and actuators to cfd.sensors.x /
/// cfd.actuators.x0 and to the routing, so block b's controller inputs are the entries
/// [first_sensor, first_sensor + sensors) of sensor_order and its outputs the entries
/// [first_actuator, first_actuator + actuators) of actuator_order; the loop's controller is the
/// block-diagonal of the blocks' (control::append): each block sees only its own sensors, the
/// blocks interact only through the flow.
struct ControlBlock {
  double shift = 0;            ///< 0 for block 1
  std::string file;            ///< the controller .mat (A, B, C, D)
  int first_sensor = 0, sensors = 0, first_actuator = 0, actuators = 0;
  double start = 0, end = 0;   ///< extent along x: its sensors and its panels' edges
};

struct SimulationConfig {
  DnsOptions dns;
  ReynoldsDrift drift;
  double t_end = 100;
  // inlet Orr–Sommerfeld modes, eq. (31)
  std::vector<double> inflow_alpha_r, inflow_amplitude, inflow_phase;
  int os_n = 120;
  bool init_with_modes = true;
  // upstream disturbance panel pair: q_d(t) = amplitude sin(omega t)
  bool disturbance_enabled = false;
  PanelPairGeometry disturbance_geometry;
  double disturbance_omega = 0.22, disturbance_amplitude = 1e-4;
  // actuators, pumps, sensors, controller
  std::vector<PanelPairGeometry> actuators;
  PumpModel pump;
  std::vector<double> sensor_x;
  ControlType control = ControlType::None;
  std::string control_file;
  ScheduleOptions schedule;  ///< type scheduled
  std::vector<int> sensor_order, actuator_order;
  double gain = 0;
  ProportionalLaw proportional;
  double control_start = 0;
  FxlmsConfig fxlms;
  /// [cfd.blocks]: empty without a cascade; otherwise block 1 (shift 0, cfd.control.file) first.
  std::vector<ControlBlock> blocks;
  // output
  int series_every = 10;
  std::vector<double> wall_times, field_times;
  double checkpoint_every = 0;  // 0: only at the end
  /// An uncontrolled run's folder (cfd.output.reference): summary.json then holds the measured
  /// reduction against it per sensor (probes.hpp). "": none.
  std::string reference;
  double max_shear = 2.0;       // divergence: |shear perturbation| above this (mean shear is 2)
  EnvOptions env;
  std::vector<std::string> warnings;  ///< found while reading (a measured Re outside the schedule's range)
};

/// Reads [cfd] through the schema (cfd/schema.hpp: types, defaults, ranges) and checks the
/// cross-key conditions; InputError naming the key. Reads nothing outside [cfd].
SimulationConfig read_simulation_config(io::Config& cfg);

/// [cfd.blocks]: every block's controller file exists and has the inputs and outputs of its block's
/// routing; InputError naming the key, the block and the file. run_simulation calls it before it
/// writes anything (read_simulation_config checks only the placement, so that `hinflow config
/// check` needs no controller files).
void check_block_controllers(const SimulationConfig& cfg);

struct RunOptions {
  std::string out_dir;
  std::string restart;  ///< checkpoint file to continue from ("" = fresh start)
  bool progress = true;
};

struct RunResult {
  /// what the user should know (SimulationConfig::warnings, an FXLMS step past its bound); the
  /// command prints each on stderr, summary.json "warnings" holds them
  std::vector<std::string> warnings;
  bool diverged = false;
  bool interrupted = false;  ///< SIGINT/SIGTERM: run_simulation throws io::Interrupted after writing everything
  double t_reached = 0;
  double t_fail = 0, x_fail = 0;
  std::string message;
  long steps = 0;
  double wall_seconds = 0, ms_per_step = 0;
  std::vector<double> sensor_rms;  ///< rms of each sensor shear over the last quarter of the run
  std::vector<double> forcing_omega;  ///< ClosedLoop::forcing_omega
  Eigen::MatrixXd sensor_amplitude;   ///< sensors x forcing_omega, last quarter (probes.hpp)
  std::vector<bool> fed_back;         ///< per sensor: read by the controller
  double max_wall_velocity = 0;    ///< max |v_w| over x < L and the last quarter of the run (series samples)
  double max_wall_shear = 0;       ///< max |wall shear perturbation| over x < L, same samples
  bool has_fxlms = false;
  FxlmsSummary fxlms;              ///< cfd.control.type = "fxlms": the resolved choices
  // cfd.reynolds_drift: operator updates over the whole run (restarts included) and the wall time
  // of those done by this process
  long re_updates = 0;
  long re_updates_timed = 0;
  double re_update_seconds = 0;
  // type scheduled: the switches (time, member switched to) over the whole run
  std::vector<double> switch_t;
  std::vector<int> switch_to;
  std::string schedule_transfer;  ///< the transfer the scheduler used (Auto resolved)
};

/// Runs the simulation; writes the outputs listed above. resolved_toml goes into every file.
RunResult run_simulation(const SimulationConfig& cfg, const RunOptions& opt, const std::string& resolved_toml);

}  // namespace hinflow::cfd
