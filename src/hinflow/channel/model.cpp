#include "hinflow/channel/model.hpp"

#include <cmath>

#include "hinflow/channel/schema.hpp"
#include "hinflow/io/error.hpp"
#include "hinflow/numerics/chebyshev.hpp"

namespace hinflow::channel {

std::array<double, 5> fd_weights(int d, double h) {
  switch (d) {
    case 1: return {0.0, -1.0 / (2 * h), 0.0, 1.0 / (2 * h), 0.0};
    case 2: return {0.0, 1.0 / (h * h), -2.0 / (h * h), 1.0 / (h * h), 0.0};
    case 3: {
      double h3 = h * h * h;
      return {-1.0 / (2 * h3), 1.0 / h3, 0.0, -1.0 / h3, 1.0 / (2 * h3)};
    }
    case 4: {
      double h4 = h * h * h * h;
      return {1.0 / h4, -4.0 / h4, 6.0 / h4, -4.0 / h4, 1.0 / h4};
    }
    default: throw std::invalid_argument("fd_weights: order 1..4");
  }
}

std::vector<PanelInterval> ModelParameters::panels() const {
  std::vector<PanelInterval> out;
  out.push_back({x0 - panel_length, x0, 1.0});  // eq. (20): dl/dx = 1 on [x0 - pi/2, x0]
  if (actuator == "pair")
    out.push_back({x0 + panel_gap, x0 + panel_gap + panel_length, -1.0});  // dl/dx = -1 on [x0 + pi/2, x0 + pi]
  return out;
}

void ModelParameters::validate() const {
  auto bad = [](const char* key, const std::string& what) { io::Config::invalid(key, what); };
  if (!(re > 0) || !std::isfinite(re)) bad("channel.re", "the Reynolds number must be positive, got " + std::to_string(re));
  if (chebyshev_order < 4) bad("channel.chebyshev_order", "must be at least 4, got " + std::to_string(chebyshev_order));
  if (chebyshev_order > 400) bad("channel.chebyshev_order", "at most 400 supported, got " + std::to_string(chebyshev_order));
  if (!(delta > 0) || !std::isfinite(delta)) bad("channel.delta", "the grid spacing must be positive");
  if (sample_every < 1) bad("channel.sample_every", "must be >= 1");
  if (sample_every != 5) bad("channel.sample_every", "the 5-point segments of the star method need 5 (eq. (14)); got " + std::to_string(sample_every));
  if (!(data_end > data_begin)) bad("channel.data_end", "must be greater than channel.data_begin");
  if (!(padding >= 0)) bad("channel.padding", "must be non-negative");
  if (actuator != "pair" && actuator != "single") bad("channel.actuator", "must be \"pair\" or \"single\", got \"" + actuator + "\"");
  if (!(panel_length > 0)) bad("channel.panel_length", "must be positive");
  if (!(panel_gap >= 0)) bad("channel.panel_gap", "must be non-negative");
  if (!(panel_edge_width >= 0 && panel_edge_width <= panel_length))
    bad("channel.panel_edge_width", "must lie in [0, channel.panel_length]");
  if (lifting != "cubic" && lifting != "quartic") bad("channel.lifting", "must be \"cubic\" or \"quartic\", got \"" + lifting + "\"");
  if (!(pump.Bp != 0) || !(pump.Cp != 0)) bad("channel.pump", "Bp and Cp must be nonzero");
  if (!(pump.Ap < 0)) bad("channel.pump.Ap", "the pump must be stable (Ap < 0)");
  double lo = data_begin - padding, hi = data_end + padding;
  for (const auto& p : panels())
    if (p.begin < lo + 3 * delta || p.end > hi - 3 * delta)
      bad("channel.x0", "the panels [" + std::to_string(p.begin) + ", " + std::to_string(p.end) +
                            "] lie outside the channel [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  if ((data_end - data_begin) / delta > 2e6) bad("channel.delta", "too many grid points");
}

ModelParameters read_model_parameters(io::Config& cfg) {
  io::SectionReader r(cfg, model_section());  // defaults and ranges: schema.cpp
  ModelParameters p;
  p.re = r.number("re");
  p.chebyshev_order = r.integer("chebyshev_order");
  p.delta = r.number("delta");
  p.x0 = r.number("x0");
  p.data_begin = r.number("data_begin");
  p.data_end = r.number("data_end");
  p.sample_every = r.integer("sample_every");
  p.padding = r.number("padding");
  p.actuator = r.string("actuator");
  p.panel_length = r.number("panel_length");
  p.panel_gap = r.number("panel_gap");
  p.panel_edge_width = r.number("panel_edge_width");
  p.lifting = r.string("lifting");
  p.pump.Ap = r.number("pump.Ap");
  p.pump.Bp = r.number("pump.Bp");
  p.pump.Cp = r.number("pump.Cp");
  p.quadrature_points = r.integer("quadrature_points");
  p.validate();  // cross-key checks (panels inside the channel, data_end > data_begin, ...)
  return p;
}

double Lifting::f(double y, int d) const {
  // cubic: f = (1 - y)^2 (2 + y) / 4 = (2 - 3y + y^3) / 4
  double c;
  switch (d) {
    case 0: c = (2 - 3 * y + y * y * y) / 4; break;
    case 1: c = (-3 + 3 * y * y) / 4; break;
    case 2: c = 6 * y / 4; break;
    case 3: c = 1.5; break;
    default: c = 0.0;
  }
  if (kind == "quartic") {  // + (1 - y^2)^2 / 2 = (1 - 2y^2 + y^4) / 2
    switch (d) {
      case 0: c += (1 - 2 * y * y + y * y * y * y) / 2; break;
      case 1: c += (-4 * y + 4 * y * y * y) / 2; break;
      case 2: c += (-4 + 12 * y * y) / 2; break;
      case 3: c += 12 * y; break;
      case 4: c += 12; break;
      default: break;
    }
  }
  return c;
}

namespace {

// Legendre polynomials L_0..L_n and their first two derivatives at y: out(d, k).
Eigen::MatrixXd legendre_all(int n, double y) {
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(3, n + 1);
  L(0, 0) = 1.0;
  if (n >= 1) {
    L(0, 1) = y;
    L(1, 1) = 1.0;
  }
  for (int k = 1; k < n; ++k) {
    L(0, k + 1) = ((2 * k + 1) * y * L(0, k) - k * L(0, k - 1)) / (k + 1);
    L(1, k + 1) = L(1, k - 1) + (2 * k + 1) * L(0, k);  // L'_{k+1} = L'_{k-1} + (2k+1) L_k
    L(2, k + 1) = L(2, k - 1) + (2 * k + 1) * L(1, k);
  }
  return L;
}

// The Galerkin space: polynomials of degree <= M + 4 with phi = phi' = 0 at y = ±1, which is
// the span of the paper's Chebyshev expansion (8) after eliminating four coefficients by (9)
// (equivalently of (1 - y^2)^2 T_m, m = 0..M). The Galerkin model does not depend on the basis
// of that space (in exact arithmetic); we use Shen's Legendre basis
//   phi_m = L_m - 2(2m+5)/(2m+7) L_{m+2} + (2m+3)/(2m+7) L_{m+4},
// in which (phi'', phi'') is diagonal and the mass matrix banded, because the monomial-like
// basis (1 - y^2)^2 T_m loses about six digits at M = 40 (measured: the star and direct
// solvers then disagree at 1e-7). phi_m has the parity of m. Values and two derivatives: out(d, m).
Eigen::MatrixXd basis(int M, double y) {
  Eigen::MatrixXd L = legendre_all(M + 4, y);
  Eigen::MatrixXd out(3, M + 1);
  for (int m = 0; m <= M; ++m) {
    double a = -2.0 * (2 * m + 5) / (2 * m + 7), b = (2.0 * m + 3) / (2 * m + 7);
    out.col(m) = L.col(m) + a * L.col(m + 2) + b * L.col(m + 4);
  }
  return out;
}

int round_up(int v, int m) { return (v + m - 1) / m * m; }

}  // namespace

ChannelModel::ChannelModel(const ModelParameters& p) : p_(p) {
  p_.validate();
  lifting_.kind = p_.lifting;
  const int M = p_.chebyshev_order;
  const int Q = p_.quadrature_points > 0 ? p_.quadrature_points : M + 10;
  auto quad = numerics::gauss_legendre(Q);

  // ---- Galerkin matrices, split by parity -------------------------------------------
  for (int par = 0; par < 2; ++par) {
    Parity& P = par_[static_cast<std::size_t>(par)];
    P.parity = par;
    for (int m = par; m <= M; m += 2) P.modes.push_back(m);
    const int K = P.size();
    P.G = P.S = P.H = P.P0 = P.P2 = Eigen::MatrixXd::Zero(K, K);
    P.Gf = P.Sf = P.Hf = P.P0f = P.P2f = Eigen::VectorXd::Zero(K);
    P.c = Eigen::VectorXd::Zero(K);
    for (int q = 0; q < Q; ++q) {
      double y = quad.nodes(q), w = quad.weights(q), U = 1 - y * y;
      Eigen::MatrixXd b = basis(M, y);
      Eigen::MatrixXd bp(3, K);
      for (int i = 0; i < K; ++i) bp.col(i) = b.col(P.modes[static_cast<std::size_t>(i)]);
      double f0 = lifting_.f(y, 0), f1 = lifting_.f(y, 1), f2 = lifting_.f(y, 2);
      P.G += w * bp.row(0).transpose() * bp.row(0);
      P.S += w * bp.row(1).transpose() * bp.row(1);
      P.H += w * bp.row(2).transpose() * bp.row(2);
      P.P0 += w * U * bp.row(0).transpose() * bp.row(0);
      P.P2 += w * U * bp.row(0).transpose() * bp.row(2);
      P.Gf += w * f0 * bp.row(0).transpose();
      P.Sf += w * f1 * bp.row(1).transpose();
      P.Hf += w * f2 * bp.row(2).transpose();
      P.P0f += w * U * f0 * bp.row(0).transpose();
      P.P2f += w * U * f2 * bp.row(0).transpose();
    }
    Eigen::MatrixXd bw = basis(M, -1.0);
    for (int i = 0; i < K; ++i) P.c(i) = bw(2, P.modes[static_cast<std::size_t>(i)]);  // phi_m''(-1): wall shear, eq. (7)
  }

  // ---- grid: points multiple of 5, output points at segment starts --------------------
  const double d = p_.delta;
  const int se = p_.sample_every;
  const int pad_seg = static_cast<int>(std::ceil(p_.padding / (se * d) - 1e-9));
  const int data_seg = static_cast<int>(std::floor((p_.data_end - p_.data_begin) / (se * d) + 1e-9)) + 1;
  grid_.delta = d;
  grid_.sample_every = se;
  grid_.first_sample = pad_seg * se;
  grid_.samples = data_seg;
  grid_.points = round_up((2 * pad_seg + data_seg) * se, se);
  grid_.x_begin = p_.data_begin - grid_.first_sample * d;

  panels_ = p_.panels();
  // r_n involves l at n-2..n+2. For a pair it is nonzero where any of those is nonzero; for a
  // single panel l stays constant downstream, and r_n is constant once l_{n-2..n+2} all are.
  const double l_far = actuator_far_value();
  int first = grid_.points, last = -1;
  for (int n = 2; n < grid_.points - 2; ++n) {
    bool active = false;
    for (int k = -2; k <= 2 && !active; ++k) {
      double lv = l(n + k);
      if (std::abs(lv) > 0.0 && std::abs(lv - l_far) > 0.0) active = true;
      if (p_.actuator == "pair" && std::abs(lv) > 0.0) active = true;
    }
    if (active) {
      first = std::min(first, n);
      last = std::max(last, n);
    }
  }
  if (last < 0) throw InputError("channel: the panels do not cover any grid point (channel.panel_length too small?)");
  window_ = {first, last};
  if (window_.first < 2 || window_.second > grid_.points - 3)
    throw InputError("channel.x0: the panels lie outside the channel");
}

std::vector<double> ChannelModel::sample_points() const {
  std::vector<double> x(static_cast<std::size_t>(grid_.samples));
  for (int p = 0; p < grid_.samples; ++p) x[static_cast<std::size_t>(p)] = grid_.x(grid_.sample_index(p)) - p_.x0;
  return x;
}

double ChannelModel::actuator_far_value() const {
  if (p_.actuator == "pair") return 0.0;  // zero net mass flux, exactly
  double v = 0.0;
  for (const auto& p : panels_) v += p.slope * (p.end - p.begin);
  return v;
}

double panel_ramp_integral(double x, double edge, double width) {
  if (width == 0) return std::max(x - edge, 0.0);
  const double t = (x - edge) / width + 0.5;
  if (t <= 0) return 0.0;
  if (t >= 1) return x - edge;
  return width * (0.5 * t * t + (std::cos(2 * M_PI * t) - 1) / (4 * M_PI * M_PI));
}

double ChannelModel::l(int n) const {
  const double xv = grid_.x(n), e = p_.panel_edge_width;
  bool past_all = true;
  double v = 0.0;
  for (const auto& p : panels_) {
    if (e > 0) {
      if (xv < p.end + 0.5 * e) past_all = false;
      v += p.slope * (panel_ramp_integral(xv, p.begin, e) - panel_ramp_integral(xv, p.end, e));
      continue;
    }
    if (xv < p.end) past_all = false;
    if (xv <= p.begin) continue;
    v += p.slope * (std::min(xv, p.end) - p.begin);
  }
  // Downstream of every panel l(x) is its far value exactly (no rounding residue), so that
  // the forcing of a pair is compactly supported.
  return past_all ? actuator_far_value() : v;
}

std::array<Eigen::MatrixXcd, 5> ChannelModel::stencil(int parity, cd s) const {
  const Parity& P = par_[static_cast<std::size_t>(parity)];
  const double d = p_.delta, re = p_.re;
  auto d1 = fd_weights(1, d), d2 = fd_weights(2, d), d3 = fd_weights(3, d), d4 = fd_weights(4, d);
  std::array<Eigen::MatrixXcd, 5> A;
  for (int k = 0; k < 5; ++k) {
    Eigen::MatrixXd real = P.P2 * d1[k] + P.P0 * d3[k] + 2.0 * P.G * d1[k] - (P.G * d4[k] - 2.0 * P.S * d2[k]) / re;
    Eigen::MatrixXd time = P.G * d2[k];
    if (k == 2) {
      real -= P.H / re;
      time -= P.S;
    }
    A[static_cast<std::size_t>(k)] = real.cast<cd>() + s * time.cast<cd>();
  }
  return A;
}

Eigen::VectorXcd ChannelModel::forcing(int parity, int n, cd s) const {
  const Parity& P = par_[static_cast<std::size_t>(parity)];
  const double d = p_.delta, re = p_.re;
  auto w1 = fd_weights(1, d), w2 = fd_weights(2, d), w3 = fd_weights(3, d), w4 = fd_weights(4, d);
  double l0 = l(n), l1 = 0, l2 = 0, l3 = 0, l4 = 0;
  for (int k = 0; k < 5; ++k) {
    double lv = l(n + k - 2);
    l1 += w1[k] * lv;
    l2 += w2[k] * lv;
    l3 += w3[k] * lv;
    l4 += w4[k] * lv;
  }
  // The operator of model.hpp applied to q l f, moved to the right-hand side.
  Eigen::VectorXd real = P.P2f * l1 + P.P0f * l3 + 2.0 * P.Gf * l1 - (P.Gf * l4 - 2.0 * P.Sf * l2 + P.Hf * l0) / re;
  Eigen::VectorXd time = P.Gf * l2 - P.Sf * l0;
  return -(real.cast<cd>() + s * time.cast<cd>());
}

}  // namespace hinflow::channel
