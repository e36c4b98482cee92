#include "hinflow/cfd/actuation.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include <unsupported/Eigen/MatrixFunctions>

#include "hinflow/channel/model.hpp"
#include "hinflow/control/lyapunov.hpp"
#include "hinflow/io/error.hpp"

namespace hinflow::cfd {
namespace {
// 0 -> 1 smoothly (C-infinity) on [0, 1].
double ramp(double a) {
  if (a <= 0) return 0;
  if (a >= 1) return 1;
  return 1.0 / (1.0 + std::exp(1.0 / (a - 1.0) + 1.0 / a));
}
}  // namespace

Eigen::VectorXd panel_pair_shape(const ChannelDns& dns, const PanelPairGeometry& g) {
  require(g.panel_length > 0, "cfd.actuators.panel_length: must be positive");
  require(g.single || g.spacing >= g.panel_length, "cfd.actuators.spacing: must be >= panel_length");
  require(g.edge_width >= 0 && g.edge_width <= g.panel_length, "cfd.actuators.edge_width: must lie in [0, panel_length]");
  Eigen::VectorXd l(dns.nx());
  const double a1 = g.x0 - g.panel_length, b1 = g.x0;  // eq. (20): dl/dx = +1 on [x0 - pi/2, x0]
  const double a2 = a1 + g.spacing, b2 = b1 + g.spacing;  // dl/dx = -1 on [x0 + pi/2, x0 + pi]
  const double e = g.edge_width;
  auto ramp_integral = [e](double x, double edge) { return channel::panel_ramp_integral(x, edge, e); };
  for (int i = 0; i < dns.nx(); ++i) {
    const double x = dns.x()(i);
    double v;
    if (e == 0) {  // eq. (20) exactly
      v = std::clamp(x, a1, b1) - a1;
      if (!g.single) v -= std::clamp(x, a2, b2) - a2;
    } else {
      v = ramp_integral(x, a1) - ramp_integral(x, b1);
      if (!g.single) v -= ramp_integral(x, a2) - ramp_integral(x, b2);
    }
    l(i) = v;
  }
  close_in_fringe(dns, l);
  return l;
}

void close_in_fringe(const ChannelDns& dns, Eigen::VectorXd& g) {
  const double L = dns.options().length, lf = dns.lx() - L;
  if (lf <= 0) return;
  // the value reached at the end of the physical channel
  int iL = 0;
  for (int i = 0; i < dns.nx(); ++i)
    if (dns.x()(i) < L) iL = i;
  const double gl = g(iL);
  for (int i = iL + 1; i < dns.nx(); ++i) g(i) = gl * (1.0 - ramp((dns.x()(i) - L) / lf));
}

DiscreteLoop::DiscreteLoop(const control::StateSpace& k, const PumpModel& pump, double dt) {
  try {
    k.check();
  } catch (const std::exception& e) {
    throw InputError(std::string("cfd.control.file: inconsistent controller: ") + e.what());
  }
  nk_ = k.states();
  m_ = k.outputs();
  const int p = k.inputs();
  ak_ = k.A;
  ck_ = k.C;
  dk_ = k.D;
  bk_ = k.B;
  pc_ = pump.c;
  // z = [x_K; x_p]:  z' = [A_K 0; Bp C_K  Ap I] z + [B_K; Bp D_K] y,  q = [0  Cp I] z.
  const int n = nk_ + m_;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n), b = Eigen::MatrixXd::Zero(n, p);
  if (nk_ > 0) {
    a.topLeftCorner(nk_, nk_) = k.A;
    a.bottomLeftCorner(m_, nk_) = pump.b * k.C;
    b.topRows(nk_) = k.B;
  }
  a.bottomRightCorner(m_, m_) = pump.a * Eigen::MatrixXd::Identity(m_, m_);
  b.bottomRows(m_) = pump.b * k.D;
  // exp of [[A, B, 0], [0, 0, I/h], [0, 0, 0]] h: input linear over the step.
  Eigen::MatrixXd big = Eigen::MatrixXd::Zero(n + 2 * p, n + 2 * p);
  big.topLeftCorner(n, n) = a * dt;
  big.block(0, n, n, p) = b * dt;
  big.block(n, n + p, p, p) = Eigen::MatrixXd::Identity(p, p);
  const Eigen::MatrixXd e = big.exp();
  phi_ = e.topLeftCorner(n, n);
  gam0_ = e.block(0, n, n, p);
  gam1_ = e.block(0, n + p, n, p);
  state_ = Eigen::VectorXd::Zero(n);
  y_prev_ = Eigen::VectorXd::Zero(p);
}

Eigen::VectorXd DiscreteLoop::advance(const Eigen::VectorXd& y) {
  require(y.size() == inputs(), "cfd.control: sensor count does not match the controller inputs");
  const Eigen::VectorXd dy = have_prev_ ? Eigen::VectorXd(y - y_prev_) : Eigen::VectorXd::Zero(y.size());
  state_ = phi_ * state_ + gam0_ * y + gam1_ * dy;
  y_prev_ = y;
  have_prev_ = true;
  return q();
}

Eigen::VectorXd DiscreteLoop::solve_implicit(const Eigen::VectorXd& yn, const Eigen::VectorXd& y0,
                                             const Eigen::MatrixXd& r) {
  pending_a_ = phi_ * state_ + (gam0_ - gam1_) * yn;
  const Eigen::MatrixXd cg = pc_ * gam1_.bottomRows(m_);  // Cq G1
  const Eigen::MatrixXd lhs = Eigen::MatrixXd::Identity(m_, m_) - cg * r;
  const Eigen::VectorXd rhs = pc_ * pending_a_.tail(m_) + cg * y0;
  return lhs.partialPivLu().solve(rhs);
}

void DiscreteLoop::commit(const Eigen::VectorXd& y_next) {
  state_ = pending_a_ + gam1_ * y_next;
  y_prev_ = y_next;
  have_prev_ = true;
}

Eigen::VectorXd DiscreteLoop::hold(const Eigen::VectorXd& y) {
  state_ = phi_ * state_ + gam0_ * y;
  y_prev_ = y;
  have_prev_ = true;
  return q();
}

void DiscreteLoop::rest() {
  state_.setZero();
  y_prev_.setZero();
  have_prev_ = false;
}

void DiscreteLoop::take_over(const DiscreteLoop& from, const Eigen::VectorXd& y, Transfer transfer) {
  require(from.m_ == m_ && from.inputs() == inputs() && y.size() == inputs(),
          "cfd.control.schedule.files: the members must have the same inputs and outputs");
  if (transfer != Transfer::Keep && nk_ > 0) {
    const Eigen::VectorXd r = from.pump_input(y) - dk_ * y;
    if (transfer == Transfer::Correct)
      state_.head(nk_) += bumpless_map() * (r - ck_ * state_.head(nk_));
    else
      state_.head(nk_) = transfer == Transfer::Bumpless ? Eigen::VectorXd(bumpless_map() * r)
                                                        : Eigen::VectorXd(ck_.completeOrthogonalDecomposition().solve(r));
  }
  state_.tail(m_) = from.state_.tail(m_);
  y_prev_ = from.y_prev_;
  have_prev_ = from.have_prev_;
}

const Eigen::MatrixXd& DiscreteLoop::bumpless_map() const {
  if (bumpless_map_.size() > 0 || nk_ == 0) return bumpless_map_;
  const double alpha = ak_.eigenvalues().real().maxCoeff();
  const double s = std::max(0.0, alpha + kBumplessDiscountMargin);
  const Eigen::MatrixXd as = ak_ - s * Eigen::MatrixXd::Identity(nk_, nk_);
  // Null-space method (no inverse of W, which is nearly singular along weakly observable
  // directions): x = C^+ r + N z with C N = 0 (N: the last columns of Q in C^T = Q R), z minimising
  // (C^+ r + N z)^T W (C^+ r + N z).
  const Eigen::MatrixXd w = control::observability_gramian(as, ck_);
  const Eigen::MatrixXd cp = ck_.completeOrthogonalDecomposition().pseudoInverse();  // nk x m
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(ck_.transpose());
  const int free = nk_ - static_cast<int>(qr.rank());
  bumpless_map_ = cp;
  if (free == 0) return bumpless_map_;  // C x = r fixes x
  const Eigen::MatrixXd q = qr.householderQ();
  const Eigen::MatrixXd n = q.rightCols(free);
  const Eigen::MatrixXd h = n.transpose() * w * n;
  bumpless_map_ -= n * Eigen::MatrixXd(0.5 * (h + h.transpose())).completeOrthogonalDecomposition().solve(n.transpose() * w * cp);
  return bumpless_map_;
}

DiscreteLoop DiscreteLoop::interpolated(const std::vector<DiscreteLoop>& members, const std::vector<double>& w) {
  require(!members.empty() && w.size() == members.size(), "cfd.control.schedule.files: one weight per member");
  const DiscreteLoop& f = members.front();
  DiscreteLoop l;
  l.m_ = f.m_;
  l.pc_ = f.pc_;
  const int p = f.inputs();
  l.nk_ = 0;
  for (const auto& k : members) {
    require(k.m_ == f.m_ && k.inputs() == p, "cfd.control.schedule.files: the members must have the same inputs and outputs");
    l.nk_ += k.nk_;
  }
  const int n = l.nk_ + l.m_, m = l.m_;
  l.ak_ = Eigen::MatrixXd::Zero(l.nk_, l.nk_);
  l.bk_ = Eigen::MatrixXd::Zero(l.nk_, p);
  l.ck_ = Eigen::MatrixXd::Zero(m, l.nk_);
  l.dk_ = Eigen::MatrixXd::Zero(m, p);
  l.phi_ = Eigen::MatrixXd::Zero(n, n);
  l.gam0_ = Eigen::MatrixXd::Zero(n, p);
  l.gam1_ = Eigen::MatrixXd::Zero(n, p);
  l.phi_.bottomRightCorner(m, m) = f.phi_.bottomRightCorner(m, m);  // the pumps' own e^{a dt}, the same in every member
  int o = 0;
  for (std::size_t i = 0; i < members.size(); ++i) {
    const DiscreteLoop& k = members[i];
    const int nk = k.nk_;
    if (nk > 0) {
      l.ak_.block(o, o, nk, nk) = k.ak_;
      l.bk_.middleRows(o, nk) = k.bk_;
      l.ck_.middleCols(o, nk) = w[i] * k.ck_;
      l.phi_.block(o, o, nk, nk) = k.phi_.topLeftCorner(nk, nk);
      l.phi_.block(l.nk_, o, m, nk) = w[i] * k.phi_.bottomLeftCorner(m, nk);
      l.gam0_.middleRows(o, nk) = k.gam0_.topRows(nk);
      l.gam1_.middleRows(o, nk) = k.gam1_.topRows(nk);
    }
    l.dk_ += w[i] * k.dk_;
    l.gam0_.bottomRows(m) += w[i] * k.gam0_.bottomRows(m);
    l.gam1_.bottomRows(m) += w[i] * k.gam1_.bottomRows(m);
    o += nk;
  }
  l.state_ = Eigen::VectorXd::Zero(n);
  l.y_prev_ = Eigen::VectorXd::Zero(p);
  return l;
}

Eigen::VectorXd DiscreteLoop::q() const { return pc_ * state_.tail(m_); }

Eigen::VectorXd DiscreteLoop::pump_input(const Eigen::VectorXd& y) const {
  Eigen::VectorXd u = dk_ * y;
  if (nk_ > 0) u += ck_ * state_.head(nk_);
  return u;
}

Eigen::VectorXd proportional_wall(const ChannelDns& dns, const ProportionalLaw& law, const Eigen::VectorXd& tau) {
  const int n = dns.nx();
  const double dx = dns.lx() / n;
  Eigen::VectorXd vw = Eigen::VectorXd::Zero(n), g = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < n; ++i) {
    const double x = dns.x()(i);
    if (x < law.x_start || x > law.x_end) continue;
    double w = 1.0;
    if (law.taper > 0) w = ramp((x - law.x_start) / law.taper) * ramp((law.x_end - x) / law.taper);
    vw(i) = -law.k * w * tau(i);  // eq. (33), tapered
  }
  if (law.zero_mass_flux) {
    Eigen::VectorXd w = Eigen::VectorXd::Zero(n);
    for (int i = 0; i < n; ++i) {
      const double x = dns.x()(i);
      if (x < law.x_start || x > law.x_end) continue;
      w(i) = law.taper > 0 ? ramp((x - law.x_start) / law.taper) * ramp((law.x_end - x) / law.taper) : 1.0;
    }
    if (w.sum() > 0) vw -= (vw.sum() / w.sum()) * w;
  }
  for (int i = 1; i < n; ++i) g(i) = g(i - 1) - 0.5 * dx * (vw(i - 1) + vw(i));  // v = -psi_x
  close_in_fringe(dns, g);
  return g;
}

ProportionalLoop::ProportionalLoop(const ChannelDns& dns, const ProportionalLaw& law) : law_(law) {
  const int nx = dns.nx();
  for (int i = 0; i < nx; ++i)
    if (dns.x()(i) >= law.x_start && dns.x()(i) <= law.x_end) window_.push_back(i);
  require(!window_.empty(), "cfd.control.x_start/x_end: no grid point in the proportional-control range");
  const long nw = long(window_.size());
  Eigen::MatrixXd m1 = Eigen::MatrixXd::Identity(nw, nw), m2 = m1;
  for (long w = 0; w < nw; ++w) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(nx);
    e(window_[std::size_t(w)]) = 1.0;
    const Eigen::VectorXd dg = proportional_wall(dns, law, e);
    const Eigen::VectorXd r1 = dns.wall_shear_response(dg, false, {}), r2 = dns.wall_shear_response(dg, true, {});
    for (long v = 0; v < nw; ++v) m1(v, w) -= r1(window_[std::size_t(v)]), m2(v, w) -= r2(window_[std::size_t(v)]);
  }
  lu1_.compute(m1);
  lu2_.compute(m2);
}

void ProportionalLoop::apply(ChannelDns& dns, bool bdf2) const {
  const Eigen::VectorXd tau0 = dns.wall_shear();
  Eigen::VectorXd tw(long(window_.size()));
  for (std::size_t w = 0; w < window_.size(); ++w) tw(long(w)) = tau0(window_[w]);
  tw = (bdf2 ? lu2_ : lu1_).solve(tw);
  Eigen::VectorXd tfull = Eigen::VectorXd::Zero(dns.nx());
  for (std::size_t w = 0; w < window_.size(); ++w) tfull(window_[w]) = tw(long(w));
  dns.add_wall_correction(proportional_wall(dns, law_, tfull));
}

LoopGrowth proportional_loop_growth(const DnsOptions& o, const ProportionalLaw& law, double t_end, unsigned seed) {
  ChannelDns dns(o);
  const ProportionalLoop loop(dns, law);
  std::mt19937 gen(seed);
  std::normal_distribution<double> nd;
  Eigen::MatrixXd psi(dns.nx(), dns.ny());
  for (int j = 0; j < dns.ny(); ++j)
    for (int i = 0; i < dns.nx(); ++i) {
      const double y = dns.y()(j);
      psi(i, j) = 1e-12 * nd(gen) * (1 - y * y) * (1 - y * y);
    }
  dns.set_state(psi, 0.0);
  std::vector<double> t, lm;
  Eigen::Index imax = 0;
  const long steps = std::lround(t_end / o.dt);
  for (long n = 0; n < steps; ++n) {
    const bool bdf2 = dns.next_step_bdf2();
    dns.set_lower_wall(Eigen::VectorXd::Zero(dns.nx()));
    dns.step();
    loop.apply(dns, bdf2);
    const double m = dns.wall_shear().cwiseAbs().maxCoeff(&imax);
    if (!std::isfinite(m)) break;
    t.push_back(dns.time());
    lm.push_back(std::log(m));
    if (m > 1e-4) break;
  }
  LoopGrowth g;
  g.x_peak = dns.x()(imax);
  const std::size_t from = t.size() / 2;
  double st = 0, sl = 0, stt = 0, stl = 0;
  const double cnt = double(t.size() - from);
  for (std::size_t i = from; i < t.size(); ++i) st += t[i], sl += lm[i], stt += t[i] * t[i], stl += t[i] * lm[i];
  if (cnt >= 2) g.rate = (cnt * stl - st * sl) / (cnt * stt - st * st);
  if (!t.empty()) g.t_fit_begin = t[from], g.t_fit_end = t.back();
  return g;
}

}  // namespace hinflow::cfd
