#include "hinflow/cfd/schema.hpp"

#include <stdexcept>

#include "hinflow/cfd/simulate.hpp"

namespace hinflow::cfd {

std::string schedule_transfer_name(ScheduleTransfer t) {
  switch (t) {
    case ScheduleTransfer::Auto: return "auto";
    case ScheduleTransfer::Bumpless: return "bumpless";
    case ScheduleTransfer::MinimumNorm: return "min_norm";
    case ScheduleTransfer::Warm: return "warm";
    case ScheduleTransfer::WarmBumpless: return "warm_bumpless";
    case ScheduleTransfer::None: return "none";
  }
  throw std::logic_error("schema: unknown cfd schedule transfer");
}

namespace {

// The defaults are SimulationConfig's own (each exists once); lengths are shown as a user writes
// them (io::length_text).
// The reader's choice names (simulate.cpp, read_simulation_config), for the struct's enum defaults.
std::string implicit_name(ImplicitSolve m) { return m == ImplicitSolve::SparseLu ? "sparse_lu" : "precomputed"; }
std::string kernel_name(StepKernel k) { return k == StepKernel::Reference ? "reference" : "fast"; }
std::string control_name(ControlType t) {
  switch (t) {
    case ControlType::None: return "none";
    case ControlType::StateSpace: return "statespace";
    case ControlType::Gain: return "gain";
    case ControlType::Proportional: return "proportional";
    case ControlType::Fxlms: return "fxlms";
    case ControlType::Scheduled: return "scheduled";
  }
  throw std::logic_error("schema: unknown cfd control type");
}

std::vector<double> x0s(const std::vector<PanelPairGeometry>& gs) {
  std::vector<double> out;
  for (const auto& g : gs) out.push_back(g.x0);
  return out;
}

}  // namespace

const io::Section& config_section() {
  static const io::Section section = [] {
    using io::KeyType;
    const SimulationConfig d;
    const PanelPairGeometry panel;  // the actuators' geometry (d.actuators is empty)
    io::Section s("cfd", "nonlinear Navier-Stokes simulation with controllers in the loop (hinflow simulate, Sec. III-C)");
    s.number("re", d.dns.re, "Reynolds number (centre-line velocity, half height); not used with cfd.reynolds_drift").above(0);
    s.number("dt", d.dns.dt, "time step (paper: 0.025); SBDF2, 2nd order").above(0);
    s.number("t_end", d.t_end, "final time").above(0);
    s.length("length", d.dns.length, "physical channel length L (inlet x = 0, outflow x = L)").above(0);
    s.integer("threads", d.dns.threads, "OpenMP threads (0: OMP_NUM_THREADS / all cores)").at_least(0);
    s.string("implicit_solve", implicit_name(d.dns.implicit), {"precomputed", "sparse_lu"},
             "per-mode inverses (fast) or one sparse LU of the same systems (the baseline)");
    s.string("kernel", kernel_name(d.dns.kernel), {"fast", "reference"},
             "time-step kernel: fast (FFTW, fused grid-line passes) or reference (the unfused reference step, the "
             "timing baseline)");

    s.table("reynolds_drift", "a Reynolds number that changes during the run: Re(t) piecewise linear (replaces cfd.re)");
    s.numbers("reynolds_drift.times", d.drift.times,
              "times of the points of Re(t), increasing; Re is constant before the first and after the last (empty: no "
              "drift, the run stays at cfd.re)")
        .at_least(0);
    s.numbers("reynolds_drift.re", d.drift.re, "Re at each of reynolds_drift.times").above(0);
    s.integer("reynolds_drift.update_every", d.drift.update_every,
              "the operators are checked every this many steps and rebuilt at Re(t^{n+1}) when Re has moved by more than "
              "reynolds_drift.tolerance since the last rebuild")
        .at_least(1);
    s.number("reynolds_drift.tolerance", d.drift.tolerance,
             "relative change of Re that triggers an operator rebuild (0: every check at which Re changed)")
        .at_least(0);

    s.table("grid", "collocation grid");
    s.integer("grid.nx", d.dns.nx, "Fourier points over L + fringe length (even; 2/3 de-aliasing)").at_least(8);
    s.integer("grid.ny", d.dns.ny, "Chebyshev-Lobatto points across the channel").at_least(9).at_most(513);

    s.table("fringe", "buffer zone after x = L: outflow damping + inflow state at x = 0");
    s.boolean("fringe.enabled", d.dns.fringe.enabled, "false: periodic channel (verification mode; no inlet modes then)");
    s.length("fringe.length", d.dns.fringe.length, "fringe length").above(0);
    s.number("fringe.rise", d.dns.fringe.rise, "fraction of the fringe over which its strength rises (rise + fall <= 1)").above(0).at_most(1);
    s.number("fringe.fall", d.dns.fringe.fall, "fraction over which it falls back to zero before the inlet").above(0).at_most(1);
    s.number("fringe.strength", d.dns.fringe.strength, "maximum damping rate lambda (1/time); strength * dt < 1").above(0);

    s.table("inflow", "inlet Orr-Sommerfeld modes, eq. (31); omega chosen so that Re alpha = alpha_r");
    s.numbers("inflow.alpha_r", d.inflow_alpha_r, "real wavenumbers of the modes (none: no inlet modes)").above(0);
    s.numbers("inflow.amplitude", d.inflow_amplitude, "max |u'| of each mode at the inlet (one value: the same for all)").at_least(0);
    s.computed("inflow.phase", KeyType::NumberList, "all 0", "phases (radians), one per mode");
    s.integer("inflow.os_n", d.os_n, "Chebyshev order of the Orr-Sommerfeld solver").at_least(20).at_most(1000);
    s.boolean("inflow.initialise", d.init_with_modes, "start from the modes continued downstream (shorter transient)");

    s.table("disturbance_pair", "upstream zero-mass-flux panel pair driven with q_d = amplitude sin(omega t)");
    s.boolean("disturbance_pair.enabled", d.disturbance_enabled, "drive the pair");
    // Literal: PanelPairGeometry::x0 (9pi) is the actuators' default, not this pair's.
    s.length("disturbance_pair.x0", "21.570796326794897", "end of its first panel, eq. (20) (20 + pi/2: the pair starts at x = 20)");
    s.number("disturbance_pair.omega", d.disturbance_omega, "frequency of q_d");
    s.number("disturbance_pair.amplitude", d.disturbance_amplitude, "amplitude of q_d");
    s.length("disturbance_pair.panel_length", d.disturbance_geometry.panel_length, "panel length, eq. (20)").above(0);
    s.length("disturbance_pair.spacing", d.disturbance_geometry.spacing, "start-to-start distance of the two panels (>= panel_length)");
    s.boolean("disturbance_pair.single", d.disturbance_geometry.single, "true: one panel, nonzero mass flux (returned inside the fringe)");
    s.length("disturbance_pair.edge_width", d.disturbance_geometry.edge_width, "0: sharp panel edges (eq. (20)); > 0: each edge of dl/dx spread over this width (C2)")
        .at_least(0);

    s.table("actuators", "actuator panel pairs (eq. (20)), each driven through a pump (18)-(19)");
    s.numbers("actuators.x0", x0s(d.actuators), "x0 of each pair (end of its first panel)");
    s.length("actuators.panel_length", panel.panel_length, "panel length").above(0);
    s.length("actuators.spacing", panel.spacing, "start-to-start distance of the two panels (>= panel_length)");
    s.boolean("actuators.single", panel.single, "true: single panels (nonzero mass flux)");
    s.length("actuators.edge_width", panel.edge_width,
             "0: sharp panel edges (eq. (20)); > 0: each edge of dl/dx spread over this width, centred on it (C2 step; flux "
             "unchanged): a profile the grid resolves, the same as channel.panel_edge_width of the design's model")
        .at_least(0);

    s.table("pump", "eqs. (18)-(19): x_p' = a x_p + b u, q = c x_p (paper: -1, 100, 1)");
    s.number("pump.a", d.pump.a, "pole of the pump (a stable pump)").below(0);
    s.number("pump.b", d.pump.b, "input gain");
    s.number("pump.c", d.pump.c, "output gain");

    s.table("sensors", "lower-wall shear sensors");
    s.numbers("sensors.x", d.sensor_x, "positions, each in [0, cfd.length)").at_least(0);

    s.table("control", "the controller in the loop");
    s.string("control.type", control_name(d.control), {"none", "statespace", "gain", "proportional", "fxlms", "scheduled"},
             "statespace: x' = A x + B y, u = C x + D y from a .mat file; gain: static panel gains; proportional: eq. (33); "
             "fxlms: adaptive filtered-x LMS feedforward from a reference sensor ([cfd.control.fxlms]); "
             "scheduled: a family of statespace controllers switched on the measured Re (cfd.control.schedule)");
    s.number("control.start_time", d.control_start, "the controller is switched on at this time");
    s.string("control.file", d.control_file, {}, "type statespace: the controller .mat file (A, B, C, D), as hinflow design writes it");
    s.table("control.schedule", "type scheduled: controller files designed at increasing Re, switched at the midpoints "
                                "or interpolated between neighbours");
    s.string("control.schedule.method", d.schedule.method == ScheduleMethod::Interpolate ? "interpolate" : "switch",
             {"switch", "interpolate"},
             "switch: one member at a time, member i between the midpoints of its neighbours' design Re, with a state "
             "transfer at the switch (cfd.control.schedule.transfer); interpolate: every member runs on the measured "
             "signal and the pump input is u = (1 - l) u_i + l u_(i+1) for Re_i <= Re <= Re_(i+1), "
             "l = (Re - Re_i) / (Re_(i+1) - Re_i): one controller whose output matrices are piecewise linear in Re "
             "(stable members only; hysteresis and transfer are not used)");
    s.number("control.schedule.blend", d.schedule.blend,
             "method interpolate: the fraction of each interval between neighbouring design Re over which the members "
             "are blended, centred on its midpoint: l goes from 0 to 1 across [mid - b d / 2, mid + b d / 2] "
             "(d = Re_(i+1) - Re_i); 1: linear over the whole interval; below 1 each member runs alone on the rest of its "
             "own half, where its certificate holds")
        .above(0)
        .at_most(1);
    s.strings("control.schedule.files", d.schedule.files, "the members' .mat files (A, B, C, D), as for type statespace");
    s.numbers("control.schedule.re", d.schedule.re, "the Re each member was designed at, increasing (one per file)").above(0);
    s.number("control.schedule.hysteresis", d.schedule.hysteresis,
             "relative half-width of the band around each midpoint: switch up above mid (1 + h), down below mid (1 - h)")
        .at_least(0)
        .below(1);
    s.number("control.schedule.measurement_error", d.schedule.measurement_error,
             "relative bias of the measured Re the scheduler sees: Re_measured = Re (1 + measurement_error)")
        .above(-1);
    s.string("control.schedule.outside", d.schedule.nearest_outside ? "nearest" : "error", {"error", "nearest"},
             "a measured Re (cfd.re or cfd.reynolds_drift.re, times 1 + measurement_error) outside the members' "
             "design Re [first, last]: error (refused, naming the key) or nearest (the nearest member, with a warning "
             "on stderr and in summary.json)");
    std::vector<std::string> transfers;
    for (const ScheduleTransfer t : kScheduleTransfers) transfers.push_back(schedule_transfer_name(t));
    s.string("control.schedule.transfer", schedule_transfer_name(d.schedule.transfer), transfers,
             "at a switch: auto (warm_bumpless when every member is stable, bumpless otherwise; summary.json schedule.transfer "
             "says which), bumpless (incoming state: the one with the least free-response output energy among those "
             "with C x + D y = u_old), min_norm (the minimum-norm solution of C x + D y = u_old: depends on the "
             "realisation, for comparison), warm (every member runs in parallel; stable members only), warm_bumpless "
             "(warm, then the least-energy correction of the warm state that makes u continuous), none (incoming state at "
             "rest)");
    s.computed("control.sensor_order", KeyType::IntegerList, "every sensor in order",
               "types statespace/gain/scheduled: controller input i <- cfd.sensors.x[sensor_order[i]]; type fxlms: plant "
               "measurement row i <-> cfd.sensors.x[sensor_order[i]]")
        .at_least(0);
    s.computed("control.actuator_order", KeyType::IntegerList, "every actuator in order",
               "types statespace/gain/scheduled: controller output o -> pump of cfd.actuators.x0[actuator_order[o]]; type "
               "fxlms: output o (plant input u_o) -> that pump")
        .at_least(0);
    // Literals: SimulationConfig::gain (0) and ProportionalLaw::x_start/x_end (0, 8pi) differ from
    // these, and tests construct ProportionalLaw with its own defaults.
    s.number("control.gain", -0.005, "type gain: u_i = gain y_i");
    s.number("control.k", d.proportional.k, "type proportional: v_w = -k du/dy, eq. (33) (k = -0.005 is the stabilising sign)");
    s.length("control.x_start", "9pi", "type proportional: start of the controlled range");
    s.length("control.x_end", "17pi", "type proportional: end of the controlled range");
    s.length("control.taper", d.proportional.taper, "type proportional: smooth gain taper at both ends (0: the sharp window)").at_least(0);
    s.boolean("control.zero_mass_flux", d.proportional.zero_mass_flux, "type proportional: remove the net flux (false: eq. (33) as printed)");
    s.table("control.fxlms",
            "type fxlms (control/fxlms.hpp): u_m(n) = sum_k w_mk r(n-k) from the reference sensor r, the weights adapted by "
            "normalised filtered-x LMS to minimise the shear at the error sensors, through the secondary-path model of the "
            "design's plant; pumps held over sample_every steps; the first update waits for the secondary path's settling "
            "(the filtered references built up)");
    s.string("control.fxlms.plant", d.fxlms.plant, {},
             "the design's generalised plant (plant.mat or plant.h5 of hinflow design, with scalars nmeas, ncon): its u -> y "
             "block (last ncon inputs, last nmeas outputs) is the secondary-path model; row i <-> "
             "cfd.sensors.x[cfd.control.sensor_order[i]], input j <-> cfd.actuators.x0[cfd.control.actuator_order[j]]");
    s.integer("control.fxlms.reference_sensor", d.fxlms.reference_sensor, "the reference r: index into cfd.sensors.x (0: the upstream sensor)")
        .at_least(0);
    s.computed("control.fxlms.error_sensors", KeyType::IntegerList,
               "every routed sensor (cfd.control.sensor_order) but the reference",
               "the error signals: indices into cfd.sensors.x, each routed in cfd.control.sensor_order (its model row)")
        .at_least(0);
    s.computed("control.fxlms.taps", KeyType::Integer,
               "the rule: ceil((primary delay + secondary settling) / Ts)",
               "FIR length N per output (>= 1). Rule: the convective delay from the reference to the farthest error sensor "
               "at the TS group velocity d omega / d alpha_r (Orr-Sommerfeld, at the first inlet mode's alpha_r, else 1), "
               "plus the time in which the secondary path's impulse response delivers 99 % of its energy, in samples "
               "(summary.json fxlms)");
    s.computed("control.fxlms.step_size", KeyType::Number, "step_fraction * the stability bound",
               "normalised step: mu = step_size / (N p), p the windowed power of the filtered references; the rule "
               "takes step_fraction of min(2 N / (N + delta), 4 sin(pi / (4 delta + 2))), delta the secondary path's "
               "energy-centroid delay in samples (the broadband and the single-tone FXLMS bounds, control/fxlms.hpp)")
        .above(0);
    s.number("control.fxlms.step_fraction", d.fxlms.step_fraction,
             "the fraction of the stability bound the step_size rule takes (the bound is approximate: in the paper "
             "layout at 768 x 49 a fraction 0.5 grew, 0.1-0.25 converged, 0.15 reduced sensor 4 most, measured)")
        .above(0)
        .at_most(1);
    s.integer("control.fxlms.sample_every", d.fxlms.sample_every, "solver steps per sample; Ts = sample_every * cfd.dt").at_least(1);
    s.number("control.fxlms.leakage", d.fxlms.leakage, "per-sample leakage of the weights, w <- (1 - leakage) w - mu grad")
        .at_least(0)
        .below(1);
    s.boolean("control.fxlms.neutralise_feedback", d.fxlms.neutralise_feedback,
              "remove the actuators' own contribution from the reference, r = y_ref - (S_ref * u), S_ref the plant's u "
              "-> reference-sensor row (the reference must then be routed in cfd.control.sensor_order). The paper design's "
              "plant has a zero row there (the design neglects the panels' upstream influence): with it this removes "
              "nothing");
    s.computed("control.fxlms.start", KeyType::Number, "cfd.control.start_time",
               "adaptation starts at this time (the filters run from t = 0)");

    s.table("blocks",
            "cascaded control blocks along the channel (type statespace): block 1 is the sensors and actuators that "
            "cfd.control routes, with cfd.control.file; blocks 2, 3, ... are copies of it shifted downstream, each with "
            "a controller of its own that reads only its own sensors (the blocks interact through the flow alone)");
    s.numbers("blocks.shifts", std::vector<double>{},
              "the shift of blocks 2, 3, ... from block 1 (increasing; each block downstream of the one before it, "
              "without overlap, and upstream of the outflow cfd.length, where the fringe starts); []: one block")
        .above(0);
    s.strings("blocks.files", {},
              "the controllers of blocks 2, 3, ... (.mat, as cfd.control.file; inputs and outputs as block 1's "
              "routing): one per shift, or [] for cfd.control.file in every block");

    s.table("output", "what is written");
    s.integer("output.series_every", d.series_every, "time-series sample every this many steps").at_least(1);
    s.computed("output.wall_times", KeyType::NumberList, "[cfd.t_end]",
               "wall shear and transpiration along x at these times");
    s.computed("output.field_times", KeyType::NumberList, "[cfd.t_end]",
               "field snapshots (fields.h5 + fields.xmf for ParaView)");
    s.number("output.checkpoint_every", d.checkpoint_every, "checkpoint interval (time); 0: only the final state").at_least(0);
    s.string("output.reference", d.reference, {},
             "an uncontrolled run's --out folder, finished, with the same forcing and sensors: summary.json then holds the "
             "measured reduction (reference / this run) at every sensor, rms and per forcing omega; \"\": none");

    s.table("divergence", "when a run counts as diverged (exit status 4, last checkpoint kept)");
    s.number("divergence.max_shear", d.max_shear, "|wall shear perturbation| above this (the mean shear is 2) counts as divergence")
        .above(0);
    s.table("env", "the stepping interface (Python: hinflow.ChannelEnv); hinflow simulate ignores it");
    s.integer("env.steps_per_action", d.env.steps_per_action, "solver steps per env.step(action); the action is held over them").at_least(1);
    s.number("env.action_bound", d.env.action_bound,
             "pump inputs u (a .mat controller's output units) are clipped to +-bound; 1e-5: |v_w| <= 1e-3 at the "
             "pumps' DC gain b c / (-a) = 100")
        .above(0);
    s.computed("env.reward_x_start", KeyType::Length, "the last sensor (cfd.sensors.x), or 0",
               "reward = -mean wall-shear perturbation squared over [reward_x_start, reward_x_end]");
    s.computed("env.reward_x_end", KeyType::Length, "cfd.length", "end of the reward window (<= cfd.length)");
    s.boolean("env.random_phase", d.env.random_phase,
              "reset() draws the inlet modes' phases uniformly from [0, 2 pi) (seeded by reset(seed=...))");
    s.check([](io::Config& c) { read_simulation_config(c); });
    return s;
  }();
  return section;
}

}  // namespace hinflow::cfd
