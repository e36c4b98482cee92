#include "hinflow/cfd/simulate.hpp"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <tuple>

#include <fmt/format.h>

#include "hinflow/cfd/disturbance.hpp"
#include "hinflow/io/atomic.hpp"
#include "hinflow/cfd/schema.hpp"
#include "hinflow/io/error.hpp"
#include "hinflow/io/h5.hpp"
#include "hinflow/io/interrupt.hpp"
#include "hinflow/io/json.hpp"
#include "hinflow/io/progress.hpp"
#include "hinflow/stability/orr_sommerfeld.hpp"

namespace hinflow::cfd {
namespace {

PanelPairGeometry read_geometry(io::SectionReader& r, const std::string& p, double x0) {
  PanelPairGeometry g;
  g.x0 = x0;
  g.panel_length = r.number(p + ".panel_length");
  g.spacing = r.number(p + ".spacing");
  g.single = r.flag(p + ".single");
  if (!g.single && g.spacing < g.panel_length) r.invalid(p + ".spacing", "must be >= panel_length");
  return g;
}

// Time series kept in memory (and in checkpoints).
struct Series {
  std::vector<double> t, y, q, u;  // row-major (nt x ns), (nt x na), (nt x na)
  std::vector<double> wall_t, wall_tau, wall_v;  // (nw x nx)
  std::vector<double> vmax, taumax;  // per sample: max |v_w| and max |tau| over the physical channel x < L
};

void write_matrix_rows(io::H5Writer& w, const std::string& name, const std::vector<double>& d, std::size_t cols) {
  if (cols == 0) return;
  w.write(name, d, {d.size() / cols, cols});
}

std::vector<double> read_or_empty(const io::H5Reader& r, const std::string& name) {
  return r.exists(name) ? r.read(name) : std::vector<double>{};
}

// The output folder must exist and take files BEFORE the long work starts (issue 11): one message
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

struct Checkpoint {
  ChannelDns::State state;
  Eigen::VectorXd loop_state, loop_y_prev;
  bool loop_have_prev = false;
  Series series;
};

// Reads a checkpoint written by run_simulation and checks it against this run: every dataset
// present, of the size the solver, the controller and the sensors/actuators need, times and
// step counts finite. InputError naming the file and the dataset otherwise (a damaged or
// foreign file must not reach the solver).
Checkpoint read_checkpoint(const std::string& path, const ChannelDns& dns, const DiscreteLoop& loop, int ns, int na) {
  io::H5Reader r(path);
  auto bad = [&](const std::string& what) { return InputError("--restart " + path + ": " + what); };
  const ChannelDns::State fresh = dns.state();  // the shapes this configuration needs
  Checkpoint c;
  auto& s = c.state;
  s.t = r.read_scalar("/t");
  const double step = r.read_scalar("/step");
  if (!std::isfinite(s.t) || !(step >= 0 && step < 1e15) || step != std::floor(step))
    throw bad("time or step count is not a valid number");
  s.step = long(step);
  s.have_prev = r.read_scalar("/have_prev") != 0;
  s.last_bdf2 = r.read_scalar("/last_bdf2") != 0;
  for (auto [name, m, want] : {std::tuple{"/psih", &s.psih, &fresh.psih}, {"/zetah_prev", &s.zetah_prev, &fresh.zetah_prev},
                               {"/nh_prev", &s.nh_prev, &fresh.nh_prev}}) {
    *m = r.read_complex_matrix(name);
    if (m->rows() != want->rows() || m->cols() != want->cols())
      throw bad(fmt::format("{} is {} x {}, this configuration needs {} x {} (the checkpoint's grid does not match "
                            "cfd.grid)",
                            name, m->rows(), m->cols(), want->rows(), want->cols()));
    if (!m->allFinite()) throw bad(std::string(name) + " holds numbers that are not finite");
  }
  const auto g = r.read("/g");
  if (long(g.size()) != dns.nx()) throw bad(fmt::format("/g has {} values, cfd.grid.nx is {}", g.size(), dns.nx()));
  s.g = Eigen::Map<const Eigen::VectorXd>(g.data(), long(g.size()));
  const auto ls = r.read("/loop/state"), ly = r.read("/loop/y_prev");
  if (long(ls.size()) != loop.state_.size() || long(ly.size()) != loop.y_prev_.size())
    throw bad("the checkpoint's controller does not match the configuration");
  c.loop_state = Eigen::Map<const Eigen::VectorXd>(ls.data(), long(ls.size()));
  c.loop_y_prev = Eigen::Map<const Eigen::VectorXd>(ly.data(), long(ly.size()));
  c.loop_have_prev = r.read_scalar("/loop/have_prev") != 0;
  auto& ser = c.series;
  ser.t = read_or_empty(r, "/series/t");
  ser.y = read_or_empty(r, "/series/y");
  ser.q = read_or_empty(r, "/series/q");
  ser.u = read_or_empty(r, "/series/u");
  ser.wall_t = read_or_empty(r, "/series/wall_t");
  ser.wall_tau = read_or_empty(r, "/series/wall_tau");
  ser.wall_v = read_or_empty(r, "/series/wall_v");
  ser.vmax = read_or_empty(r, "/series/vmax");
  ser.taumax = read_or_empty(r, "/series/taumax");
  const std::size_t nt = ser.t.size(), nw = ser.wall_t.size(), nx = std::size_t(dns.nx());
  if (ser.y.size() != nt * std::size_t(ns) || ser.q.size() != nt * std::size_t(na) || ser.u.size() != nt * std::size_t(na) ||
      ser.wall_tau.size() != nw * nx || ser.wall_v.size() != nw * nx || ser.vmax.size() != ser.taumax.size() ||
      (!ser.vmax.empty() && ser.vmax.size() != nt))
    throw bad("its time series do not match the sensors, actuators and grid of this configuration");
  return c;
}

}  // namespace

SimulationConfig read_simulation_config(io::Config& cfg) {
  io::SectionReader c(cfg, config_section());  // types, defaults and ranges: schema.cpp
  SimulationConfig s;
  auto& d = s.dns;
  d.re = c.number("re");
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
  else s.control = ControlType::Proportional;
  s.control_start = c.number("control.start_time");
  if (s.control == ControlType::StateSpace) {
    s.control_file = c.string("control.file");
    if (s.control_file.empty()) c.invalid("control.file", "a controller file is required for type statespace");
  }
  if (s.control == ControlType::StateSpace || s.control == ControlType::Gain) {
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
  s.max_shear = c.number("divergence.max_shear");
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

}  // namespace

RunResult run_simulation(const SimulationConfig& cfg, const RunOptions& opt, const std::string& toml) {
  namespace fs = std::filesystem;
  require(!opt.out_dir.empty(), "simulate: --out DIR is required");
  prepare_output_folder(opt.out_dir);
  ChannelDns dns(cfg.dns);
  const int nx = dns.nx(), ns = int(cfg.sensor_x.size()), na = int(cfg.actuators.size());

  // inlet modes (eq. (31)), omega chosen so that Re alpha = alpha_r (stability stage)
  std::vector<InflowMode> modes;
  if (!cfg.inflow_alpha_r.empty()) {
    stability::OrrSommerfeld os(cfg.dns.re, stability::OrrSommerfeldOptions{cfg.os_n});
    for (std::size_t i = 0; i < cfg.inflow_alpha_r.size(); ++i) {
      const auto m = os.spatial_mode_for_alpha_r(cfg.inflow_alpha_r[i]);
      modes.push_back(inflow_mode(m, dns.y(), std::polar(cfg.inflow_amplitude[i], cfg.inflow_phase[i])));
    }
  }
  dns.set_inflow(modes);

  std::vector<Eigen::VectorXd> shapes;
  for (const auto& g : cfg.actuators) shapes.push_back(panel_pair_shape(dns, g));
  const Eigen::VectorXd dshape = cfg.disturbance_enabled ? panel_pair_shape(dns, cfg.disturbance_geometry)
                                                         : Eigen::VectorXd::Zero(nx);
  // controller
  control::StateSpace k;
  if (cfg.control == ControlType::StateSpace) {
    k = control::read_statespace(cfg.control_file);
    require(k.inputs() == int(cfg.sensor_order.size()),
            fmt::format("cfd.control.sensor_order: the controller in {} has {} inputs, {} sensors are routed",
                        cfg.control_file, k.inputs(), cfg.sensor_order.size()));
    require(k.outputs() == int(cfg.actuator_order.size()),
            fmt::format("cfd.control.actuator_order: the controller in {} has {} outputs, {} actuators are routed",
                        cfg.control_file, k.outputs(), cfg.actuator_order.size()));
  } else if (cfg.control == ControlType::Gain) {
    k = control::StateSpace::gain(cfg.gain * Eigen::MatrixXd::Identity(cfg.sensor_order.size(), cfg.sensor_order.size()));
  }
  const bool loop_on = cfg.control == ControlType::StateSpace || cfg.control == ControlType::Gain;
  // Uncontrolled actuators keep their pumps at rest: a zero controller.
  DiscreteLoop loop(loop_on ? k : control::StateSpace::gain(Eigen::MatrixXd::Zero(std::max(na, 1), std::max(ns, 1))),
                    cfg.pump, cfg.dns.dt);

  // Influence matrices of the implicit feedback (exact: the step is linear in the wall value).
  Eigen::MatrixXd resp1, resp2;  // routed sensors x routed actuators, SBDF1 / SBDF2 step
  if (loop_on) {
    const int ni = int(cfg.sensor_order.size()), no = int(cfg.actuator_order.size());
    resp1.resize(ni, no);
    resp2.resize(ni, no);
    std::vector<double> xs;
    for (int i : cfg.sensor_order) xs.push_back(cfg.sensor_x[i]);
    for (int o = 0; o < no; ++o) {
      resp1.col(o) = dns.wall_shear_response(shapes[cfg.actuator_order[o]], false, xs);
      resp2.col(o) = dns.wall_shear_response(shapes[cfg.actuator_order[o]], true, xs);
    }
  }
  std::unique_ptr<ProportionalLoop> prop;  // eq. (33), solved implicitly with the flow
  if (cfg.control == ControlType::Proportional) prop = std::make_unique<ProportionalLoop>(dns, cfg.proportional);

  Series ser;
  std::vector<Snapshot> snaps;
  const std::string ckpt = opt.out_dir + "/checkpoint.h5";

  auto save_checkpoint = [&]() {
    io::H5Writer w(ckpt);
    io::write_provenance(w, toml);
    const auto s = dns.state();
    w.write_scalar("/t", s.t);
    w.write_scalar("/step", double(s.step));
    w.write_scalar("/have_prev", s.have_prev ? 1.0 : 0.0);
    w.write("/psih", s.psih);
    w.write("/zetah_prev", s.zetah_prev);
    w.write("/nh_prev", s.nh_prev);
    w.write("/g", std::vector<double>(s.g.data(), s.g.data() + s.g.size()));
    w.write("/loop/state", std::vector<double>(loop.state_.data(), loop.state_.data() + loop.state_.size()));
    w.write("/loop/y_prev", std::vector<double>(loop.y_prev_.data(), loop.y_prev_.data() + loop.y_prev_.size()));
    w.write_scalar("/loop/have_prev", loop.have_prev_ ? 1.0 : 0.0);
    w.write_scalar("/last_bdf2", s.last_bdf2 ? 1.0 : 0.0);
    for (auto [name, v] : {std::pair{"t", &ser.t}, {"y", &ser.y}, {"q", &ser.q}, {"u", &ser.u},
                           {"wall_t", &ser.wall_t}, {"wall_tau", &ser.wall_tau}, {"wall_v", &ser.wall_v},
                           {"vmax", &ser.vmax}, {"taumax", &ser.taumax}})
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
  };

  if (!opt.restart.empty()) {
    const Checkpoint c = read_checkpoint(opt.restart, dns, loop, ns, na);
    dns.restore(c.state);
    loop.state_ = c.loop_state;
    loop.y_prev_ = c.loop_y_prev;
    loop.have_prev_ = c.loop_have_prev;
    ser = c.series;
    io::H5Reader r(opt.restart);
    const int nsnap = r.exists("/snaps/count") ? int(r.read("/snaps/count")[0]) : 0;
    for (int i = 0; i < nsnap; ++i) {
      const std::string g = fmt::format("/snaps/s{:04d}", i);
      snaps.push_back({r.read(g + "/t")[0], r.read_matrix(g + "/psi"), r.read_matrix(g + "/u"), r.read_matrix(g + "/v")});
    }
  } else if (cfg.init_with_modes && !modes.empty()) {
    dns.set_state(mode_field(dns, modes, 0.0), 0.0);
  }

  const double dt = cfg.dns.dt;
  const long nsteps = std::lround(cfg.t_end / dt);
  auto step_of = [&](double t) { return std::lround(t / dt); };
  const long ckpt_every = cfg.checkpoint_every > 0 ? std::max(1L, step_of(cfg.checkpoint_every)) : 0;
  RunResult res;
  io::Progress bar(opt.progress ? nsteps - dns.step_count() : 0, "simulate");
  const auto t0 = std::chrono::steady_clock::now();
  const long first = dns.step_count();
  const bool resumed = !opt.restart.empty();
  Eigen::VectorXd q = loop.q();
  Eigen::VectorXd ysens(ns), yin(loop.inputs());
  const ChannelDns::WallProbe probe = dns.wall_probe(cfg.sensor_x);  // point sensors: weights computed once

  for (long n = first; n <= nsteps; ++n) {
    const double t = dns.time();
    const Eigen::VectorXd tau = dns.wall_shear();
    ysens = dns.wall_shear_at(probe);
    // divergence: NaN or blow-up, with time and place
    Eigen::Index imax = 0;
    const double tmax = tau.cwiseAbs().maxCoeff(&imax);
    if (!dns.finite() || !std::isfinite(tmax) || tmax > cfg.max_shear) {
      res.diverged = true;
      res.t_fail = t;
      if (!std::isfinite(tmax))
        for (int i = 0; i < nx; ++i)
          if (!std::isfinite(tau(i))) { imax = i; break; }
      res.x_fail = dns.x()(imax);
      res.message = fmt::format("diverged at t = {:.4f} (step {}), x = {:.4f}: |wall shear perturbation| = {} > "
                                "cfd.divergence.max_shear = {}; last checkpoint kept in {}",
                                t, n, res.x_fail, tmax, cfg.max_shear, ckpt);
      break;
    }
    if (loop_on) {
      for (int i = 0; i < int(cfg.sensor_order.size()); ++i) yin(i) = ysens(cfg.sensor_order[i]);
    } else {
      yin.setZero();
    }
    const bool record = !(resumed && n == first);  // already recorded before the checkpoint
    if (record && n % cfg.series_every == 0) {
      ser.t.push_back(t);
      for (int s = 0; s < ns; ++s) ser.y.push_back(ysens(s));
      const Eigen::VectorXd u = loop_on ? loop.pump_input(yin) : Eigen::VectorXd::Zero(loop.outputs());
      for (int a = 0; a < na; ++a) {
        double qa = 0, ua = 0;
        for (int o = 0; loop_on && o < int(cfg.actuator_order.size()); ++o)
          if (cfg.actuator_order[o] == a) qa += q(o), ua += u(o);
        ser.q.push_back(qa);
        ser.u.push_back(ua);
      }
      const Eigen::VectorXd vw = dns.wall_velocity();
      double vm = 0, tm = 0;
      for (int i = 0; i < nx; ++i)
        if (dns.x()(i) < cfg.dns.length) vm = std::max(vm, std::abs(vw(i))), tm = std::max(tm, std::abs(tau(i)));
      ser.vmax.push_back(vm);
      ser.taumax.push_back(tm);
    }
    for (double wt : cfg.wall_times)
      if (record && step_of(wt) == n) {
        ser.wall_t.push_back(t);
        const Eigen::VectorXd vw = dns.wall_velocity();
        ser.wall_tau.insert(ser.wall_tau.end(), tau.data(), tau.data() + nx);
        ser.wall_v.insert(ser.wall_v.end(), vw.data(), vw.data() + nx);
      }
    for (double ft : cfg.field_times)
      if (record && step_of(ft) == n) snaps.push_back({t, dns.psi(), dns.u_field(), dns.v_field()});
    if (ckpt_every > 0 && n > first && n % ckpt_every == 0) save_checkpoint();
    if (n == nsteps) break;
    // SIGINT / SIGTERM: stop here, between steps; the state of step n (recorded above) goes into the
    // checkpoint and the outputs below, and --restart continues from it bit-identically.
    if (io::stop_requested()) {
      res.interrupted = true;
      break;
    }

    // wall condition for t^{n+1} (eq. (29)): the known part first ...
    Eigen::VectorXd g = Eigen::VectorXd::Zero(nx);
    if (cfg.disturbance_enabled)
      g += cfg.disturbance_amplitude * std::sin(cfg.disturbance_omega * (t + dt)) * dshape;
    const bool active = t + 0.5 * dt >= cfg.control_start;
    dns.set_lower_wall(g);
    const bool bdf2 = dns.next_step_bdf2();
    dns.step();
    // ... then the feedback part, solved together with the flow at t^{n+1} (implicit coupling)
    if (loop_on && active) {
      Eigen::VectorXd y0(yin.size());
      const Eigen::VectorXd yall = dns.wall_shear_at(probe);
      for (int i = 0; i < int(cfg.sensor_order.size()); ++i) y0(i) = yall(cfg.sensor_order[i]);
      const Eigen::MatrixXd& r = bdf2 ? resp2 : resp1;
      q = loop.solve_implicit(yin, y0, r);
      Eigen::VectorXd dg = Eigen::VectorXd::Zero(nx);
      for (int o = 0; o < int(cfg.actuator_order.size()); ++o) dg += q(o) * shapes[cfg.actuator_order[o]];
      dns.add_wall_correction(dg);
      loop.commit(y0 + r * q);
    }
    if (prop && active) prop->apply(dns, bdf2);
    bar.tick();
  }
  bar.finish();
  res.steps = dns.step_count() - first;
  res.t_reached = dns.time();
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  res.ms_per_step = res.steps > 0 ? 1e3 * res.wall_seconds / res.steps : 0;
  if (!res.diverged) save_checkpoint();

  // sensor rms over the last quarter of the recorded series
  const std::size_t nt = ser.t.size();
  res.sensor_rms.assign(ns, 0.0);
  if (nt > 0 && ns > 0) {
    const std::size_t from = nt - std::max<std::size_t>(1, nt / 4);
    for (int s = 0; s < ns; ++s) {
      double acc = 0;
      for (std::size_t i = from; i < nt; ++i) acc += ser.y[i * ns + s] * ser.y[i * ns + s];
      res.sensor_rms[s] = std::sqrt(acc / double(nt - from));
    }
    for (std::size_t i = from; i < nt && i < ser.vmax.size(); ++i) {
      res.max_wall_velocity = std::max(res.max_wall_velocity, ser.vmax[i]);
      res.max_wall_shear = std::max(res.max_wall_shear, ser.taumax[i]);
    }
  }

  io::H5Writer w(opt.out_dir + "/simulation.h5");
  io::write_provenance(w, toml);
  w.write("/series/t", ser.t);
  write_matrix_rows(w, "/series/sensor_shear", ser.y, ns);
  write_matrix_rows(w, "/series/q", ser.q, na);
  write_matrix_rows(w, "/series/u", ser.u, na);
  if (ser.vmax.size() == nt) {  // (older checkpoints lack them)
    w.write("/series/max_abs_wall_velocity", ser.vmax);
    w.write("/series/max_abs_wall_shear", ser.taumax);
  }
  w.write("/sensors/x", cfg.sensor_x.empty() ? std::vector<double>{} : cfg.sensor_x);
  std::vector<double> ax;
  for (const auto& a : cfg.actuators) ax.push_back(a.x0);
  w.write("/actuators/x0", ax);
  w.write("/wall/x", std::vector<double>(dns.x().data(), dns.x().data() + nx));
  w.write("/wall/t", ser.wall_t);
  write_matrix_rows(w, "/wall/shear", ser.wall_tau, nx);
  write_matrix_rows(w, "/wall/v", ser.wall_v, nx);
  w.attr("/", "physical_length", cfg.dns.length);
  w.attr("/", "re", cfg.dns.re);
  const std::string status = res.diverged ? "diverged" : res.interrupted ? "interrupted" : "ok";
  w.attr("/", "status", res.diverged ? res.message : status);
  w.attr("/", "t_reached", res.t_reached);
  w.attr("/", "ms_per_step", res.ms_per_step);
  w.commit();
  if (!snaps.empty()) write_fields(opt.out_dir, dns, snaps, toml);

  io::Json j;
  j["status"] = status;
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
  j["max_abs_wall_velocity_last_quarter"] = res.max_wall_velocity;
  j["max_abs_wall_shear_last_quarter"] = res.max_wall_shear;
  io::add_provenance(j, toml);
  io::write_json(opt.out_dir + "/summary.json", j);
  if (res.interrupted)
    throw io::Interrupted(io::stop_signal(),
                          fmt::format("simulate: interrupted by signal {} at t = {:.4f} (step {} of {}); the outputs so far "
                                      "and the checkpoint are in {}; continue with --restart {}",
                                      io::stop_signal(), res.t_reached, dns.step_count(), nsteps, opt.out_dir, ckpt));
  return res;
}

}  // namespace hinflow::cfd
