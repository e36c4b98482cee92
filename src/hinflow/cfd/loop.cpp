#include "hinflow/cfd/loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <filesystem>
#include <tuple>

#include <fmt/format.h>

#include "hinflow/cfd/disturbance.hpp"
#include "hinflow/control/interconnect.hpp"
#include "hinflow/io/error.hpp"
#include "hinflow/io/matfile.hpp"
#include "hinflow/stability/orr_sommerfeld.hpp"

namespace hinflow::cfd {
namespace {

bool has_controller(const SimulationConfig& cfg) {
  return cfg.control == ControlType::StateSpace || cfg.control == ControlType::Gain ||
         cfg.control == ControlType::Scheduled;
}

// A controller file, checked against the routing.
control::StateSpace routed_controller(const SimulationConfig& cfg, control::StateSpace k, const std::string& file) {
  require(k.inputs() == int(cfg.sensor_order.size()),
          fmt::format("cfd.control.sensor_order: the controller in {} has {} inputs, {} sensors are routed", file,
                      k.inputs(), cfg.sensor_order.size()));
  require(k.outputs() == int(cfg.actuator_order.size()),
          fmt::format("cfd.control.actuator_order: the controller in {} has {} outputs, {} actuators are routed", file,
                      k.outputs(), cfg.actuator_order.size()));
  return k;
}
control::StateSpace routed_controller(const SimulationConfig& cfg, const std::string& file) {
  return routed_controller(cfg, control::read_statespace(file), file);
}

// The solver options of the run: with a drift it starts at Re(0).
DnsOptions initial_dns(const SimulationConfig& cfg) {
  DnsOptions d = cfg.dns;
  d.re = cfg.drift.at(0.0, cfg.dns.re);
  return d;
}

// Type scheduled: the member whose interval (between the midpoints of neighbouring design Re) holds
// the measured Re, without hysteresis; -1 for other types.
int initial_member(const SimulationConfig& cfg) {
  if (cfg.control != ControlType::Scheduled) return -1;
  const auto& r = cfg.schedule.re;
  const double re_m = initial_dns(cfg).re * (1.0 + cfg.schedule.measurement_error);
  int i = 0;
  while (i + 1 < int(r.size()) && re_m > 0.5 * (r[i] + r[i + 1])) ++i;
  return i;
}

// The controller of the loop; uncontrolled actuators keep their pumps at rest: a zero controller.
control::StateSpace loop_controller(const SimulationConfig& cfg) {
  const int ns = int(cfg.sensor_x.size()), na = int(cfg.actuators.size());
  if (cfg.control == ControlType::StateSpace && !cfg.blocks.empty()) {  // a cascade: blockdiag of the blocks'
    std::vector<control::StateSpace> ks;
    for (const auto& b : cfg.blocks) ks.push_back(control::read_statespace(b.file));
    return routed_controller(cfg, control::append(ks), "the blocks' controllers");
  }
  if (cfg.control == ControlType::StateSpace) return routed_controller(cfg, cfg.control_file);
  if (cfg.control == ControlType::Scheduled)
    return routed_controller(cfg, cfg.schedule.files[std::size_t(initial_member(cfg))]);
  if (cfg.control == ControlType::Gain) {
    const auto n = long(cfg.sensor_order.size());
    return control::StateSpace::gain(cfg.gain * Eigen::MatrixXd::Identity(n, n));
  }
  return control::StateSpace::gain(Eigen::MatrixXd::Zero(std::max(na, 1), std::max(ns, 1)));
}

Eigen::Map<const Eigen::VectorXd> as_vector(const std::vector<double>& v) { return {v.data(), long(v.size())}; }
std::vector<double> as_std(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

}  // namespace

ClosedLoop::ClosedLoop(const SimulationConfig& cfg)
    : cfg_(cfg), dns_(initial_dns(cfg)), loop_on_(has_controller(cfg)), loop_(loop_controller(cfg), cfg.pump, cfg.dns.dt) {
  const int nx = dns_.nx();
  if (!cfg_.inflow_alpha_r.empty()) {  // omega chosen so that Re alpha = alpha_r (stability stage)
    stability::OrrSommerfeld os(dns_.reynolds(), stability::OrrSommerfeldOptions{cfg_.os_n});
    for (double ar : cfg_.inflow_alpha_r) os_modes_.push_back(os.spatial_mode_for_alpha_r(ar));
    for (const auto& m : os_modes_) os_omega_.push_back(m.omega.real());
  }
  phases_ = cfg_.inflow_phase;
  const std::vector<InflowMode> modes = inflow_modes(phases_);
  dns_.set_inflow(modes);
  for (const auto& g : cfg_.actuators) shapes_.push_back(panel_pair_shape(dns_, g));
  dshape_ = cfg_.disturbance_enabled ? panel_pair_shape(dns_, cfg_.disturbance_geometry) : Eigen::VectorXd::Zero(nx);
  build_responses(true);
  if (cfg_.control == ControlType::Scheduled) {
    initial_member_ = active_ = initial_member(cfg_);
    std::vector<control::StateSpace> ks;
    double rmax = -1;  // the largest real part of the members' poles
    std::string worst;
    for (const auto& f : cfg_.schedule.files) {
      ks.push_back(routed_controller(cfg_, f));
      if (ks.back().states() == 0) continue;
      const double r = ks.back().A.eigenvalues().real().maxCoeff();
      if (worst.empty() || r > rmax) rmax = r, worst = f;
    }
    interpolate_ = cfg_.schedule.method == ScheduleMethod::Interpolate;
    transfer_ = cfg_.schedule.transfer;
    if (transfer_ == ScheduleTransfer::Auto)  // warm where every member can run open loop
      transfer_ = rmax < 0 ? ScheduleTransfer::WarmBumpless : ScheduleTransfer::Bumpless;
    if (interpolate_)
      require(rmax < 0, fmt::format("cfd.control.schedule.method: \"interpolate\" runs every member on the measured "
                                    "signal and needs stable members; {} has an eigenvalue with real part {:.3g}",
                                    worst, rmax));
    else if (runs_warm(transfer_))
      require(rmax < 0, fmt::format("cfd.control.schedule.transfer: \"{}\" runs the inactive members open loop and "
                                    "needs stable members; {} has an eigenvalue with real part {:.3g}",
                                    schedule_transfer_name(transfer_), worst, rmax));
    for (const auto& k : ks) bank_.emplace_back(k, cfg_.pump, cfg_.dns.dt);
    if (interpolate_) interpolate_at(measured_re());
  }
  if (cfg_.control == ControlType::Proportional) prop_ = std::make_unique<ProportionalLoop>(dns_, cfg_.proportional);
  if (cfg_.control == ControlType::Fxlms) setup_fxlms();
  probe_ = dns_.wall_probe(cfg_.sensor_x);  // point sensors: weights computed once
  if (cfg_.init_with_modes && !modes.empty()) dns_.set_state(mode_field(dns_, modes, 0.0), 0.0);
  q_ = loop_.q();
  initial_ = dns_.state();
}

// Influence matrices of the implicit feedback (exact: the step is linear in the wall value); they
// depend on the solver's operators, so they are rebuilt with them. sbdf1 = false leaves the SBDF1
// one (start-up step only) to be built when first needed, as the solver does with its operators.
void ClosedLoop::build_responses(bool sbdf1) {
  if (!loop_on_) return;
  const int ni = int(cfg_.sensor_order.size()), no = int(cfg_.actuator_order.size());
  resp1_.resize(ni, no);
  resp2_.resize(ni, no);
  std::vector<double> xs;
  for (int i : cfg_.sensor_order) xs.push_back(cfg_.sensor_x[i]);
  for (int o = 0; o < no; ++o) {
    if (sbdf1) resp1_.col(o) = dns_.wall_shear_response(shapes_[cfg_.actuator_order[o]], false, xs);
    resp2_.col(o) = dns_.wall_shear_response(shapes_[cfg_.actuator_order[o]], true, xs);
  }
  resp1_stale_ = !sbdf1;
}

// Everything that depends on Re (see the header): operators, inlet modes at their fixed omega,
// implicit-coupling matrices, the proportional law's coupling.
void ClosedLoop::update_reynolds(double re, bool timed) {
  const auto t0 = std::chrono::steady_clock::now();
  dns_.set_reynolds(re);
  if (!os_omega_.empty()) {
    stability::OrrSommerfeld os(re, stability::OrrSommerfeldOptions{cfg_.os_n});
    for (std::size_t i = 0; i < os_omega_.size(); ++i) os_modes_[i] = os.spatial_mode(os_omega_[i]);
    dns_.set_inflow(inflow_modes(phases_));
  }
  build_responses(false);
  if (prop_) prop_ = std::make_unique<ProportionalLoop>(dns_, cfg_.proportional);
  ++re_updates_;
  if (timed) {
    ++re_timed_;
    re_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
}

// Method interpolate: the weights of the members at the measured Re (hat functions on the design
// Re: they sum to 1, at most two are nonzero, member i alone at Re_i; the nearest member outside
// the range), and the loop of their weighted sum with the state carried over (loop.hpp).
std::vector<double> ClosedLoop::schedule_weights(double re_m) const {
  const auto& r = cfg_.schedule.re;
  std::vector<double> w(r.size(), 0.0);
  if (re_m <= r.front()) {
    w.front() = 1;
  } else if (re_m >= r.back()) {
    w.back() = 1;
  } else {
    std::size_t i = 0;
    while (re_m > r[i + 1]) ++i;
    // the blend zone [mid - b d / 2, mid + b d / 2] (cfd.control.schedule.blend = b); b = 1: [Re_i, Re_(i+1)]
    const double d = r[i + 1] - r[i], lo = 0.5 * (r[i] + r[i + 1]) - 0.5 * cfg_.schedule.blend * d;
    const double l = std::clamp((re_m - lo) / (cfg_.schedule.blend * d), 0.0, 1.0);
    w[i] = 1 - l;
    w[i + 1] = l;
  }
  return w;
}

double ClosedLoop::measured_re() const { return dns_.reynolds() * (1.0 + cfg_.schedule.measurement_error); }

void ClosedLoop::interpolate_at(double re_m) {
  interp_re_ = re_m;
  const std::vector<double> w = schedule_weights(re_m);
  DiscreteLoop l = DiscreteLoop::interpolated(bank_, w);
  if (loop_.state_.size() == l.state_.size()) {  // continuous: only the output rows change
    l.state_ = loop_.state_;
    l.y_prev_ = loop_.y_prev_;
    l.have_prev_ = loop_.have_prev_;
  }
  loop_ = std::move(l);
  active_ = int(std::max_element(w.begin(), w.end()) - w.begin());
}

int ClosedLoop::schedule_target(double re_m, int i) const {
  const auto& r = cfg_.schedule.re;
  const double h = cfg_.schedule.hysteresis;
  while (i + 1 < int(r.size()) && re_m > 0.5 * (r[i] + r[i + 1]) * (1.0 + h)) ++i;
  while (i > 0 && re_m < 0.5 * (r[i - 1] + r[i]) * (1.0 - h)) --i;
  return i;
}

void ClosedLoop::switch_member(int j, const Eigen::VectorXd& yin) {
  bank_[std::size_t(active_)] = loop_;  // the outgoing member as it is (it runs on in parallel when warm)
  DiscreteLoop& in = bank_[std::size_t(j)];
  if (transfer_ == ScheduleTransfer::None) in.rest();
  using T = DiscreteLoop::Transfer;
  in.take_over(loop_, yin, transfer_ == ScheduleTransfer::Bumpless       ? T::Bumpless
                           : transfer_ == ScheduleTransfer::MinimumNorm  ? T::MinimumNorm
                           : transfer_ == ScheduleTransfer::WarmBumpless ? T::Correct
                                                                         : T::Keep);
  loop_ = in;
  active_ = j;
  switch_t_.push_back(dns_.time());
  switch_to_.push_back(j);
}

// The FXLMS controller: its secondary-path model from the design's plant, the rules for taps and
// step size (cfd/schema.cpp), its pumps.
void ClosedLoop::setup_fxlms() {
  namespace fs = std::filesystem;
  const FxlmsConfig& f = cfg_.fxlms;
  const std::string key = "cfd.control.fxlms.plant";
  require(fs::is_regular_file(f.plant), fmt::format("{}: no such file '{}'", key, f.plant));
  control::StateSpace p;
  double nmeas = 0, ncon = 0;
  try {
    p = control::read_statespace(f.plant);
    const std::string ext = fs::path(f.plant).extension().string();
    if (ext == ".h5" || ext == ".hdf5") {
      io::H5Reader r(f.plant);
      nmeas = r.read_scalar("/nmeas");
      ncon = r.read_scalar("/ncon");
    } else {
      io::MatReader r(f.plant);
      nmeas = r.scalar("nmeas");
      ncon = r.scalar("ncon");
    }
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: {} (the generalised plant of hinflow design, with scalars nmeas and ncon)", key,
                                 e.what()));
  }
  require(nmeas >= 1 && ncon >= 1 && nmeas == std::floor(nmeas) && ncon == std::floor(ncon) && nmeas <= p.outputs() &&
              ncon <= p.inputs(),
          fmt::format("{}: nmeas = {}, ncon = {} do not fit a plant of {} outputs and {} inputs", key, nmeas, ncon,
                      p.outputs(), p.inputs()));
  const int nm = int(nmeas), nc = int(ncon);
  require(int(cfg_.sensor_order.size()) == nm,
          fmt::format("cfd.control.sensor_order: the plant in {} has {} measurements, {} sensors are routed", f.plant, nm,
                      cfg_.sensor_order.size()));
  require(int(cfg_.actuator_order.size()) == nc,
          fmt::format("cfd.control.actuator_order: the plant in {} has {} pump inputs, {} actuators are routed", f.plant,
                      nc, cfg_.actuator_order.size()));
  auto row_of = [&](int sensor) {
    return int(std::find(cfg_.sensor_order.begin(), cfg_.sensor_order.end(), sensor) - cfg_.sensor_order.begin());
  };
  // u -> y block; the error rows and the reference row
  const Eigen::MatrixXd B = p.B.rightCols(nc), C = p.C.bottomRows(nm), D = p.D.bottomRightCorner(nm, nc);
  fx_err_ = f.error_sensors;
  const int ne = int(fx_err_.size());
  Eigen::MatrixXd Ce(ne, C.cols()), De(ne, nc);
  for (int j = 0; j < ne; ++j) {
    Ce.row(j) = C.row(row_of(fx_err_[std::size_t(j)]));
    De.row(j) = D.row(row_of(fx_err_[std::size_t(j)]));
  }
  const double ts = f.sample_every * cfg_.dns.dt;
  const control::DiscreteStateSpace sec = control::c2d_zoh(control::StateSpace(p.A, B, Ce, De), ts);
  std::optional<control::DiscreteStateSpace> neut;
  if (f.neutralise_feedback) {
    const int r = row_of(f.reference_sensor);
    neut = control::c2d_zoh(control::StateSpace(p.A, B, C.row(r), D.row(r)), ts);
  }
  // the rules: secondary path timing from its impulse response over 1000 time units
  const control::PathTiming pt = control::path_timing(sec, int(std::ceil(1000.0 / ts)));
  FxlmsSummary& s = fx_info_;
  s.ts = ts;
  s.sample_every = f.sample_every;
  s.model_states = p.states();
  s.delay = pt.delay;
  s.settling = pt.settling;
  s.neutralise = f.neutralise_feedback;
  s.reference_sensor = f.reference_sensor;
  s.error_sensors = f.error_sensors;
  s.start = f.start;
  s.taps_rule = f.taps == 0;
  s.step_rule = f.step_size == 0;
  {  // TS group velocity d omega / d alpha_r by central differences of the spatial Orr-Sommerfeld mode
    const double ar = cfg_.inflow_alpha_r.empty() ? 1.0 : cfg_.inflow_alpha_r[0], h = 0.01;
    stability::OrrSommerfeld os(cfg_.dns.re, stability::OrrSommerfeldOptions{cfg_.os_n});
    s.group_velocity =
        (os.spatial_mode_for_alpha_r(ar + h).omega.real() - os.spatial_mode_for_alpha_r(ar - h).omega.real()) / (2 * h);
  }
  double xe = cfg_.sensor_x[std::size_t(f.reference_sensor)];
  for (int i : fx_err_) xe = std::max(xe, cfg_.sensor_x[std::size_t(i)]);
  s.primary_delay = s.group_velocity > 0 ? (xe - cfg_.sensor_x[std::size_t(f.reference_sensor)]) / s.group_velocity : 0;
  s.taps = f.taps > 0 ? f.taps : std::max(1, int(std::ceil(s.primary_delay / ts)) + pt.settling);
  s.step_bound = control::step_bound(s.taps, pt.delay);
  s.step_size = f.step_size > 0 ? f.step_size : f.step_fraction * s.step_bound;
  control::FxlmsOptions o;
  o.taps = s.taps;
  o.step_size = s.step_size;
  o.leakage = f.leakage;
  o.warmup = std::min(s.taps, pt.settling);  // the filtered references have built up after the settling
  fx_ = std::make_unique<control::Fxlms>(sec, neut ? &*neut : nullptr, o);
  fx_pumps_ = std::make_unique<DiscreteLoop>(control::StateSpace::gain(Eigen::MatrixXd::Identity(actuators(), actuators())),
                                             cfg_.pump, cfg_.dns.dt);
  fx_u_ = Eigen::VectorXd::Zero(actuators());
}

std::optional<FxlmsSummary> ClosedLoop::fxlms_summary() const {
  if (!fx_) return std::nullopt;
  FxlmsSummary s = fx_info_;
  s.weight_norm = fx_->state().w.norm();
  return s;
}

std::vector<double> ClosedLoop::forcing_omega() const {
  std::vector<double> w;
  for (std::size_t i = 0; i < os_modes_.size(); ++i)
    if (cfg_.inflow_amplitude[i] != 0) w.push_back(os_modes_[i].omega.real());
  if (cfg_.disturbance_enabled && cfg_.disturbance_amplitude != 0) w.push_back(cfg_.disturbance_omega);
  return w;
}

std::vector<bool> ClosedLoop::fed_back() const {
  std::vector<bool> f(cfg_.sensor_x.size(), false);
  if (has_controller(cfg_))
    for (int i : cfg_.sensor_order) f[static_cast<std::size_t>(i)] = true;
  if (fx_) {
    f[static_cast<std::size_t>(cfg_.fxlms.reference_sensor)] = true;
    for (int i : fx_err_) f[static_cast<std::size_t>(i)] = true;
  }
  return f;
}

std::vector<InflowMode> ClosedLoop::inflow_modes(const std::vector<double>& phases) const {
  std::vector<InflowMode> modes;
  for (std::size_t i = 0; i < os_modes_.size(); ++i)
    modes.push_back(inflow_mode(os_modes_[i], dns_.y(), std::polar(cfg_.inflow_amplitude[i], phases[i])));
  return modes;
}

Eigen::VectorXd ClosedLoop::controller_input(const Eigen::VectorXd& y) const {
  Eigen::VectorXd yin = Eigen::VectorXd::Zero(loop_.inputs());
  if (loop_on_)
    for (int i = 0; i < int(cfg_.sensor_order.size()); ++i) yin(i) = y(cfg_.sensor_order[i]);
  return yin;
}

void ClosedLoop::actuator_state(const Eigen::VectorXd& y, Eigen::VectorXd& q, Eigen::VectorXd& u) const {
  const int na = actuators();
  const Eigen::VectorXd yin = controller_input(y);
  const Eigen::VectorXd uk = loop_on_ ? loop_.pump_input(yin) : Eigen::VectorXd::Zero(loop_.outputs());
  q = Eigen::VectorXd::Zero(na);
  u = Eigen::VectorXd::Zero(na);
  for (int a = 0; a < na; ++a) {
    double qa = 0, ua = 0;
    for (int o = 0; loop_on_ && o < int(cfg_.actuator_order.size()); ++o)
      if (cfg_.actuator_order[o] == a) qa += q_(o), ua += uk(o);
    q(a) = qa;
    u(a) = ua;
  }
  if (ext_) {
    q += ext_->q();
    u += ext_u_;
  }
  if (fx_) {
    q += fx_pumps_->q();
    u += fx_u_;
  }
}

std::optional<Divergence> ClosedLoop::divergence(const Eigen::VectorXd& tau) const {
  Eigen::Index imax = 0;
  const double tmax = tau.cwiseAbs().maxCoeff(&imax);
  if (dns_.finite() && std::isfinite(tmax) && tmax <= cfg_.max_shear) return std::nullopt;
  if (!std::isfinite(tmax))
    for (Eigen::Index i = 0; i < tau.size(); ++i)
      if (!std::isfinite(tau(i))) {
        imax = i;
        break;
      }
  return Divergence{dns_.time(), dns_.x()(imax), tmax, dns_.step_count()};
}

void ClosedLoop::step(const Eigen::VectorXd& y) {
  const double t = dns_.time(), dt = cfg_.dns.dt;
  const int nx = dns_.nx();
  const Eigen::VectorXd yin = controller_input(y);
  // wall condition for t^{n+1} (eq. (29)): the known part first ...
  Eigen::VectorXd g = Eigen::VectorXd::Zero(nx);
  if (cfg_.disturbance_enabled) g += cfg_.disturbance_amplitude * std::sin(cfg_.disturbance_omega * (t + dt)) * dshape_;
  if (ext_) {  // zero-order hold: the pump input is u_a over the whole step
    const Eigen::VectorXd qa = ext_->hold(ext_u_);
    for (int a = 0; a < actuators(); ++a) g += qa(a) * shapes_[a];
  }
  if (fx_) {  // a new FXLMS sample every sample_every steps, held until the next
    if (dns_.step_count() % cfg_.fxlms.sample_every == 0) {
      Eigen::VectorXd e(long(fx_err_.size()));
      for (std::size_t j = 0; j < fx_err_.size(); ++j) e(long(j)) = y(fx_err_[j]);
      const Eigen::VectorXd& uo = fx_->step(y(cfg_.fxlms.reference_sensor), e, t + 0.5 * dt >= cfg_.fxlms.start);
      fx_u_.setZero();
      for (int o = 0; o < int(cfg_.actuator_order.size()); ++o) fx_u_(cfg_.actuator_order[std::size_t(o)]) += uo(o);
    }
    const Eigen::VectorXd qf = fx_pumps_->hold(fx_u_);
    for (int a = 0; a < actuators(); ++a) g += qf(a) * shapes_[a];
  }
  const bool active = t + 0.5 * dt >= cfg_.control_start;
  if (cfg_.drift.enabled()) {  // the operator update rule of simulate.hpp (ReynoldsDrift)
    const long n = dns_.step_count();
    if (n % cfg_.drift.update_every == 0) {
      const double re_new = cfg_.drift.at(double(n + 1) * dt, cfg_.dns.re), re_op = dns_.reynolds();
      if (std::abs(re_new - re_op) > cfg_.drift.tolerance * re_op) update_reynolds(re_new, true);
    }
  }
  if (interpolate_) {
    if (measured_re() != interp_re_) interpolate_at(measured_re());  // Re changes only at operator updates
  } else if (!bank_.empty()) {
    const int j = schedule_target(measured_re(), active_);
    if (j != active_ && active) {
      switch_member(j, yin);
    } else if (j != active_) {  // before the controller starts every member is at rest: no transfer
      loop_ = bank_[std::size_t(j)];
      active_ = j;
    }
  }
  dns_.set_lower_wall(g);
  const bool bdf2 = dns_.next_step_bdf2();
  dns_.step();
  // ... then the feedback part, solved together with the flow at t^{n+1} (implicit coupling)
  if (loop_on_ && active) {
    const Eigen::VectorXd y0 = controller_input(dns_.wall_shear_at(probe_));
    if (!bdf2 && resp1_stale_) build_responses(true);
    const Eigen::MatrixXd& r = bdf2 ? resp2_ : resp1_;
    q_ = loop_.solve_implicit(yin, y0, r);
    Eigen::VectorXd dg = Eigen::VectorXd::Zero(nx);
    for (int o = 0; o < int(cfg_.actuator_order.size()); ++o) dg += q_(o) * shapes_[cfg_.actuator_order[o]];
    dns_.add_wall_correction(dg);
    const Eigen::VectorXd y1 = y0 + r * q_;
    loop_.commit(y1);
    if (runs_warm(transfer_) && !bank_.empty() && !interpolate_) {
      // the inactive members on the same sensor signal (linear over the step, y^n to y^{n+1})
      const Eigen::MatrixXd none = Eigen::MatrixXd::Zero(r.rows(), r.cols());
      for (int k = 0; k < int(bank_.size()); ++k)
        if (k != active_) {
          bank_[std::size_t(k)].solve_implicit(yin, y1, none);
          bank_[std::size_t(k)].commit(y1);
        }
    }
  }
  if (prop_ && active) prop_->apply(dns_, bdf2);
}

void ClosedLoop::enable_external_actions() {
  require(actuators() > 0, "cfd.actuators.x0: external actions need at least one actuator");
  if (ext_) return;
  ext_ = std::make_unique<DiscreteLoop>(control::StateSpace::gain(Eigen::MatrixXd::Identity(actuators(), actuators())),
                                        cfg_.pump, cfg_.dns.dt);
  ext_u_ = Eigen::VectorXd::Zero(actuators());
}

void ClosedLoop::set_external_action(const Eigen::VectorXd& u) {
  require(ext_ != nullptr, "action: this run takes no external actions");
  require(u.size() == actuators(), fmt::format("action: {} values given, the run has {} actuators (cfd.actuators.x0)",
                                               u.size(), actuators()));
  require(u.allFinite(), "action: holds a value that is not finite");
  ext_u_ = u;
}

void ClosedLoop::set_phases(const std::vector<double>& phases) {
  require(phases.size() == cfg_.inflow_alpha_r.size(),
          fmt::format("{} phases given, the run has {} inlet modes (cfd.inflow.alpha_r)", phases.size(),
                      cfg_.inflow_alpha_r.size()));
  phases_ = phases;
  dns_.set_inflow(inflow_modes(phases_));
}

void ClosedLoop::reset(const std::vector<double>* phases) {
  if (cfg_.drift.enabled() && dns_.reynolds() != cfg_.drift.at(0.0, cfg_.dns.re))
    update_reynolds(cfg_.drift.at(0.0, cfg_.dns.re), false);
  set_phases(phases ? *phases : cfg_.inflow_phase);
  if (phases == nullptr || phases->empty() || !cfg_.init_with_modes) {
    dns_.restore(initial_);
  } else {  // the initial field follows the phases
    dns_.set_state(mode_field(dns_, inflow_modes(*phases), 0.0), 0.0);
    ChannelDns::State s = dns_.state();
    s.step = 0;
    dns_.restore(s);
  }
  for (auto& b : bank_) b.rest();
  if (interpolate_) {
    interpolate_at(measured_re());
  } else if (!bank_.empty()) {
    active_ = initial_member_;
    loop_ = bank_[std::size_t(active_)];
    switch_t_.clear();
    switch_to_.clear();
  }
  loop_.rest();
  q_ = loop_.q();
  if (ext_) {
    ext_->rest();
    ext_u_.setZero();
  }
  if (fx_) {
    fx_->rest();
    fx_pumps_->rest();
    fx_u_.setZero();
  }
}

void ClosedLoop::write_state(io::H5Writer& w) const {
  const auto s = dns_.state();
  w.write_scalar("/t", s.t);
  w.write_scalar("/step", double(s.step));
  w.write_scalar("/have_prev", s.have_prev ? 1.0 : 0.0);
  w.write("/psih", s.psih);
  w.write("/zetah_prev", s.zetah_prev);
  w.write("/nh_prev", s.nh_prev);
  w.write("/g", as_std(s.g));
  w.write("/loop/state", as_std(loop_.state_));
  w.write("/loop/y_prev", as_std(loop_.y_prev_));
  w.write_scalar("/loop/have_prev", loop_.have_prev_ ? 1.0 : 0.0);
  w.write_scalar("/last_bdf2", s.last_bdf2 ? 1.0 : 0.0);
  if (cfg_.drift.enabled()) {
    w.write_scalar("/drift/re_operator", dns_.reynolds());
    w.write_scalar("/drift/updates", double(re_updates_));
  }
  if (!bank_.empty()) {
    w.write_scalar("/schedule/active", double(active_));
    w.write("/schedule/switch_t", switch_t_);
    std::vector<double> to(switch_to_.begin(), switch_to_.end());
    w.write("/schedule/switch_to", to);
    for (std::size_t k = 0; k < bank_.size(); ++k) {
      const std::string g = fmt::format("/schedule/member{}", k);
      w.write(g + "/state", as_std(bank_[k].state_));
      w.write(g + "/y_prev", as_std(bank_[k].y_prev_));
      w.write_scalar(g + "/have_prev", bank_[k].have_prev_ ? 1.0 : 0.0);
    }
  }
  if (ext_) {
    w.write("/external/state", as_std(ext_->state_));
    w.write("/external/y_prev", as_std(ext_->y_prev_));
    w.write_scalar("/external/have_prev", ext_->have_prev_ ? 1.0 : 0.0);
    w.write("/external/u", as_std(ext_u_));
  }
  if (fx_) {
    const control::FxlmsState& f = fx_->state();
    w.write("/fxlms/w", f.w);
    w.write("/fxlms/r", as_std(f.r));
    w.write("/fxlms/x", f.x);
    w.write("/fxlms/z", f.z);
    w.write_scalar("/fxlms/r_prev", f.r_prev);
    w.write("/fxlms/zf", as_std(f.zf));
    w.write("/fxlms/u_prev", as_std(f.u_prev));
    w.write_scalar("/fxlms/power", f.power);
    w.write_scalar("/fxlms/samples", f.samples);
    w.write("/fxlms/pumps/state", as_std(fx_pumps_->state_));
    w.write("/fxlms/pumps/y_prev", as_std(fx_pumps_->y_prev_));
    w.write_scalar("/fxlms/pumps/have_prev", fx_pumps_->have_prev_ ? 1.0 : 0.0);
    w.write("/fxlms/pumps/u", as_std(fx_u_));
  }
}

// Every dataset present, of the size the solver, the controller and the sensors/actuators need,
// times and step counts finite: a damaged or foreign file must not reach the solver.
void ClosedLoop::read_state(const io::H5Reader& r, const std::string& path) {
  auto bad = [&](const std::string& what) { return InputError(path + ": " + what); };
  const ChannelDns::State fresh = dns_.state();  // the shapes this configuration needs
  ChannelDns::State s;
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
  if (long(g.size()) != dns_.nx()) throw bad(fmt::format("/g has {} values, cfd.grid.nx is {}", g.size(), dns_.nx()));
  s.g = as_vector(g);
  const auto ls = r.read("/loop/state"), ly = r.read("/loop/y_prev");
  const bool lhp = r.read_scalar("/loop/have_prev") != 0;
  if (ext_ != nullptr) {
    if (!r.exists("/external/state")) throw bad("holds no external actions (/external), this run takes them");
    const auto es = r.read("/external/state"), ey = r.read("/external/y_prev"), eu = r.read("/external/u");
    if (long(es.size()) != ext_->state_.size() || long(ey.size()) != actuators() || long(eu.size()) != actuators())
      throw bad("its external actions do not match the actuators of this configuration");
    ext_->state_ = as_vector(es);
    ext_->y_prev_ = as_vector(ey);
    ext_->have_prev_ = r.read_scalar("/external/have_prev") != 0;
    ext_u_ = as_vector(eu);
  } else if (r.exists("/external/state")) {
    throw bad("holds external actions (/external): it was written by a stepping interface, not by simulate");
  }
  control::FxlmsState fs;
  Eigen::VectorXd fps, fpy, fpu;
  bool fphp = false;
  if (fx_ != nullptr) {
    if (!r.exists("/fxlms/w")) throw bad("holds no FXLMS controller state (/fxlms), this run has one");
    // empty vectors are written as zero-length datasets: an empty neutralisation state reads back empty
    auto vec = [&](const char* name) { return Eigen::VectorXd(as_vector(r.read(name))); };
    auto mat = [&](const char* name, long rows, long cols) {
      Eigen::MatrixXd m = r.read_matrix(name);
      if (m.rows() != rows || m.cols() != cols)
        throw bad(fmt::format("{} is {} x {}, this configuration's FXLMS controller needs {} x {}", name, m.rows(),
                              m.cols(), rows, cols));
      return m;
    };
    const control::FxlmsState& now = fx_->state();
    fs.w = mat("/fxlms/w", now.w.rows(), now.w.cols());
    fs.r = vec("/fxlms/r");
    fs.x = mat("/fxlms/x", now.x.rows(), now.x.cols());
    fs.z = mat("/fxlms/z", now.z.rows(), now.z.cols());
    fs.r_prev = r.read_scalar("/fxlms/r_prev");
    fs.zf = vec("/fxlms/zf");
    fs.u_prev = vec("/fxlms/u_prev");
    fs.power = r.read_scalar("/fxlms/power");
    fs.samples = r.read_scalar("/fxlms/samples");
    fx_->check_state(fs, path + ": its FXLMS controller");
    fps = vec("/fxlms/pumps/state");
    fpy = vec("/fxlms/pumps/y_prev");
    fpu = vec("/fxlms/pumps/u");
    fphp = r.read_scalar("/fxlms/pumps/have_prev") != 0;
    if (fps.size() != fx_pumps_->state_.size() || fpy.size() != fx_pumps_->y_prev_.size() || fpu.size() != actuators() ||
        !fps.allFinite() || !fpy.allFinite() || !fpu.allFinite())
      throw bad("its FXLMS pumps do not match the actuators of this configuration");
  } else if (r.exists("/fxlms/w")) {
    throw bad("holds an FXLMS controller state (/fxlms), this configuration has none (cfd.control.type)");
  }
  if (cfg_.drift.enabled()) {  // the operators of the straight run at this step (path independent)
    if (!r.exists("/drift/re_operator"))
      throw bad("holds no /drift/re_operator: it was written by a run without cfd.reynolds_drift");
    const double re_op = r.read_scalar("/drift/re_operator"), nup = r.read_scalar("/drift/updates");
    if (!(std::isfinite(re_op) && re_op > 0) || !(nup >= 0 && nup < 1e15))
      throw bad("/drift/re_operator or /drift/updates is not a valid number");
    if (re_op != dns_.reynolds()) update_reynolds(re_op, false);
    re_updates_ = long(nup);
  }
  if (!bank_.empty()) {
    if (!r.exists("/schedule/active")) throw bad("holds no /schedule: it was written by a run without type scheduled");
    const double a = r.read_scalar("/schedule/active");
    if (!(a >= 0 && a < double(bank_.size())) || a != std::floor(a))
      throw bad(fmt::format("/schedule/active is not a member index below {}", bank_.size()));
    for (std::size_t k = 0; k < bank_.size(); ++k) {
      const std::string g = fmt::format("/schedule/member{}", k);
      const auto st = r.read(g + "/state"), yp = r.read(g + "/y_prev");
      if (long(st.size()) != bank_[k].state_.size() || long(yp.size()) != bank_[k].y_prev_.size())
        throw bad(g + ": the checkpoint's member does not match cfd.control.schedule.files");
      bank_[k].state_ = as_vector(st);
      bank_[k].y_prev_ = as_vector(yp);
      bank_[k].have_prev_ = r.read_scalar(g + "/have_prev") != 0;
    }
    active_ = int(a);
    if (interpolate_) {  // the weights at the restored operators' Re; the state follows
      interpolate_at(measured_re());
    } else {
      loop_ = bank_[std::size_t(active_)];  // sizes for the check below; the state follows
    }
    switch_t_ = r.exists("/schedule/switch_t") ? r.read("/schedule/switch_t") : std::vector<double>{};
    const auto to = r.exists("/schedule/switch_to") ? r.read("/schedule/switch_to") : std::vector<double>{};
    if (to.size() != switch_t_.size()) throw bad("/schedule/switch_t and /schedule/switch_to differ in length");
    switch_to_.clear();
    for (double v : to) switch_to_.push_back(int(v));
  }
  if (long(ls.size()) != loop_.state_.size() || long(ly.size()) != loop_.y_prev_.size())
    throw bad("the checkpoint's controller does not match the configuration");
  dns_.restore(s);
  if (fx_ != nullptr) {
    fx_->state() = fs;
    fx_pumps_->state_ = fps;
    fx_pumps_->y_prev_ = fpy;
    fx_pumps_->have_prev_ = fphp;
    fx_u_ = fpu;
  }
  loop_.state_ = as_vector(ls);
  loop_.y_prev_ = as_vector(ly);
  loop_.have_prev_ = lhp;
  q_ = loop_.q();
}

}  // namespace hinflow::cfd
