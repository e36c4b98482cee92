#include "hinflow/cfd/simulate.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include <fmt/format.h>

#include "hinflow/cfd/loop.hpp"
#include "hinflow/cfd/probes.hpp"
#include "hinflow/cfd/schema.hpp"
#include "hinflow/control/statespace.hpp"
#include "hinflow/io/atomic.hpp"
#include "hinflow/io/error.hpp"
#include "hinflow/io/h5.hpp"
#include "hinflow/io/interrupt.hpp"
#include "hinflow/io/json.hpp"
#include "hinflow/io/progress.hpp"

namespace hinflow::cfd {
namespace {

PanelPairGeometry read_geometry(io::SectionReader& r, const std::string& p, double x0) {
  PanelPairGeometry g;
  g.x0 = x0;
  g.panel_length = r.number(p + ".panel_length");
  g.spacing = r.number(p + ".spacing");
  g.single = r.flag(p + ".single");
  if (!g.single && g.spacing < g.panel_length) r.invalid(p + ".spacing", "must be >= panel_length");
  g.edge_width = r.number(p + ".edge_width");
  if (g.edge_width > g.panel_length) r.invalid(p + ".edge_width", "must not exceed panel_length");
  return g;
}

// Time series kept in memory (and in checkpoints).
struct Series {
  std::vector<double> t, y, q, u;  // row-major (nt x ns), (nt x na), (nt x na)
  std::vector<double> wall_t, wall_tau, wall_v;  // (nw x nx)
  std::vector<double> vmax, taumax;  // per sample: max |v_w| and max |tau| over the physical channel x < L
  std::vector<double> re;      // per sample: the Re of the solver's operators
  std::vector<double> member;  // per sample, type scheduled: the active member
};

void write_matrix_rows(io::H5Writer& w, const std::string& name, const std::vector<double>& d, std::size_t cols) {
  if (cols == 0) return;
  w.write(name, d, {d.size() / cols, cols});
}

std::vector<double> read_or_empty(const io::H5Reader& r, const std::string& name) {
  return r.exists(name) ? r.read(name) : std::vector<double>{};
}

// The output folder must exist and take files BEFORE the long work starts: one message
// naming it, exit status 2. Hidden temporaries that a killed run of ours left behind (outputs are
// written under ".NAME.tmp.PID" and renamed when complete) are removed when their process is gone.
void prepare_output_folder(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw InputError("--out " + dir + ": cannot create the output folder (" +
                     (ec ? ec.message() : std::string("a file of that name is in the way")) + ")");
  const std::string probe = io::temporary_name(dir + "/write_probe");
  errno = 0;
  bool ok = false;
  {
    std::ofstream f(probe, std::ios::binary);
    ok = f && (f << "hinflow write probe\n") && f.flush();
  }
  const int err = errno;
  fs::remove(probe, ec);
  if (!ok)
    throw InputError("--out " + dir + ": the output folder cannot be written (" +
                     (err ? std::string(std::strerror(err)) : std::string("write failed")) + ")");
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    const auto pos = n.rfind(".tmp.");
    if (n.empty() || n[0] != '.' || pos == std::string::npos) continue;
    const std::string base = n.substr(1, pos - 1);
    if (base != "simulation.h5" && base != "fields.h5" && base != "fields.xmf" && base != "checkpoint.h5" &&
        base != "summary.json")
      continue;
    char* end = nullptr;
    const long pid = std::strtol(n.c_str() + pos + 5, &end, 10);
    if (pid <= 0 || *end != '\0' || pid == long(::getpid())) continue;
    if (::kill(pid_t(pid), 0) != 0 && errno == ESRCH) fs::remove(e.path(), ec);
  }
}

// Reads the time series of a checkpoint written by run_simulation and checks them against this run
// (the state itself: ClosedLoop::read_state). InputError naming the file otherwise.
Series read_checkpoint_series(const io::H5Reader& r, const std::string& path, int ns, int na, int nx) {
  Series ser;
  ser.t = read_or_empty(r, "/series/t");
  ser.y = read_or_empty(r, "/series/y");
  ser.q = read_or_empty(r, "/series/q");
  ser.u = read_or_empty(r, "/series/u");
  ser.wall_t = read_or_empty(r, "/series/wall_t");
  ser.wall_tau = read_or_empty(r, "/series/wall_tau");
  ser.wall_v = read_or_empty(r, "/series/wall_v");
  ser.vmax = read_or_empty(r, "/series/vmax");
  ser.taumax = read_or_empty(r, "/series/taumax");
  ser.re = read_or_empty(r, "/series/re");
  ser.member = read_or_empty(r, "/series/member");
  const std::size_t nt = ser.t.size(), nw = ser.wall_t.size(), n = std::size_t(nx);
  if (ser.y.size() != nt * std::size_t(ns) || ser.q.size() != nt * std::size_t(na) || ser.u.size() != nt * std::size_t(na) ||
      ser.wall_tau.size() != nw * n || ser.wall_v.size() != nw * n || ser.vmax.size() != ser.taumax.size() ||
      (!ser.vmax.empty() && ser.vmax.size() != nt) || (!ser.re.empty() && ser.re.size() != nt) ||
      (!ser.member.empty() && ser.member.size() != nt))
    throw InputError("--restart " + path +
                     ": its time series do not match the sensors, actuators and grid of this configuration");
  return ser;
}

// The extent of a panel pair along x: its panels' outer edges (widened by the edge profile).
std::pair<double, double> pair_extent(const PanelPairGeometry& g) {
  const double lo = g.x0 - g.panel_length - 0.5 * g.edge_width;
  const double hi = (g.single ? g.x0 : g.x0 - g.panel_length + g.spacing + g.panel_length) + 0.5 * g.edge_width;
  return {lo, hi};
}

// [cfd.blocks]: appends the shifted copies of block 1 (the routed sensors and actuators) to the
// sensors, actuators and routing of s and checks the blocks' placement (the controller files are
// checked by check_block_controllers when a run starts).
void read_blocks(io::SectionReader& c, SimulationConfig& s) {
  const std::vector<double> shifts = c.numbers("blocks.shifts");
  std::vector<std::string> files = c.strings("blocks.files");
  if (shifts.empty()) {
    if (!files.empty()) c.invalid("blocks.files", "lists controllers but cfd.blocks.shifts places no block");
    return;
  }
  if (s.control != ControlType::StateSpace)
    c.invalid("blocks.shifts", "cascaded blocks need cfd.control.type = \"statespace\" (each block runs a controller file)");
  if (files.empty()) files.assign(shifts.size(), s.control_file);
  if (files.size() != shifts.size())
    c.invalid("blocks.files", fmt::format("needs one controller per entry of cfd.blocks.shifts ({} given, {} shifts), or none",
                                          files.size(), shifts.size()));
  ControlBlock b1;
  b1.file = s.control_file;
  b1.sensors = int(s.sensor_order.size());
  b1.actuators = int(s.actuator_order.size());
  b1.start = std::numeric_limits<double>::infinity();
  b1.end = -b1.start;
  for (int i : s.sensor_order) b1.start = std::min(b1.start, s.sensor_x[std::size_t(i)]), b1.end = std::max(b1.end, s.sensor_x[std::size_t(i)]);
  for (int a : s.actuator_order) {
    const auto [lo, hi] = pair_extent(s.actuators[std::size_t(a)]);
    b1.start = std::min(b1.start, lo);
    b1.end = std::max(b1.end, hi);
  }
  s.blocks.push_back(b1);
  const std::vector<int> so = s.sensor_order, ao = s.actuator_order;
  for (std::size_t n = 0; n < shifts.size(); ++n) {
    const double d = shifts[n];
    ControlBlock b = b1;
    b.shift = d;
    b.file = files[n];
    b.start += d;
    b.end += d;
    const ControlBlock& prev = s.blocks.back();
    const std::string name = fmt::format("block {} (shift {:.6g} = {:.4g} pi)", n + 2, d, d / M_PI);
    if (!(b.start > prev.end))
      c.invalid("blocks.shifts", fmt::format("{} overlaps block {}: it starts at x = {:.6g}, block {} ends at x = {:.6g} "
                                             "(each block spans its sensors and panels, x in [{:.6g}, {:.6g}] for block 1)",
                                             name, n + 1, b.start, n + 1, prev.end, b1.start, b1.end));
    if (!(b.end < s.dns.length))
      c.invalid("blocks.shifts", fmt::format("{} ends at x = {:.6g}, past the outflow cfd.length = {:.6g} (the fringe "
                                             "starts there)", name, b.end, s.dns.length));
    b.first_sensor = int(s.sensor_order.size());
    b.first_actuator = int(s.actuator_order.size());
    for (int i : so) {
      s.sensor_order.push_back(int(s.sensor_x.size()));
      s.sensor_x.push_back(s.sensor_x[std::size_t(i)] + d);
    }
    for (int a : ao) {
      s.actuator_order.push_back(int(s.actuators.size()));
      PanelPairGeometry g = s.actuators[std::size_t(a)];
      g.x0 += d;
      s.actuators.push_back(g);
    }
    s.blocks.push_back(b);
  }
}

}  // namespace

void check_block_controllers(const SimulationConfig& s) {
  for (std::size_t n = 0; n < s.blocks.size(); ++n) {
    const ControlBlock& b = s.blocks[n];
    const std::string key = n == 0 ? "cfd.control.file" : "cfd.blocks.files";
    if (b.file.empty()) throw InputError(fmt::format("{}: block {} has no controller file", key, n + 1));
    if (!std::filesystem::exists(b.file))
      throw InputError(fmt::format("{}: block {}: controller file '{}' not found", key, n + 1, b.file));
    const control::StateSpace k = control::read_statespace(b.file);
    if (k.inputs() != b.sensors || k.outputs() != b.actuators)
      throw InputError(fmt::format("{}: block {}: the controller in {} has {} inputs and {} outputs; the block routes {} "
                                   "sensors and {} actuators (those of cfd.control.sensor_order / actuator_order)",
                                   key, n + 1, b.file, k.inputs(), k.outputs(), b.sensors, b.actuators));
  }
}

double ReynoldsDrift::at(double t, double re_constant) const {
  if (times.empty()) return re_constant;
  if (t <= times.front()) return re.front();
  if (t >= times.back()) return re.back();
  const auto hi = std::size_t(std::upper_bound(times.begin(), times.end(), t) - times.begin());
  const std::size_t lo = hi - 1;
  const double w = (t - times[lo]) / (times[hi] - times[lo]);
  return re[lo] + w * (re[hi] - re[lo]);
}

SimulationConfig read_simulation_config(io::Config& cfg) {
  io::SectionReader c(cfg, config_section());  // types, defaults and ranges: schema.cpp
  SimulationConfig s;
  auto& d = s.dns;
  d.re = c.number("re");
  s.drift.times = c.numbers("reynolds_drift.times");
  s.drift.re = c.numbers("reynolds_drift.re");
  s.drift.update_every = c.integer("reynolds_drift.update_every");
  s.drift.tolerance = c.number("reynolds_drift.tolerance");
  if (s.drift.re.size() != s.drift.times.size())
    c.invalid("reynolds_drift.re", fmt::format("needs one value per entry of cfd.reynolds_drift.times ({} given, {} times)",
                                               s.drift.re.size(), s.drift.times.size()));
  for (std::size_t i = 1; i < s.drift.times.size(); ++i)
    if (!(s.drift.times[i] > s.drift.times[i - 1])) c.invalid("reynolds_drift.times", "must be strictly increasing");
  for (double r : s.drift.re)
    if (!(std::isfinite(r) && r > 0)) c.invalid("reynolds_drift.re", "every Reynolds number must be > 0");
  d.dt = c.number("dt");
  d.length = c.number("length");
  d.threads = c.integer("threads");
  d.nx = c.integer("grid.nx");
  d.ny = c.integer("grid.ny");
  if (d.nx % 2 != 0) c.invalid("grid.nx", "must be even, got " + std::to_string(d.nx));
  const std::string solve = c.string("implicit_solve");
  d.implicit = solve == "sparse_lu" ? ImplicitSolve::SparseLu : ImplicitSolve::Precomputed;
  s.t_end = c.number("t_end");
  d.fringe.enabled = c.flag("fringe.enabled");
  d.fringe.length = c.number("fringe.length");
  d.fringe.rise = c.number("fringe.rise");
  d.fringe.fall = c.number("fringe.fall");
  d.fringe.strength = c.number("fringe.strength");
  if (d.fringe.rise + d.fringe.fall > 1.0) c.invalid("fringe.fall", "rise + fall must be <= 1");
  if (d.fringe.strength * d.dt >= 1.0) c.invalid("fringe.strength", "strength * dt must be < 1 (explicit fringe)");
  const std::string kernel = c.string("kernel");
  d.kernel = kernel == "reference" ? StepKernel::Reference : StepKernel::Fast;

  s.inflow_alpha_r = c.numbers("inflow.alpha_r");
  s.inflow_amplitude = c.numbers("inflow.amplitude");
  s.inflow_phase = c.numbers("inflow.phase", {});
  s.os_n = c.integer("inflow.os_n");
  s.init_with_modes = c.flag("inflow.initialise");
  const std::size_t nm = s.inflow_alpha_r.size();
  if (s.inflow_amplitude.size() == 1 && nm > 1) s.inflow_amplitude.assign(nm, s.inflow_amplitude[0]);
  if (s.inflow_phase.empty()) s.inflow_phase.assign(nm, 0.0);
  if (s.inflow_amplitude.size() != nm)
    c.invalid("inflow.amplitude", "needs one value, or one per entry of cfd.inflow.alpha_r");
  if (s.inflow_phase.size() != nm) c.invalid("inflow.phase", "needs one value per entry of cfd.inflow.alpha_r");
  if (nm > 0 && !d.fringe.enabled) c.invalid("inflow.alpha_r", "inlet modes need cfd.fringe.enabled = true");

  s.disturbance_enabled = c.flag("disturbance_pair.enabled");
  s.disturbance_geometry = read_geometry(c, "disturbance_pair", c.number("disturbance_pair.x0"));
  s.disturbance_omega = c.number("disturbance_pair.omega");
  s.disturbance_amplitude = c.number("disturbance_pair.amplitude");

  const auto ax = c.numbers("actuators.x0");
  PanelPairGeometry proto = read_geometry(c, "actuators", 0.0);
  for (double x : ax) {
    auto g = proto;
    g.x0 = x;
    s.actuators.push_back(g);
  }
  s.pump.a = c.number("pump.a");
  s.pump.b = c.number("pump.b");
  s.pump.c = c.number("pump.c");
  s.sensor_x = c.numbers("sensors.x");
  for (double x : s.sensor_x)
    if (x < 0 || x >= d.length) c.invalid("sensors.x", "sensors must lie in [0, cfd.length)");

  const std::string type = c.string("control.type");
  if (type == "none") s.control = ControlType::None;
  else if (type == "statespace") s.control = ControlType::StateSpace;
  else if (type == "gain") s.control = ControlType::Gain;
  else if (type == "fxlms") s.control = ControlType::Fxlms;
  else if (type == "scheduled") s.control = ControlType::Scheduled;
  else s.control = ControlType::Proportional;
  s.control_start = c.number("control.start_time");
  if (s.control == ControlType::StateSpace) {
    s.control_file = c.string("control.file");
    if (s.control_file.empty()) c.invalid("control.file", "a controller file is required for type statespace");
  }
  if (s.control == ControlType::Scheduled) {
    auto& sc = s.schedule;
    sc.files = c.strings("control.schedule.files");
    sc.re = c.numbers("control.schedule.re");
    sc.hysteresis = c.number("control.schedule.hysteresis");
    sc.measurement_error = c.number("control.schedule.measurement_error");
    sc.method = c.string("control.schedule.method") == "interpolate" ? ScheduleMethod::Interpolate : ScheduleMethod::Switch;
    sc.blend = c.number("control.schedule.blend");
    const std::string tr = c.string("control.schedule.transfer");
    for (const ScheduleTransfer t : kScheduleTransfers)  // the schema has checked tr is one of the names
      if (schedule_transfer_name(t) == tr) sc.transfer = t;
    if (sc.files.empty()) c.invalid("control.schedule.files", "type scheduled needs at least one controller file");
    if (sc.re.size() != sc.files.size())
      c.invalid("control.schedule.re", fmt::format("needs one Re per entry of cfd.control.schedule.files ({} given, {} files)",
                                                   sc.re.size(), sc.files.size()));
    for (double r : sc.re)
      if (!(std::isfinite(r) && r > 0)) c.invalid("control.schedule.re", "every design Re must be > 0");
    for (std::size_t i = 1; i < sc.re.size(); ++i)
      if (!(sc.re[i] > sc.re[i - 1])) c.invalid("control.schedule.re", "must be strictly increasing");
    for (const auto& f : sc.files)
      if (f.empty()) c.invalid("control.schedule.files", "holds an empty file name");
    sc.nearest_outside = c.string("control.schedule.outside") == "nearest";
    // the Re the scheduler will measure: cfd.re, or the drift's nodes (it is linear between them)
    const bool drifting = !s.drift.times.empty();
    const std::vector<double> run_re = drifting ? s.drift.re : std::vector<double>{s.dns.re};
    const double lo = *std::min_element(run_re.begin(), run_re.end()) * (1 + sc.measurement_error);
    const double hi = *std::max_element(run_re.begin(), run_re.end()) * (1 + sc.measurement_error);
    const double tol = 1e-9 * sc.re.back();
    if (lo < sc.re.front() - tol || hi > sc.re.back() + tol) {
      const std::string what = fmt::format(
          "the measured Re {} outside the schedule's range [{}, {}] (the members' design Re, "
          "cfd.control.schedule.re)",
          lo == hi ? fmt::format("{:g} lies", lo) : fmt::format("spans [{:g}, {:g}], partly", lo, hi), sc.re.front(),
          sc.re.back());
      if (!sc.nearest_outside)
        c.invalid(drifting ? "reynolds_drift.re" : "re",
                  what + "; no member is designed there (cfd.control.schedule.outside = \"nearest\" runs the nearest "
                         "one)");
      s.warnings.push_back(what + ": the nearest member runs there, outside every member's certificate");
    }
  }
  if (s.control == ControlType::StateSpace || s.control == ControlType::Gain || s.control == ControlType::Fxlms ||
      s.control == ControlType::Scheduled) {
    std::vector<int> def_s, def_a;
    for (std::size_t i = 0; i < s.sensor_x.size(); ++i) def_s.push_back(int(i));
    for (std::size_t i = 0; i < s.actuators.size(); ++i) def_a.push_back(int(i));
    s.sensor_order = c.integers("control.sensor_order", def_s);
    s.actuator_order = c.integers("control.actuator_order", def_a);
    for (int i : s.sensor_order)
      if (i >= int(s.sensor_x.size())) c.invalid("control.sensor_order", "index beyond cfd.sensors.x");
    for (int i : s.actuator_order)
      if (i >= int(s.actuators.size())) c.invalid("control.actuator_order", "index beyond cfd.actuators.x0");
    if (s.actuator_order.empty()) c.invalid("actuators.x0", "the controller needs at least one actuator");
  }
  if (s.control == ControlType::Gain) {
    s.gain = c.number("control.gain");
    if (s.sensor_order.size() != s.actuator_order.size())
      c.invalid("control.sensor_order", "type gain pairs sensor i with actuator i: equal lengths needed");
  }
  read_blocks(c, s);
  if (s.control == ControlType::Fxlms) {
    auto& f = s.fxlms;
    const int ns = int(s.sensor_x.size());
    f.plant = c.string("control.fxlms.plant");
    if (f.plant.empty()) c.invalid("control.fxlms.plant", "the design's plant file (plant.mat) is required for type fxlms");
    f.reference_sensor = c.integer("control.fxlms.reference_sensor");
    if (f.reference_sensor >= ns)
      c.invalid("control.fxlms.reference_sensor",
                fmt::format("index {} beyond cfd.sensors.x ({} sensors)", f.reference_sensor, ns));
    auto routed = [&](int i) { return std::find(s.sensor_order.begin(), s.sensor_order.end(), i) != s.sensor_order.end(); };
    std::vector<int> def_e;
    for (int i : s.sensor_order)
      if (i != f.reference_sensor && std::find(def_e.begin(), def_e.end(), i) == def_e.end()) def_e.push_back(i);
    f.error_sensors = c.integers("control.fxlms.error_sensors", def_e);
    if (f.error_sensors.empty()) c.invalid("control.fxlms.error_sensors", "at least one error sensor is needed");
    for (std::size_t a = 0; a < f.error_sensors.size(); ++a) {
      const int i = f.error_sensors[a];
      if (i >= ns) c.invalid("control.fxlms.error_sensors", fmt::format("index {} beyond cfd.sensors.x ({} sensors)", i, ns));
      if (!routed(i))
        c.invalid("control.fxlms.error_sensors",
                  fmt::format("sensor {} is not routed in cfd.control.sensor_order: the plant has no row for it", i));
      if (std::find(f.error_sensors.begin(), f.error_sensors.begin() + long(a), i) != f.error_sensors.begin() + long(a))
        c.invalid("control.fxlms.error_sensors", fmt::format("sensor {} is listed twice", i));
    }
    if (c.has("control.fxlms.taps")) {
      f.taps = c.integer("control.fxlms.taps", 0);
      if (f.taps < 1) c.invalid("control.fxlms.taps", fmt::format("must be >= 1, got {}", f.taps));
    }
    if (c.has("control.fxlms.step_size")) f.step_size = c.number("control.fxlms.step_size", 0.0);
    f.step_fraction = c.number("control.fxlms.step_fraction");
    f.sample_every = c.integer("control.fxlms.sample_every");
    f.leakage = c.number("control.fxlms.leakage");
    f.neutralise_feedback = c.flag("control.fxlms.neutralise_feedback");
    if (f.neutralise_feedback && !routed(f.reference_sensor))
      c.invalid("control.fxlms.reference_sensor",
                fmt::format("sensor {} is not routed in cfd.control.sensor_order: neutralise_feedback needs its plant row",
                            f.reference_sensor));
    f.start = c.number("control.fxlms.start", s.control_start);
  }
  if (s.control == ControlType::Proportional) {
    s.proportional.k = c.number("control.k");
    s.proportional.x_start = c.number("control.x_start");
    s.proportional.x_end = c.number("control.x_end");
    s.proportional.taper = c.number("control.taper");
    s.proportional.zero_mass_flux = c.flag("control.zero_mass_flux");
    if (!(s.proportional.x_end > s.proportional.x_start)) c.invalid("control.x_end", "must be greater than cfd.control.x_start");
  }
  s.series_every = c.integer("output.series_every");
  s.wall_times = c.numbers("output.wall_times", {s.t_end});
  s.field_times = c.numbers("output.field_times", {s.t_end});
  s.checkpoint_every = c.number("output.checkpoint_every");
  s.reference = c.string("output.reference");
  if (!s.reference.empty() && !std::filesystem::exists(std::filesystem::path(s.reference) / "summary.json"))
    c.invalid("output.reference", "'" + s.reference + "' holds no summary.json (the uncontrolled run's --out folder)");
  s.max_shear = c.number("divergence.max_shear");
  auto& e = s.env;
  e.steps_per_action = c.integer("env.steps_per_action");
  e.action_bound = c.number("env.action_bound");
  e.reward_x_start = c.number("env.reward_x_start", s.sensor_x.empty() ? 0.0 : *std::max_element(s.sensor_x.begin(), s.sensor_x.end()));
  e.reward_x_end = c.number("env.reward_x_end", d.length);
  e.random_phase = c.flag("env.random_phase");
  if (!(e.reward_x_end > e.reward_x_start) || e.reward_x_start < 0 || e.reward_x_end > d.length)
    c.invalid("env.reward_x_end", "the reward window [reward_x_start, reward_x_end] must be a non-empty part of [0, cfd.length]");
  return s;
}

namespace {

struct Snapshot {
  double t;
  Eigen::MatrixXd psi, u, v;
};

void write_fields(const std::string& dir, const ChannelDns& dns, const std::vector<Snapshot>& snaps,
                  const std::string& toml) {
  io::H5Writer w(dir + "/fields.h5");
  io::write_provenance(w, toml);
  std::vector<double> xv(dns.x().data(), dns.x().data() + dns.nx()), yv(dns.y().data(), dns.y().data() + dns.ny());
  w.write("/x", xv);
  w.write("/y", yv);
  const std::vector<std::size_t> dims{std::size_t(dns.ny()), std::size_t(dns.nx())};
  std::string xmf = "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"2.0\">\n<Domain>\n"
                    "<Grid Name=\"channel\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t s = 0; s < snaps.size(); ++s) {
    const std::string g = fmt::format("/snap{:04d}", s);
    w.group(g);
    w.attr(g, "t", snaps[s].t);
    Eigen::MatrixXd ut = snaps[s].u;
    for (int j = 0; j < dns.ny(); ++j) ut.col(j).array() += 1.0 - dns.y()(j) * dns.y()(j);
    // Eigen (Nx x Ny) column-major = row-major (Ny, Nx): the layout XDMF/ParaView expects.
    auto put = [&](const std::string& n, const Eigen::MatrixXd& m) {
      w.write(g + "/" + n, std::vector<double>(m.data(), m.data() + m.size()), dims);
    };
    put("psi_pert", snaps[s].psi);
    put("u_pert", snaps[s].u);
    put("v", snaps[s].v);
    put("u", ut);
    xmf += fmt::format("<Grid Name=\"t{0}\" GridType=\"Uniform\"><Time Value=\"{1}\"/>\n"
                       "<Topology TopologyType=\"2DRectMesh\" Dimensions=\"{2} {3}\"/>\n"
                       "<Geometry GeometryType=\"VXVY\">\n"
                       "<DataItem Dimensions=\"{3}\" Format=\"HDF\">fields.h5:/x</DataItem>\n"
                       "<DataItem Dimensions=\"{2}\" Format=\"HDF\">fields.h5:/y</DataItem>\n</Geometry>\n",
                       s, snaps[s].t, dns.ny(), dns.nx());
    for (const char* n : {"psi_pert", "u_pert", "v", "u"})
      xmf += fmt::format("<Attribute Name=\"{0}\" Center=\"Node\"><DataItem Dimensions=\"{1} {2}\" "
                         "Format=\"HDF\">fields.h5:{3}/{0}</DataItem></Attribute>\n",
                         n, dns.ny(), dns.nx(), g);
    xmf += "</Grid>\n";
  }
  xmf += "</Grid>\n</Domain>\n</Xdmf>\n";
  w.commit();
  io::write_text_atomic(dir + "/fields.xmf", xmf);
}

// What a run records between its steps: time series, wall profiles and field snapshots.
struct Recorder {
  const SimulationConfig& cfg;
  Series ser;
  std::vector<Snapshot> snaps;

  void sample(const ClosedLoop& loop, long n, const Eigen::VectorXd& tau, const Eigen::VectorXd& ysens) {
    const ChannelDns& dns = loop.dns();
    const int nx = dns.nx();
    const double t = dns.time();
    auto step_of = [&](double time) { return std::lround(time / cfg.dns.dt); };
    if (n % cfg.series_every == 0) {
      ser.t.push_back(t);
      ser.y.insert(ser.y.end(), ysens.data(), ysens.data() + ysens.size());
      Eigen::VectorXd q, u;
      loop.actuator_state(ysens, q, u);
      for (int a = 0; a < loop.actuators(); ++a) ser.q.push_back(q(a)), ser.u.push_back(u(a));
      const Eigen::VectorXd vw = dns.wall_velocity();
      double vm = 0, tm = 0;
      for (int i = 0; i < nx; ++i)
        if (dns.x()(i) < cfg.dns.length) vm = std::max(vm, std::abs(vw(i))), tm = std::max(tm, std::abs(tau(i)));
      ser.vmax.push_back(vm);
      ser.taumax.push_back(tm);
      ser.re.push_back(loop.reynolds());
      if (loop.active_member() >= 0) ser.member.push_back(double(loop.active_member()));
    }
    for (double wt : cfg.wall_times)
      if (step_of(wt) == n) {
        ser.wall_t.push_back(t);
        const Eigen::VectorXd vw = dns.wall_velocity();
        ser.wall_tau.insert(ser.wall_tau.end(), tau.data(), tau.data() + nx);
        ser.wall_v.insert(ser.wall_v.end(), vw.data(), vw.data() + nx);
      }
    for (double ft : cfg.field_times)
      if (step_of(ft) == n) snaps.push_back({t, dns.psi(), dns.u_field(), dns.v_field()});
  }

  void write_checkpoint(const std::string& path, const ClosedLoop& loop, const std::string& toml) const {
    io::H5Writer w(path);
    io::write_provenance(w, toml);
    loop.write_state(w);
    for (auto [name, v] : {std::pair{"t", &ser.t}, {"y", &ser.y}, {"q", &ser.q}, {"u", &ser.u},
                           {"wall_t", &ser.wall_t}, {"wall_tau", &ser.wall_tau}, {"wall_v", &ser.wall_v},
                           {"vmax", &ser.vmax}, {"taumax", &ser.taumax}, {"re", &ser.re}, {"member", &ser.member}})
      if (!v->empty()) w.write(std::string("/series/") + name, *v);
    // field snapshots taken so far (fields.h5 of a restarted run then holds all of them)
    w.write_scalar("/snaps/count", double(snaps.size()));
    for (std::size_t i = 0; i < snaps.size(); ++i) {
      const std::string g = fmt::format("/snaps/s{:04d}", i);
      w.write_scalar(g + "/t", snaps[i].t);
      w.write(g + "/psi", snaps[i].psi);
      w.write(g + "/u", snaps[i].u);
      w.write(g + "/v", snaps[i].v);
    }
    w.commit();
  }

  void read_checkpoint(const std::string& path, ClosedLoop& loop) {
    io::H5Reader r(path);
    loop.read_state(r, "--restart " + path);
    ser = read_checkpoint_series(r, path, loop.sensors(), loop.actuators(), loop.dns().nx());
    const int nsnap = r.exists("/snaps/count") ? int(r.read("/snaps/count")[0]) : 0;
    for (int i = 0; i < nsnap; ++i) {
      const std::string g = fmt::format("/snaps/s{:04d}", i);
      snaps.push_back({r.read(g + "/t")[0], r.read_matrix(g + "/psi"), r.read_matrix(g + "/u"), r.read_matrix(g + "/v")});
    }
  }
};

// Steps the loop to cfg.t_end, sampling between steps; stops at divergence or SIGINT/SIGTERM.
// "cfd.control.fxlms.step_size = S is R times its stability bound B": the warning and the divergence
// message say it the same way.
std::string step_against_bound(const FxlmsSummary& f) {
  return fmt::format("cfd.control.fxlms.step_size = {:.4g} is {:.3g} times its stability bound {:.4g}", f.step_size,
                     f.step_size / f.step_bound, f.step_bound);
}

void integrate(ClosedLoop& loop, Recorder& rec, const RunOptions& opt, const std::string& ckpt,
               const std::string& toml, RunResult& res) {
  const SimulationConfig& cfg = loop.config();
  const double dt = cfg.dns.dt;
  const long nsteps = std::lround(cfg.t_end / dt);
  const long ckpt_every = cfg.checkpoint_every > 0 ? std::max(1L, std::lround(cfg.checkpoint_every / dt)) : 0;
  io::Progress bar(opt.progress ? nsteps - loop.step_count() : 0, "simulate");
  const long first = loop.step_count();
  const bool resumed = !opt.restart.empty();
  for (long n = first; n <= nsteps; ++n) {
    const Eigen::VectorXd tau = loop.dns().wall_shear();
    const Eigen::VectorXd ysens = loop.sensor_shear();
    if (const auto d = loop.divergence(tau)) {  // NaN or blow-up, with time and place
      res.diverged = true;
      res.t_fail = d->t;
      res.x_fail = d->x;
      res.message = fmt::format("diverged at t = {:.4f} (step {}), x = {:.4f}: |wall shear perturbation| = {} > "
                                "cfd.divergence.max_shear = {}",
                                d->t, n, d->x, d->max_shear, cfg.max_shear);
      if (const auto f = loop.fxlms_summary())  // the adaptive filter's step is the usual culprit
        res.message += "; the FXLMS step " + step_against_bound(*f) +
                       (f->step_size > f->step_bound ? " (past it: lower the step)" : "");
      res.message += std::filesystem::exists(ckpt)
                         ? "; last checkpoint kept in " + ckpt
                         : fmt::format("; no checkpoint was written before (cfd.output.checkpoint_every = {:g})",
                                       cfg.checkpoint_every);
      break;
    }
    if (!(resumed && n == first)) rec.sample(loop, n, tau, ysens);  // (a restart's first state is recorded already)
    if (ckpt_every > 0 && n > first && n % ckpt_every == 0) rec.write_checkpoint(ckpt, loop, toml);
    if (n == nsteps) break;
    // SIGINT / SIGTERM: stop here, between steps; the state of step n (recorded above) goes into the
    // checkpoint and the outputs, and --restart continues from it bit-identically.
    if (io::stop_requested()) {
      res.interrupted = true;
      break;
    }
    loop.step(ysens);
    bar.tick();
  }
  bar.finish();
}

// Sensor rms, max |v_w| and max |tau| over the last quarter of the recorded series.
void last_quarter(const Series& ser, int ns, RunResult& res) {
  const std::size_t nt = ser.t.size();
  res.sensor_rms.assign(ns, 0.0);
  if (nt == 0 || ns == 0) return;
  const std::size_t from = nt - std::max<std::size_t>(1, nt / 4);
  for (int s = 0; s < ns; ++s) {
    double acc = 0;
    for (std::size_t i = from; i < nt; ++i) acc += ser.y[i * ns + s] * ser.y[i * ns + s];
    res.sensor_rms[s] = std::sqrt(acc / double(nt - from));
  }
  res.sensor_amplitude = forced_amplitudes(ser.t, ser.y, ns, res.forcing_omega, from);
  for (std::size_t i = from; i < nt && i < ser.vmax.size(); ++i) {
    res.max_wall_velocity = std::max(res.max_wall_velocity, ser.vmax[i]);
    res.max_wall_shear = std::max(res.max_wall_shear, ser.taumax[i]);
  }
}

std::string status_of(const RunResult& res) { return res.diverged ? "diverged" : res.interrupted ? "interrupted" : "ok"; }

void write_simulation_h5(const std::string& dir, const ClosedLoop& loop, const Series& ser, const RunResult& res,
                         const std::string& toml) {
  const SimulationConfig& cfg = loop.config();
  const ChannelDns& dns = loop.dns();
  const int nx = dns.nx(), ns = loop.sensors(), na = loop.actuators();
  io::H5Writer w(dir + "/simulation.h5");
  io::write_provenance(w, toml);
  w.write("/series/t", ser.t);
  write_matrix_rows(w, "/series/sensor_shear", ser.y, ns);
  write_matrix_rows(w, "/series/q", ser.q, na);
  write_matrix_rows(w, "/series/u", ser.u, na);
  if (ser.vmax.size() == ser.t.size()) {  // (older checkpoints lack them)
    w.write("/series/max_abs_wall_velocity", ser.vmax);
    w.write("/series/max_abs_wall_shear", ser.taumax);
  }
  if (ser.re.size() == ser.t.size()) w.write("/series/re", ser.re);  // the Re of the solver's operators
  if (!ser.member.empty() && ser.member.size() == ser.t.size()) w.write("/series/active_member", ser.member);
  w.write("/sensors/x", cfg.sensor_x.empty() ? std::vector<double>{} : cfg.sensor_x);
  std::vector<double> ax;
  for (const auto& a : cfg.actuators) ax.push_back(a.x0);
  w.write("/actuators/x0", ax);
  w.write("/wall/x", std::vector<double>(dns.x().data(), dns.x().data() + nx));
  w.write("/wall/t", ser.wall_t);
  write_matrix_rows(w, "/wall/shear", ser.wall_tau, nx);
  write_matrix_rows(w, "/wall/v", ser.wall_v, nx);
  w.attr("/", "physical_length", cfg.dns.length);
  w.attr("/", "re", cfg.drift.at(0.0, cfg.dns.re));  // the initial Re (the history: /series/re)
  w.attr("/", "status", res.diverged ? res.message : status_of(res));
  w.attr("/", "t_reached", res.t_reached);
  w.attr("/", "ms_per_step", res.ms_per_step);
  w.commit();
}

// cfd.reynolds_drift and type scheduled: the Re history (of the operators, at the series samples),
// the operator updates with their cost, the switches and the member active in each quarter.
void drift_summary(io::Json& j, const SimulationConfig& cfg, const Series& ser, const RunResult& res) {
  if (cfg.drift.enabled() && !ser.re.empty()) {
    const auto [mn, mx] = std::minmax_element(ser.re.begin(), ser.re.end());
    j["reynolds"] = {{"initial", ser.re.front()},
                     {"final", ser.re.back()},
                     {"min", *mn},
                     {"max", *mx},
                     {"operator_updates", res.re_updates},
                     {"update_every", cfg.drift.update_every},
                     {"tolerance", cfg.drift.tolerance},
                     {"updates_timed", res.re_updates_timed},
                     {"update_seconds_total", res.re_update_seconds},
                     {"update_ms_mean", res.re_updates_timed > 0 ? 1e3 * res.re_update_seconds / double(res.re_updates_timed) : 0.0}};
  }
  if (cfg.control == ControlType::Scheduled) {
    io::Json quarters = io::Json::array();
    const std::size_t nt = ser.member.size();
    for (int q = 0; q < 4 && nt > 0; ++q) {
      const std::size_t a = nt * std::size_t(q) / 4, b = std::max(a + 1, nt * std::size_t(q + 1) / 4);
      std::vector<double> frac(cfg.schedule.files.size(), 0.0);
      for (std::size_t i = a; i < b && i < nt; ++i) frac[std::size_t(ser.member[i])] += 1.0 / double(b - a);
      const int most = int(std::max_element(frac.begin(), frac.end()) - frac.begin());
      quarters.push_back({{"t_begin", ser.t[a]}, {"t_end", ser.t[std::min(b, nt) - 1]}, {"active", most}, {"fraction", frac}});
    }
    const bool interp = cfg.schedule.method == ScheduleMethod::Interpolate;
    j["schedule"] = {{"design_re", cfg.schedule.re},
                     {"method", interp ? "interpolate" : "switch"},
                     {"measurement_error", cfg.schedule.measurement_error},
                     {"switch_times", res.switch_t},
                     {"switch_to", res.switch_to},
                     {"active_per_quarter", quarters}};
    if (!interp) {  // interpolation moves no state and needs no hysteresis
      j["schedule"]["hysteresis"] = cfg.schedule.hysteresis;
      j["schedule"]["transfer"] = res.schedule_transfer;
    }
  }
}

void write_summary(const std::string& dir, const SimulationConfig& cfg, const RunResult& res, const Series& ser,
                   const std::string& toml) {
  io::Json j;
  j["status"] = status_of(res);
  j["warnings"] = res.warnings;
  j["t_reached"] = res.t_reached;
  if (res.diverged) {
    j["t_fail"] = res.t_fail;
    j["x_fail"] = res.x_fail;
    j["message"] = res.message;
  }
  j["steps"] = res.steps;
  j["wall_seconds"] = res.wall_seconds;
  j["ms_per_step"] = res.ms_per_step;
  j["sensor_x"] = cfg.sensor_x;
  j["sensor_rms_last_quarter"] = res.sensor_rms;
  j["sensor_fed_back"] = res.fed_back;
  if (!cfg.blocks.empty()) {  // [cfd.blocks]: which sensors and actuators each block routes
    io::Json blocks = io::Json::array();
    for (const auto& b : cfg.blocks) {
      std::vector<int> sens(cfg.sensor_order.begin() + b.first_sensor, cfg.sensor_order.begin() + b.first_sensor + b.sensors);
      std::vector<int> act(cfg.actuator_order.begin() + b.first_actuator,
                           cfg.actuator_order.begin() + b.first_actuator + b.actuators);
      blocks.push_back({{"shift", b.shift}, {"file", b.file}, {"x_start", b.start}, {"x_end", b.end},
                        {"sensors", sens}, {"actuators", act}});
    }
    j["blocks"] = blocks;
  }
  j["forcing_omega"] = res.forcing_omega;
  j["sensor_amplitude_last_quarter"] = amplitude_rows(res.sensor_amplitude);
  if (!cfg.reference.empty() && !res.diverged)
    j["reduction_against_reference"] = {{"reference", cfg.reference},
                                        {"measured", measured_reduction(io::read_json(cfg.reference + "/summary.json"), j,
                                                                        "cfd.output.reference").json()}};
  if (res.has_fxlms) {
    const FxlmsSummary& f = res.fxlms;
    j["fxlms"] = {{"taps", f.taps},
                  {"taps_rule", f.taps_rule},
                  {"step_size", f.step_size},
                  {"step_rule", f.step_rule},
                  {"step_bound", f.step_bound},
                  {"ts", f.ts},
                  {"sample_every", f.sample_every},
                  {"secondary_delay_samples", f.delay},
                  {"secondary_settling_samples", f.settling},
                  {"group_velocity", f.group_velocity},
                  {"primary_delay", f.primary_delay},
                  {"model_states", f.model_states},
                  {"neutralise_feedback", f.neutralise},
                  {"reference_sensor", f.reference_sensor},
                  {"error_sensors", f.error_sensors},
                  {"start", f.start},
                  {"final_weight_norm", f.weight_norm}};
  }
  j["max_abs_wall_velocity_last_quarter"] = res.max_wall_velocity;
  j["max_abs_wall_shear_last_quarter"] = res.max_wall_shear;
  drift_summary(j, cfg, ser, res);
  io::add_provenance(j, toml);
  io::write_json(dir + "/summary.json", j);
}

}  // namespace

RunResult run_simulation(const SimulationConfig& cfg, const RunOptions& opt, const std::string& toml) {
  require(!opt.out_dir.empty(), "simulate: --out DIR is required");
  check_block_controllers(cfg);  // before anything is written
  prepare_output_folder(opt.out_dir);
  ClosedLoop loop(cfg);
  Recorder rec{cfg, {}, {}};
  const std::string ckpt = opt.out_dir + "/checkpoint.h5";
  if (!opt.restart.empty()) rec.read_checkpoint(opt.restart, loop);

  RunResult res;
  res.warnings = cfg.warnings;
  if (const auto f = loop.fxlms_summary(); f && f->step_size > f->step_bound)
    res.warnings.push_back(step_against_bound(*f) + ": the adaptation is expected to diverge");
  res.forcing_omega = loop.forcing_omega();
  res.fed_back = loop.fed_back();
  if (!cfg.reference.empty())  // before the run: forced at the same frequencies, with some of its sensors
    require_comparable(io::read_json(cfg.reference + "/summary.json"), res.forcing_omega, cfg.sensor_x,
                       "cfd.output.reference '" + cfg.reference + "'");
  const long first = loop.step_count();
  const auto t0 = std::chrono::steady_clock::now();
  integrate(loop, rec, opt, ckpt, toml, res);
  res.steps = loop.step_count() - first;
  res.t_reached = loop.time();
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  res.ms_per_step = res.steps > 0 ? 1e3 * res.wall_seconds / res.steps : 0;
  if (!res.diverged) rec.write_checkpoint(ckpt, loop, toml);
  if (const auto f = loop.fxlms_summary()) {
    res.has_fxlms = true;
    res.fxlms = *f;
  }
  last_quarter(rec.ser, loop.sensors(), res);
  write_simulation_h5(opt.out_dir, loop, rec.ser, res, toml);
  if (!rec.snaps.empty()) write_fields(opt.out_dir, loop.dns(), rec.snaps, toml);
  res.re_updates = loop.reynolds_updates();
  res.re_updates_timed = loop.reynolds_updates_timed();
  res.re_update_seconds = loop.reynolds_update_seconds();
  res.switch_t = loop.switch_times();
  res.switch_to = loop.switch_members();
  if (cfg.control == ControlType::Scheduled) res.schedule_transfer = schedule_transfer_name(loop.transfer());
  write_summary(opt.out_dir, cfg, res, rec.ser, toml);
  if (res.interrupted)
    throw io::Interrupted(io::stop_signal(),
                          fmt::format("simulate: interrupted by signal {} at t = {:.4f} (step {} of {}); the outputs so far "
                                      "and the checkpoint are in {}; continue with --restart {}",
                                      io::stop_signal(), res.t_reached, loop.step_count(),
                                      std::lround(cfg.t_end / cfg.dns.dt), opt.out_dir, ckpt));
  return res;
}

}  // namespace hinflow::cfd
