// Orr–Sommerfeld solver for plane Poiseuille flow (see orr_sommerfeld.hpp).
//
// Formulation (why it is well conditioned)
// ----------------------------------------
// * Discretisation. phi = (1 - y^2) g, g the polynomial of degree N through the
//   values g_j = phi_j / (1 - y_j^2) at the interior Chebyshev–Lobatto points and
//   g(+-1) = 0. Then phi (degree N+2) satisfies phi = phi' = 0 at y = +-1 exactly,
//   and its derivatives follow from Leibniz' rule, e.g.
//     phi''''  = (1-y^2) g'''' - 8 y g''' - 12 g'',
//   collocated at the N-1 interior points (Trefethen 2000, ch. 14, used consistently
//   for every derivative). No boundary rows, hence no spurious (infinite) modes.
// * Temporal problem (alpha given, omega eigenvalue). Multiplying eq. (32) by i alpha:
//     omega B v = A v,   B = D2 - alpha^2,
//     A = (i/Re)(D4 - 2 alpha^2 D2 + alpha^4) + alpha (U B - U''),
//   a generalised eigenproblem. B is invertible (all eigenvalues
//   finite). alpha may be complex, which the spatial polish below relies on.
//   We solve the equivalent standard problem B^{-1} A v = omega v with ZGEEV: its
//   balancing gives eigenvalues accurate to ~1e-12, whereas ZGGEV on (A, B), which
//   only permutes, loses up to ~4e-9 at N = 140 (the clamped D4 has entries ~N^8).
// * Spatial problem (omega given, alpha eigenvalue). Eq. (32) is quartic in alpha and
//   its direct companion form is badly conditioned at Re = 1e4. Instead, with
//   chi = (D^2 - alpha^2) phi,
//     D2 phi - chi - alpha^2 phi = 0,
//     (1/Re) D^2 chi + i omega chi + alpha (i U'' phi - i U chi) - alpha^2 chi / Re = 0,
//   which is QUADRATIC in alpha with an invertible leading coefficient
//   diag(-I, -I/Re); chi is collocated on all Lobatto points, its wall values being
//   chi(+-1) = phi''(+-1) from the clamped representation. The companion form of
//   size 4(N-1) is a standard eigenproblem (ZGEEV), solved on the even and odd
//   subspaces separately (U even, symmetric nodes).
// * Newton. Spatial eigenvalues are computed by a bordered Newton iteration on the
//   temporal pencil: unknowns (v, alpha) with
//     (A(alpha) - omega B(alpha)) v = 0,   l^H v = 1,
//   quadratic convergence down to the rounding floor (~1e-13). The result is
//   therefore the exact inverse of the temporal solver (round trip to rounding),
//   and its accuracy is that of the temporal discretisation. d omega/d alpha comes
//   from the same bordered Jacobian (implicit differentiation).
// * TS criterion (spatial_mode). The TS mode is the spatial branch continued from
//   the temporal TS mode at alpha = 1 along the straight path omega_T(1) -> omega
//   (predictor alpha += d omega / (d omega/d alpha), Newton corrector, step halved
//   when the corrector lands farther than 20 % of the step from the predictor). The
//   path stays next to the real axis, away from the branch points of the
//   dispersion relation (plane Poiseuille flow is convectively unstable: its pinch
//   points lie in Im omega < 0), and along it d alpha/d omega = 1/c_g with c_g > 0,
//   i.e. the downstream (Briggs–Bers) branch. The simpler criterion "smallest Im
//   alpha among Re alpha > 0, 0 < c_r < 1" picks the TS mode only inside the
//   unstable band: at Re = 1e4, omega = 0.30 a centre mode (alpha = 0.3194 +
//   0.0205i, c_r = 0.94) is less damped than TS. Both facts are tested.
#include "hinflow/stability/orr_sommerfeld.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "hinflow/io/error.hpp"
#include "hinflow/numerics/chebyshev.hpp"
#include "hinflow/numerics/eig.hpp"

namespace hinflow::stability {
namespace {

constexpr cdouble I1(0.0, 1.0);

bool finite(cdouble z) { return std::isfinite(z.real()) && std::isfinite(z.imag()); }

void require_finite(cdouble z, const char* name) {
  if (!finite(z)) throw InputError(std::string(name) + ": must be finite");
}

cdouble cheb_eval(const Eigen::VectorXcd& c, double y, int deriv) {
  const int M = static_cast<int>(c.size()) - 1;
  Eigen::MatrixXd t = numerics::chebyshev_T_all(M, y, deriv);
  cdouble s = 0.0;
  for (int k = 0; k <= M; ++k) s += t(deriv, k) * c(k);
  return s;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
cdouble OsMode::phi(double y, int deriv) const {
  if (!(deriv >= 0 && deriv <= 4)) throw InputError("deriv: must be 0..4, got " + std::to_string(deriv));
  if (!(y >= -1.0 - 1e-12 && y <= 1.0 + 1e-12)) throw InputError("y: must lie in [-1, 1]");
  if (cheb.size() == 0) throw InputError("OsMode: no eigenfunction stored");
  return cheb_eval(cheb, std::clamp(y, -1.0, 1.0), deriv);
}

double OsMode::growth_per_2pi() const { return std::exp(-alpha.imag() * 2.0 * M_PI); }

// ---------------------------------------------------------------------------------------------
OrrSommerfeld::OrrSommerfeld(double re, OrrSommerfeldOptions opt) : re_(re), n_(opt.n) {
  if (!std::isfinite(re) || re <= 0.0) throw InputError("re: the Reynolds number must be positive and finite");
  if (opt.n < 20 || opt.n > 1000) throw InputError("n: Chebyshev order must be in [20, 1000], got " + std::to_string(opt.n));
  const int N = n_, m = N - 1;
  const Eigen::VectorXd x = numerics::chebyshev_lobatto(N);  // x_0 = 1, x_N = -1
  const Eigen::MatrixXd D = numerics::chebyshev_diff(N);
  const Eigen::MatrixXd D2 = D * D, D3 = D2 * D, D4 = D2 * D2;
  // S: interior phi values -> g at all nodes (zero at the walls).
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(N + 1, m);
  for (int k = 0; k < m; ++k) S(k + 1, k) = 1.0 / (1.0 - x(k + 1) * x(k + 1));
  const Eigen::MatrixXd G0 = S, G1 = D * S, G2 = D2 * S, G3 = D3 * S, G4 = D4 * S;
  Eigen::MatrixXd P2(N + 1, m), P4(N + 1, m);
  for (int j = 0; j <= N; ++j) {
    const double w = 1.0 - x(j) * x(j), w1 = -2.0 * x(j), w2 = -2.0;
    P2.row(j) = w * G2.row(j) + 2.0 * w1 * G1.row(j) + w2 * G0.row(j);
    P4.row(j) = w * G4.row(j) + 4.0 * w1 * G3.row(j) + 6.0 * w2 * G2.row(j);
  }
  d2_ = P2.middleRows(1, m);
  d4_ = P4.middleRows(1, m);
  d2wall_.resize(2, m);
  d2wall_.row(0) = P2.row(0);
  d2wall_.row(1) = P2.row(N);
  d2full_ = D2;
  y_ = x.segment(1, m);
  u_ = (1.0 - y_.array().square()).matrix();
  upp_ = Eigen::VectorXd::Constant(m, -2.0);
  // Chebyshev coefficients: g (Lobatto values) -> a_k, then multiply by (1 - y^2) = (T0 - T2)/2.
  Eigen::MatrixXd C(N + 1, N + 1);
  for (int k = 0; k <= N; ++k)
    for (int j = 0; j <= N; ++j) {
      const double ck = (k == 0 || k == N) ? 2.0 : 1.0, cj = (j == 0 || j == N) ? 2.0 : 1.0;
      C(k, j) = 2.0 / (N * ck * cj) * std::cos(M_PI * j * k / N);
    }
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(N + 3, N + 1);
  for (int k = 0; k <= N; ++k) {
    P(k, k) += 0.5;
    P(k + 2, k) -= 0.25;
    P(std::abs(k - 2), k) -= 0.25;
  }
  to_cheb_ = P * C * S;
}

OrrSommerfeld::Pencil OrrSommerfeld::pencil(cdouble a) const {
  const int m = n_ - 1;
  const Eigen::MatrixXcd Id = Eigen::MatrixXcd::Identity(m, m);
  Pencil p;
  p.B = d2_.cast<cdouble>() - a * a * Id;
  p.A = (I1 / re_) * (d4_.cast<cdouble>() - 2.0 * a * a * d2_.cast<cdouble>() + a * a * a * a * Id) +
        a * (u_.cast<cdouble>().asDiagonal() * p.B);
  p.A.diagonal() -= a * upp_.cast<cdouble>();
  return p;
}

OrrSommerfeld::Pencil OrrSommerfeld::pencil_derivative(cdouble a) const {
  const int m = n_ - 1;
  const Eigen::MatrixXcd Id = Eigen::MatrixXcd::Identity(m, m);
  const Eigen::MatrixXcd B = d2_.cast<cdouble>() - a * a * Id;
  Pencil p;
  p.B = -2.0 * a * Id;
  p.A = (I1 / re_) * (-4.0 * a * d2_.cast<cdouble>() + 4.0 * a * a * a * Id) +
        u_.cast<cdouble>().asDiagonal() * (B + a * p.B);
  p.A.diagonal() -= upp_.cast<cdouble>();
  return p;
}

std::vector<cdouble> OrrSommerfeld::temporal_spectrum(cdouble alpha) const {
  require_finite(alpha, "alpha");
  Pencil p = pencil(alpha);
  auto e = numerics::eig(Eigen::MatrixXcd(p.B.partialPivLu().solve(p.A)), false);
  std::vector<cdouble> out;
  for (int i = 0; i < e.values.size(); ++i)
    if (finite(e.values(i))) out.push_back(e.values(i));
  std::sort(out.begin(), out.end(), [](cdouble a, cdouble b) { return a.imag() > b.imag(); });
  return out;
}

OrrSommerfeld::Local OrrSommerfeld::temporal_ts(cdouble alpha, double max_cr) const {
  Pencil p = pencil(alpha);
  auto e = numerics::eig(Eigen::MatrixXcd(p.B.partialPivLu().solve(p.A)), true);
  int best = -1;
  for (int i = 0; i < e.values.size(); ++i) {
    const cdouble w = e.values(i);
    if (finite(w) && (w / alpha).real() < max_cr && (best < 0 || w.imag() > e.values(best).imag())) best = i;
  }
  if (best < 0) throw std::runtime_error("Orr-Sommerfeld: no finite temporal eigenvalue");
  return local_temporal(alpha, e.values(best), e.right.col(best));
}

// The temporal TS mode at alpha = 1, anchor of every continuation: the least stable mode of
// the wall (A) family, i.e. with phase speed c_r < 0.6. The centre (P) family has c_r > 2/3
// and is the least stable family at alpha = 1 for Re >~ 5e4; the S family (c_r ~ 2/3) is
// much more damped. Checked for Re = 300 .. 1e5 (tests: TsAnchorOverReynoldsRange).
OrrSommerfeld::Local OrrSommerfeld::ts_anchor() const { return temporal_ts(1.0, 0.6); }

OsMode OrrSommerfeld::temporal_mode(cdouble alpha) const {
  require_finite(alpha, "alpha");
  Local t = temporal_ts(alpha);
  return make_mode(alpha, t.omega, t.v);
}

// Bordered Newton at fixed alpha for (v, omega); then d omega/d alpha from the same Jacobian.
OrrSommerfeld::Local OrrSommerfeld::local_temporal(cdouble alpha, cdouble omega, Eigen::VectorXcd v) const {
  const int m = n_ - 1;
  Pencil p = pencil(alpha);
  const Eigen::VectorXcd l = v / v.squaredNorm();  // l^H v = 1
  Eigen::MatrixXcd J(m + 1, m + 1);
  Eigen::VectorXcd rhs(m + 1);
  Eigen::PartialPivLU<Eigen::MatrixXcd> lu;
  double last = std::numeric_limits<double>::infinity();
  for (int it = 0; it < 30; ++it) {
    J.topLeftCorner(m, m) = p.A - omega * p.B;
    J.topRightCorner(m, 1) = -p.B * v;
    J.bottomLeftCorner(1, m) = l.adjoint();
    J(m, m) = 0.0;
    rhs.head(m) = -(p.A * v - omega * (p.B * v));
    rhs(m) = 1.0 - l.dot(v);
    lu.compute(J);
    Eigen::VectorXcd d = lu.solve(rhs);
    v += d.head(m);
    omega += d(m);
    const double step = std::abs(d(m)), tol = 1e-13 * std::max(1.0, std::abs(omega));
    if (step <= tol || (step <= 1e3 * tol && step > 0.5 * last)) break;
    last = step;
  }
  J.topLeftCorner(m, m) = p.A - omega * p.B;
  J.topRightCorner(m, 1) = -p.B * v;
  lu.compute(J);
  Pencil dp = pencil_derivative(alpha);
  rhs.head(m) = -(dp.A * v - omega * (dp.B * v));
  rhs(m) = 0.0;
  Eigen::VectorXcd s = lu.solve(rhs);
  return Local{alpha, omega, s(m), v};
}

// Bordered Newton at fixed omega for (v, alpha): omega_temporal(alpha) = omega_target.
OrrSommerfeld::Local OrrSommerfeld::solve_spatial(cdouble omega, cdouble alpha, Eigen::VectorXcd v) const {
  const int m = n_ - 1;
  if (v.size() != m) {  // inverse iteration for a starting vector
    Pencil p = pencil(alpha);
    Eigen::PartialPivLU<Eigen::MatrixXcd> lu(p.A - omega * p.B);
    v = Eigen::VectorXcd::Ones(m);
    for (int k = 0; k < 3; ++k) {
      v = lu.solve(p.B * v);
      v /= v.norm();
    }
  }
  const Eigen::VectorXcd l = v / v.squaredNorm();
  Eigen::MatrixXcd J(m + 1, m + 1);
  Eigen::VectorXcd rhs(m + 1);
  Eigen::PartialPivLU<Eigen::MatrixXcd> lu;
  bool converged = false;
  double last = std::numeric_limits<double>::infinity();
  for (int it = 0; it < 40; ++it) {
    Pencil p = pencil(alpha), dp = pencil_derivative(alpha);
    J.topLeftCorner(m, m) = p.A - omega * p.B;
    J.topRightCorner(m, 1) = dp.A * v - omega * (dp.B * v);
    J.bottomLeftCorner(1, m) = l.adjoint();
    J(m, m) = 0.0;
    rhs.head(m) = -(p.A * v - omega * (p.B * v));
    rhs(m) = 1.0 - l.dot(v);
    lu.compute(J);
    Eigen::VectorXcd d = lu.solve(rhs);
    v += d.head(m);
    alpha += d(m);
    if (!finite(alpha)) break;
    // Rounding floor of the collocation matrices is ~1e-13; stop there (or on stagnation).
    const double step = std::abs(d(m)), tol = 1e-12 * std::max(1.0, std::abs(alpha));
    if (step <= tol || (step <= 1e3 * tol && step > 0.5 * last)) {
      converged = true;
      break;
    }
    last = step;
  }
  if (!converged) throw std::runtime_error("Orr-Sommerfeld: spatial Newton iteration did not converge");
  return local_temporal(alpha, omega, v);
}

std::vector<cdouble> OrrSommerfeld::spatial_spectrum(cdouble omega) const {
  require_finite(omega, "omega");
  const int m = n_ - 1, q = 2 * m;
  // Companion form of (K0 + alpha K1 + alpha^2 K2) x = 0, x = [phi; chi] (see top of file),
  // z = [x; alpha x]:  alpha z = [[0, I], [-K2^{-1} K0, -K2^{-1} K1]] z,  -K2^{-1} = diag(I, Re I).
  Eigen::MatrixXcd L = Eigen::MatrixXcd::Zero(2 * q, 2 * q);
  L.block(0, q, q, q).setIdentity();
  const int N = n_;
  Eigen::MatrixXd D2ib(m, 2);
  D2ib.col(0) = d2full_.block(1, 0, m, 1);
  D2ib.col(1) = d2full_.block(1, N, m, 1);
  // row block phi: d2 phi - chi
  L.block(q, 0, m, m) = d2_.cast<cdouble>();
  L.block(q, m, m, m) = -Eigen::MatrixXcd::Identity(m, m);
  // row block chi (times Re): D2 chi (wall values from phi) + i omega Re chi
  L.block(q + m, 0, m, m) = (D2ib * d2wall_).cast<cdouble>();
  L.block(q + m, m, m, m) = d2full_.block(1, 1, m, m).cast<cdouble>();
  L.block(q + m, m, m, m).diagonal().array() += I1 * omega * re_;
  // alpha terms: i Re U'' phi - i Re U chi
  L.block(q + m, q, m, m).diagonal() = (I1 * re_) * upp_.cast<cdouble>();
  L.block(q + m, q + m, m, m).diagonal() = (-I1 * re_) * u_.cast<cdouble>();
  // Even/odd split: U is even and the nodes are symmetric, so L commutes with the reflection
  // y -> -y applied to each of its four blocks. Restricted to the even (phi(-y) = phi(y)) and
  // odd subspaces it gives two problems of half the size, a quarter of the cost of one ZGEEV
  // of order 4m, with the same eigenvalues.
  std::vector<cdouble> out;
  for (int sign : {+1, -1}) {
    const int h = sign > 0 ? (m + 1) / 2 : m / 2;
    Eigen::MatrixXcd E = Eigen::MatrixXcd::Zero(4 * m, 4 * h);  // half -> full, per block
    for (int blk = 0; blk < 4; ++blk)
      for (int k = 0; k < h; ++k) {
        E(blk * m + k, blk * h + k) = 1.0;
        if (m - 1 - k != k) E(blk * m + m - 1 - k, blk * h + k) = double(sign);
      }
    const Eigen::MatrixXcd LE = L * E;
    Eigen::MatrixXcd Lr(4 * h, 4 * h);  // rows k < h of each block
    for (int blk = 0; blk < 4; ++blk) Lr.middleRows(blk * h, h) = LE.middleRows(blk * m, h);
    auto e = numerics::eig(Lr, false);
    for (int i = 0; i < e.values.size(); ++i)
      if (finite(e.values(i))) out.push_back(e.values(i));
  }
  std::sort(out.begin(), out.end(), [](cdouble a, cdouble b) { return a.imag() < b.imag(); });
  return out;
}

// Follows the temporal eigenpair from `from` to alpha_target along a straight path in the
// alpha plane (predictor d omega/d alpha, corrector = bordered Newton); the step is halved
// whenever the corrector lands far from the predictor (a jump to another branch).
OrrSommerfeld::Local OrrSommerfeld::follow_alpha(Local from, cdouble alpha_target) const {
  const double hmax = 0.05;
  double h = hmax;
  while (std::abs(alpha_target - from.alpha) > 0.0) {
    cdouble d = alpha_target - from.alpha;
    const bool last = std::abs(d) <= h;
    if (!last) d *= h / std::abs(d);
    const cdouble a = last ? alpha_target : from.alpha + d;
    const cdouble pred = from.omega + from.domega_dalpha * d;
    Local next = local_temporal(a, pred, from.v);
    if (finite(next.omega) && std::abs(next.omega - pred) <= 0.2 * std::abs(from.domega_dalpha * d) + 1e-10) {
      from = next;
      h = std::min(hmax, 1.5 * h);
    } else if ((h *= 0.5) < 1e-7) {
      throw std::runtime_error("Orr-Sommerfeld: lost the temporal TS branch during continuation in alpha");
    }
  }
  return from;
}

// Follows the spatial branch from `from` (an eigenpair with omega_temporal(from.alpha) =
// from.omega) to the frequency omega_target along a straight path in the omega plane.
OrrSommerfeld::Local OrrSommerfeld::follow_omega(Local from, cdouble omega_target) const {
  const double hmax = 0.01;
  double h = hmax;
  while (std::abs(omega_target - from.omega) > 0.0) {
    cdouble d = omega_target - from.omega;
    const bool last = std::abs(d) <= h;
    if (!last) d *= h / std::abs(d);
    const cdouble w = last ? omega_target : from.omega + d;
    const cdouble step = d / from.domega_dalpha, pred = from.alpha + step;
    bool ok = false;
    Local next;
    try {
      next = solve_spatial(w, pred, from.v);
      ok = finite(next.alpha) && std::abs(next.alpha - pred) <= 0.2 * std::abs(step) + 1e-10;
    } catch (const std::runtime_error&) {
      ok = false;
    }
    if (ok) {
      next.omega = w;
      from = next;
      h = std::min(hmax, 1.5 * h);
    } else if ((h *= 0.5) < 1e-7) {
      throw std::runtime_error("Orr-Sommerfeld: lost the spatial TS branch during continuation in omega");
    }
  }
  return from;
}

OsMode OrrSommerfeld::spatial_mode(cdouble omega) const {
  require_finite(omega, "omega");
  if (!(omega.real() > 0.0)) throw InputError("omega: the frequency must have a positive real part");
  // TS criterion: the spatial branch continued from the temporal TS mode at alpha = 1 (ts_anchor).
  const Local s = follow_omega(ts_anchor(), omega);
  return make_mode(s.alpha, omega, s.v);
}

OsMode OrrSommerfeld::spatial_mode_for_alpha_r(double alpha_r) const {
  if (!std::isfinite(alpha_r) || alpha_r <= 0.0) throw InputError("alpha_r: must be positive and finite");
  const Local anchor = ts_anchor();
  // Gaster's estimate from the temporal TS mode at real alpha_r: alpha = alpha_r + i s,
  // omega(alpha) ~ omega_T + c_g i s real  =>  s = -Im omega_T / Re c_g.
  const Local t = follow_alpha(anchor, alpha_r);
  const double s = -t.omega.imag() / t.domega_dalpha.real();
  double w = t.omega.real() - t.domega_dalpha.imag() * s;
  // Newton on real omega along the spatial TS branch (the same branch as spatial_mode):
  // Re alpha_TS(omega) = alpha_r, d alpha/d omega = 1 / (d omega/d alpha).
  Local b = follow_omega(anchor, w);
  bool converged = false;
  for (int it = 0; it < 40; ++it) {
    const double dw = -(b.alpha.real() - alpha_r) / (1.0 / b.domega_dalpha).real();
    if (!std::isfinite(dw) || w + dw <= 0.0) break;
    w += dw;
    b = follow_omega(b, w);
    if (std::abs(dw) <= 1e-13 * w) {
      converged = true;
      break;
    }
  }
  if (!converged) throw std::runtime_error("Orr-Sommerfeld: no real frequency gives Re alpha_TS = alpha_r");
  return make_mode(b.alpha, w, b.v);
}

std::vector<double> OrrSommerfeld::neutral_frequencies(double omega_min, double omega_max) const {
  if (!std::isfinite(omega_min) || !std::isfinite(omega_max) || !(omega_min > 0.0) || !(omega_max > omega_min))
    throw InputError("omega_min, omega_max: need 0 < omega_min < omega_max");
  // TS branch continued from the temporal TS mode at alpha = 1 onto a grid of step <= 0.01.
  const Local t = ts_anchor();
  const int ng = std::max(2, static_cast<int>(std::ceil((omega_max - omega_min) / 0.01)) + 1);
  std::vector<double> grid(ng);
  for (int k = 0; k < ng; ++k) grid[k] = omega_min + (omega_max - omega_min) * k / (ng - 1);
  const double w0 = std::clamp(t.omega.real(), omega_min, omega_max);
  int k0 = 0;
  while (k0 + 1 < ng && grid[k0 + 1] <= w0) ++k0;
  std::vector<Local> branch(ng);
  branch[k0] = follow_omega(t, grid[k0]);
  for (int k = k0 + 1; k < ng; ++k) branch[k] = follow_omega(branch[k - 1], grid[k]);
  for (int k = k0 - 1; k >= 0; --k) branch[k] = follow_omega(branch[k + 1], grid[k]);

  // Along real omega: f = Im alpha_TS(omega), f' = Im(d alpha/d omega) = Im(1/(d omega/d alpha)).
  auto f = [](const Local& b) { return b.alpha.imag(); };
  auto fp = [](const Local& b) { return (1.0 / b.domega_dalpha).imag(); };
  // Safeguarded Newton (bisection fallback) for a zero of `val` on [wa, wb], sign change given.
  auto zero = [&](double wa, Local ba, double wb, Local bb, auto val, auto der) {
    double fa = val(ba);
    for (int it = 0; it < 100 && wb - wa > 1e-14 * wb; ++it) {
      Local& near = (std::abs(fa) < std::abs(val(bb))) ? ba : bb;
      const double wn = near.omega.real();
      double w = wn - val(near) / der(near);
      if (!(w > wa && w < wb) || !std::isfinite(w)) w = 0.5 * (wa + wb);
      if (std::abs(w - wn) < 1e-14 * wn) return std::make_pair(w, near);
      const Local bw = follow_omega(near, w);
      if ((val(bw) > 0.0) == (fa > 0.0)) {
        wa = w, ba = bw, fa = val(bw);
      } else {
        wb = w, bb = bw;
      }
    }
    return std::make_pair(0.5 * (wa + wb), ba);
  };
  std::vector<double> out;
  for (int k = 0; k + 1 < ng; ++k) {
    const Local &b0 = branch[k], &b1 = branch[k + 1];
    if ((f(b0) > 0.0) != (f(b1) > 0.0)) {
      out.push_back(zero(grid[k], b0, grid[k + 1], b1, f, fp).first);
    } else if ((fp(b0) > 0.0) != (fp(b1) > 0.0)) {
      // An extremum of Im alpha inside the cell: a narrow band (e.g. just above the critical
      // Reynolds number) may cross zero twice between two grid points. Locate the extremum by
      // regula falsi on f' and look at its sign.
      double wa = grid[k], wb = grid[k + 1];
      Local ba = b0, bb = b1;
      for (int it = 0; it < 60 && wb - wa > 1e-12; ++it) {
        const double ga = fp(ba), gb = fp(bb);
        double w = wa - ga * (wb - wa) / (gb - ga);
        if (!(w > wa && w < wb)) w = 0.5 * (wa + wb);
        const Local bw = follow_omega(ba, w);
        if ((fp(bw) > 0.0) == (ga > 0.0)) {
          wa = w, ba = bw;
        } else {
          wb = w, bb = bw;
        }
      }
      if ((f(ba) > 0.0) != (f(b0) > 0.0)) {
        out.push_back(zero(grid[k], b0, wa, ba, f, fp).first);
        out.push_back(zero(wa, ba, grid[k + 1], b1, f, fp).first);
      }
    }
  }
  return out;
}

OsMode OrrSommerfeld::make_mode(cdouble alpha, cdouble omega, const Eigen::VectorXcd& v) const {
  OsMode mode;
  mode.alpha = alpha;
  mode.omega = omega;
  mode.cheb = to_cheb_.cast<cdouble>() * v;
  // phase: wall shear phi''(-1) real and positive
  const cdouble w = cheb_eval(mode.cheb, -1.0, 2);
  if (std::abs(w) > 0.0) mode.cheb *= std::conj(w) / std::abs(w);
  // magnitude: max |phi'| = 1 (dense Chebyshev grid, then Newton on d|phi'|^2/dy = 0)
  const int P = 4 * n_;
  double ybest = 0.0, best = -1.0;
  for (int p = 0; p <= P; ++p) {
    const double y = std::cos(M_PI * p / P);
    const double a = std::abs(cheb_eval(mode.cheb, y, 1));
    if (a > best) best = a, ybest = y;
  }
  const double h = M_PI / P;
  const double lo = std::cos(std::min(M_PI, std::acos(ybest) + h)), hi = std::cos(std::max(0.0, std::acos(ybest) - h));
  double y = ybest;
  for (int it = 0; it < 8; ++it) {
    const int M = static_cast<int>(mode.cheb.size()) - 1;
    Eigen::MatrixXd t = numerics::chebyshev_T_all(M, y, 3);
    cdouble d1 = 0, d2 = 0, d3 = 0;
    for (int k = 0; k <= M; ++k) d1 += t(1, k) * mode.cheb(k), d2 += t(2, k) * mode.cheb(k), d3 += t(3, k) * mode.cheb(k);
    const double f = std::real(std::conj(d1) * d2), fp = std::norm(d2) + std::real(std::conj(d1) * d3);
    if (fp >= 0.0) break;  // not a maximum nearby
    const double yn = std::clamp(y - f / fp, lo, hi);
    if (std::abs(yn - y) < 1e-15) break;
    y = yn;
  }
  best = std::max(best, std::abs(cheb_eval(mode.cheb, y, 1)));
  mode.cheb /= best;
  return mode;
}

}  // namespace hinflow::stability
