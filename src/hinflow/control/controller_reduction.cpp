#include "hinflow/control/controller_reduction.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <string>
#include <vector>

#include "hinflow/control/interconnect.hpp"
#include "hinflow/control/lyapunov.hpp"
#include "hinflow/control/norms.hpp"
#include "hinflow/control/riccati.hpp"
#include "hinflow/control/slicot.hpp"
#include "hinflow/io/error.hpp"

namespace hinflow::control {
namespace {

using Eigen::MatrixXd;

// S with S S^T = X for a symmetric positive semidefinite X (negative round-off eigenvalues clipped).
MatrixXd psd_factor(const MatrixXd& x) {
  Eigen::SelfAdjointEigenSolver<MatrixXd> es(0.5 * (x + x.transpose()));
  return es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
}

struct Split {
  StateSpace stable, unstable;  // K = stable + unstable (unstable has D = 0)
};

// Additive stable/antistable split of K (TB01KD, after TB01ID balancing).
Split split(const StateSpace& k) {
  const StateSpace kb = slicot::tb01id(k);
  const auto s = slicot::tb01kd(kb, 0.0);
  if (s.info != 0) throw InputError("controller reduction: TB01KD failed (INFO = " + std::to_string(s.info) + ")");
  const int n = k.states(), ns = s.ndim, nu = n - ns;
  const StateSpace& g = s.model;
  Split r;
  r.stable = StateSpace(g.A.topLeftCorner(ns, ns), g.B.topRows(ns), g.C.leftCols(ns), g.D);
  r.unstable = StateSpace(g.A.bottomRightCorner(nu, nu), g.B.bottomRows(nu), g.C.rightCols(nu),
                          MatrixXd::Zero(k.outputs(), k.inputs()));
  return r;
}

StateSpace sum(const StateSpace& a, const StateSpace& b) {  // a + b, states [a; b]
  const int na = a.states(), nb = b.states();
  MatrixXd A = MatrixXd::Zero(na + nb, na + nb), B(na + nb, a.inputs()), C(a.outputs(), na + nb);
  A.topLeftCorner(na, na) = a.A;
  A.bottomRightCorner(nb, nb) = b.A;
  B << a.B, b.B;
  C << a.C, b.C;
  return {A, B, C, a.D + b.D};
}

}  // namespace

ClosedLoopReduction& ClosedLoopReduction::compute(const StateSpace& p, int nmeas, int ncon, const StateSpace& k) {
  p.check();
  k.check();
  require(k.inputs() == nmeas && k.outputs() == ncon,
          "closed_loop_reduction: controller is " + std::to_string(k.outputs()) + "x" + std::to_string(k.inputs()) +
              ", the plant has " + std::to_string(ncon) + " controls and " + std::to_string(nmeas) + " measurements");
  const int nw = p.inputs() - ncon, nz = p.outputs() - nmeas;
  // Augmented plant: inputs [w; v; u] (v added to u), outputs [z; y; y] (the last y is measured).
  MatrixXd Ba(p.states(), nw + 2 * ncon), Ca(nz + 2 * nmeas, p.states()), Da(nz + 2 * nmeas, nw + 2 * ncon);
  Ba << p.B.leftCols(nw), p.B.rightCols(ncon), p.B.rightCols(ncon);
  Ca << p.C.topRows(nz), p.C.bottomRows(nmeas), p.C.bottomRows(nmeas);
  const MatrixXd D11 = p.D.topLeftCorner(nz, nw), D12 = p.D.topRightCorner(nz, ncon);
  const MatrixXd D21 = p.D.bottomLeftCorner(nmeas, nw), D22 = p.D.bottomRightCorner(nmeas, ncon);
  Da << D11, D12, D12, D21, D22, D22, D21, D22, D22;
  const StateSpace cl = lft(StateSpace(p.A, Ba, Ca, Da), k, nmeas, ncon);  // [w; v] -> [z; y]
  require(is_stable(cl), "closed_loop_reduction: the controller does not stabilise the plant");
  const StateSpace W(cl.A, cl.B.leftCols(nw), cl.C.bottomRows(nmeas), cl.D.bottomLeftCorner(nmeas, nw));  // y <- w
  const StateSpace V(cl.A, cl.B.rightCols(ncon), cl.C.topRows(nz), cl.D.topRightCorner(nz, ncon));       // z <- v
  truncation_.compute(k, W, V);
  return *this;
}

WeightedTruncation& WeightedTruncation::compute(const StateSpace& k, const StateSpace& wi, const StateSpace& wo) {
  require(wi.outputs() == k.inputs() && wo.inputs() == k.outputs(),
          "weighted truncation: the weights do not fit the controller's inputs and outputs");
  const Split sp = split(k);
  stable_ = sp.stable;
  unstable_ = sp.unstable;
  const StateSpace& ks = stable_;
  const int ns = ks.states();
  // K_s driven by Wi: controllability Gramian, K_s block.
  const int nwx = wi.states();
  MatrixXd Ac = MatrixXd::Zero(nwx + ns, nwx + ns), Bc(nwx + ns, wi.inputs());
  Ac.topLeftCorner(nwx, nwx) = wi.A;
  Ac.bottomLeftCorner(ns, nwx) = ks.B * wi.C;
  Ac.bottomRightCorner(ns, ns) = ks.A;
  Bc << wi.B, ks.B * wi.D;
  const MatrixXd Pk = controllability_gramian(Ac, Bc).bottomRightCorner(ns, ns);
  // Wo after K_s: observability Gramian, K_s block.
  const int nvx = wo.states();
  MatrixXd Ao = MatrixXd::Zero(ns + nvx, ns + nvx), Co(wo.outputs(), ns + nvx);
  Ao.topLeftCorner(ns, ns) = ks.A;
  Ao.bottomLeftCorner(nvx, ns) = wo.B * ks.C;
  Ao.bottomRightCorner(nvx, nvx) = wo.A;
  Co << wo.D * ks.C, wo.C;
  const MatrixXd Qk = observability_gramian(Ao, Co).topLeftCorner(ns, ns);
  // square-root balancing of the weighted Gramians
  R_ = psd_factor(Pk);
  L_ = psd_factor(Qk);
  Eigen::JacobiSVD<MatrixXd> svd(L_.transpose() * R_, Eigen::ComputeThinU | Eigen::ComputeThinV);
  hsv_ = svd.singularValues();
  U_ = svd.matrixU();
  V_ = svd.matrixV();
  return *this;
}

ControllerReduction WeightedTruncation::reduce(int order, const std::string& method) const {
  const int nu = unstable_.states(), ns = stable_.states();
  require(order >= 0 && order <= nu + ns,
          method + " reduction: order " + std::to_string(order) + " outside [0, " + std::to_string(nu + ns) + "]");
  int keep = std::max(0, order - nu);
  while (keep > 0 && !(hsv_(keep - 1) > 1e-14 * hsv_(0))) --keep;
  const Eigen::VectorXd si = hsv_.head(keep).cwiseSqrt().cwiseInverse();
  const MatrixXd Tl = si.asDiagonal() * U_.leftCols(keep).transpose() * L_.transpose();
  const MatrixXd Tr = R_ * V_.leftCols(keep) * si.asDiagonal();
  const StateSpace ksr(Tl * stable_.A * Tr, Tl * stable_.B, stable_.C * Tr, stable_.D);
  ControllerReduction r;
  r.method = method;
  r.unstable_order = nu;
  r.weighted_hsv = hsv_;
  r.controller = nu > 0 ? sum(ksr, unstable_) : ksr;
  return r;
}

ControllerReduction closed_loop_reduction(const StateSpace& p, int nmeas, int ncon, const StateSpace& k, int order) {
  return ClosedLoopReduction(p, nmeas, ncon, k).reduce(order);
}

namespace {

// G^{-1} for a square G with invertible D.
StateSpace inverse(const StateSpace& g) {
  const MatrixXd Di = g.D.inverse();
  return {g.A - g.B * Di * g.C, g.B * Di, -Di * g.C, Di};
}

// Inverse square root of a symmetric positive definite matrix; InputError naming `what` if singular.
MatrixXd inverse_sqrt(const MatrixXd& x, const std::string& what) {
  Eigen::SelfAdjointEigenSolver<MatrixXd> es(0.5 * (x + x.transpose()));
  const Eigen::VectorXd e = es.eigenvalues();
  if (e.size() > 0 && !(e.minCoeff() > 1e-14 * e.maxCoeff()))
    throw InputError("hinf_parametrisation: " + what);
  return es.eigenvectors() * e.cwiseSqrt().cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
}

// Stabilising X >= 0 of A' X + X A - X G X + Q = 0, or NumericalError saying which equation failed.
MatrixXd riccati_psd(const MatrixXd& a, const MatrixXd& g, const MatrixXd& q, const char* name, double gamma) {
  MatrixXd x;
  try {
    x = solve_care(a, g, q).X;
  } catch (const NumericalError& e) {
    throw NumericalError(std::string("hinf_parametrisation: no stabilising ") + name + "-Riccati solution at gamma = " +
                     std::to_string(gamma) + " (gamma at or below the optimum?): " + e.what());
  }
  const Eigen::VectorXd e = Eigen::SelfAdjointEigenSolver<MatrixXd>(x).eigenvalues();
  if (e.size() > 0 && e.minCoeff() < -1e-6 * std::max(1.0, e.cwiseAbs().maxCoeff()))
    throw NumericalError(std::string("hinf_parametrisation: the ") + name + "-Riccati solution is not positive semidefinite at gamma = " +
                     std::to_string(gamma) + " (gamma below the optimum)");
  return x;
}

}  // namespace

HinfParametrisation hinf_parametrisation(const StateSpace& p, int nmeas, int ncon, double gamma) {
  p.check();
  const int n = p.states(), nw = p.inputs() - ncon, nz = p.outputs() - nmeas;
  require(nmeas > 0 && ncon > 0 && nw >= nmeas && nz >= ncon,
          "hinf_parametrisation: need nw >= nmeas > 0 and nz >= ncon > 0 (plant " + std::to_string(p.outputs()) + "x" +
              std::to_string(p.inputs()) + ", nmeas " + std::to_string(nmeas) + ", ncon " + std::to_string(ncon) + ")");
  require(gamma > 0 && std::isfinite(gamma), "hinf_parametrisation: gamma must be positive and finite");
  const MatrixXd& A = p.A;
  const MatrixXd B1 = p.B.leftCols(nw), C1 = p.C.topRows(nz);
  const MatrixXd D12p = p.D.topRightCorner(nz, ncon), D21p = p.D.bottomLeftCorner(nmeas, nw);
  const MatrixXd D22 = p.D.bottomRightCorner(nmeas, ncon);
  // normalisation u = Su u~, y~ = Sy y
  const MatrixXd Su = inverse_sqrt(D12p.transpose() * D12p, "D12 does not have full column rank");
  const MatrixXd Sy = inverse_sqrt(D21p * D21p.transpose(), "D21 does not have full row rank");
  const MatrixXd B2 = p.B.rightCols(ncon) * Su, D12 = D12p * Su;
  const MatrixXd C2 = Sy * p.C.bottomRows(nmeas), D21 = Sy * D21p, D22n = Sy * D22 * Su;
  const double g2 = gamma * gamma;
  const MatrixXd Iz = MatrixXd::Identity(nz, nz), Iw = MatrixXd::Identity(nw, nw), In = MatrixXd::Identity(n, n);
  const MatrixXd X = riccati_psd(A - B2 * D12.transpose() * C1, B2 * B2.transpose() - B1 * B1.transpose() / g2,
                                 C1.transpose() * (Iz - D12 * D12.transpose()) * C1, "X", gamma);
  const MatrixXd Y = riccati_psd((A - B1 * D21.transpose() * C2).transpose(), C2.transpose() * C2 - C1.transpose() * C1 / g2,
                                 B1 * (Iw - D21.transpose() * D21) * B1.transpose(), "Y", gamma);
  HinfParametrisation r;
  r.gamma = gamma;
  const Eigen::VectorXcd ev = (X * Y).eigenvalues();
  for (Eigen::Index i = 0; i < ev.size(); ++i) r.rho_xy = std::max(r.rho_xy, std::abs(ev(i)) / g2);
  if (!(r.rho_xy < 1.0))
    throw NumericalError("hinf_parametrisation: rho(X Y) / gamma^2 = " + std::to_string(r.rho_xy) + " >= 1 at gamma = " +
                     std::to_string(gamma) + " (gamma at or below the optimum)");
  const MatrixXd F = -(D12.transpose() * C1 + B2.transpose() * X);
  const MatrixXd L = -(B1 * D21.transpose() + Y * C2.transpose());
  const MatrixXd Z = (In - Y * X / g2).inverse();
  const MatrixXd C2h = C2 + D21 * B1.transpose() * X / g2;
  const MatrixXd B2h = Z * (B2 + Y * C1.transpose() * D12 / g2);
  const MatrixXd Am = A + B1 * B1.transpose() * X / g2 + B2 * F + Z * L * C2h;
  const MatrixXd By = -Z * L;
  // D22 folded in (y~ = y - D22 u), then the scalings undone: inputs [y; v2], outputs [u; v1]
  MatrixXd BM(n, nmeas + ncon), CM(ncon + nmeas, n), DM = MatrixXd::Zero(ncon + nmeas, nmeas + ncon);
  BM << By * Sy, B2h - By * D22n;
  CM << Su * F, -C2h - D22n * F;
  DM.topRightCorner(ncon, ncon) = Su;
  DM.bottomLeftCorner(nmeas, nmeas) = Sy;
  DM.bottomRightCorner(nmeas, ncon) = -D22n;
  r.M = StateSpace(Am - By * D22n * F, BM, CM, DM);
  r.central = StateSpace(r.M.A, r.M.B.leftCols(nmeas), r.M.C.topRows(ncon), MatrixXd::Zero(ncon, nmeas));
  return r;
}

namespace {
// gamma_p less the direct feedthrough w -> z: F_l(P, K) = F_l(P0, K) + D11.
double level_without_d11(const StateSpace& p, int nmeas, int ncon, double gamma_p) {
  p.check();
  const MatrixXd d11 = p.D.topLeftCorner(p.outputs() - nmeas, p.inputs() - ncon);
  const double s = d11.size() ? Eigen::JacobiSVD<MatrixXd>(d11).singularValues()(0) : 0.0;
  if (!(gamma_p > s))
    throw NumericalError("performance reduction: gamma_p = " + std::to_string(gamma_p) +
                     " is not above sigma_max(D11) = " + std::to_string(s) + " (the loop's gain at infinity)");
  return gamma_p - s;
}
}  // namespace

PerformanceReduction::PerformanceReduction(const StateSpace& p, int nmeas, int ncon, double gamma_p)
    : par_(hinf_parametrisation(p, nmeas, ncon, level_without_d11(p, nmeas, ncon, gamma_p))) {
  const StateSpace& M = par_.M;
  const StateSpace M12(M.A, M.B.rightCols(ncon), M.C.topRows(ncon), M.D.topRightCorner(ncon, ncon));      // u <- v2
  const StateSpace M21(M.A, M.B.leftCols(nmeas), M.C.bottomRows(nmeas), M.D.bottomLeftCorner(nmeas, nmeas));  // v1 <- y
  truncation_.compute(par_.central, inverse(M21), inverse(M12));
}

PerformanceLadder::PerformanceLadder(const StateSpace& p, int nmeas, int ncon, double gamma_ref,
                                     const std::vector<double>& levels)
    : p_(p), nmeas_(nmeas), ncon_(ncon) {
  require(std::isfinite(gamma_ref) && gamma_ref > 0, "performance reduction: the full-order controller does not stabilise the plant");
  require(!levels.empty(), "performance reduction: no level given");
  for (double level : levels) {
    require(level > 1, "performance reduction: every level must exceed 1 (gamma_p above the full-order gamma), got " +
                           std::to_string(level));
    Level l;
    l.gamma_p = level * gamma_ref;
    try {
      l.reduction = std::make_shared<const PerformanceReduction>(p, nmeas, ncon, l.gamma_p);
    } catch (const NumericalError& e) {
      l.error = e.what();
    }
    levels_.push_back(std::move(l));
  }
}

PerformanceChoice PerformanceLadder::best(int order) const {
  PerformanceChoice c;
  bool have = false;
  std::string why;
  for (const Level& l : levels_) {
    if (!l.reduction) {
      c.levels.emplace_back(l.gamma_p, std::numeric_limits<double>::quiet_NaN());
      if (why.empty()) why = l.error;
      continue;
    }
    StateSpace k = l.reduction->reduce(order).controller;
    const double g = closed_loop_hinf_norm(p_, k, nmeas_, ncon_);
    c.levels.emplace_back(l.gamma_p, g);
    if (!have || g < c.gamma) {
      have = true;
      c.controller = std::move(k);
      c.gamma = g;
      c.gamma_p = l.gamma_p;
    }
  }
  if (!have)
    throw NumericalError("performance reduction: no parametrisation at any level (largest gamma_p " +
                     std::to_string(levels_.back().gamma_p) + "): " + why +
                     "; try larger levels (design.reduction.performance_levels, --levels) or method closed_loop");
  return c;
}

ControllerReduction sb16ad_reduction(const StateSpace& g, const StateSpace& k, int order, char weight) {
  require(k.inputs() == g.outputs() && k.outputs() == g.inputs(),
          "sb16ad_reduction: controller and plant sizes do not match (positive feedback u = K y)");
  require(order >= 0 && order <= k.states(), "sb16ad_reduction: order " + std::to_string(order) + " outside [0, " +
                                                 std::to_string(k.states()) + "]");
  const auto c = slicot::sb16ad(g, k, order, weight, 'E', 'E', 0.0);
  if (c.info != 0) {
    static const char* why[] = {"",
                                "the closed loop is not well posed (singular feedthrough)",
                                "the real Schur form of the closed-loop state matrix failed",
                                "the closed loop is not stable",
                                "a symmetric eigenproblem failed",
                                "the ordered real Schur form of the controller failed",
                                "the controller's stable/unstable blocks could not be separated (close eigenvalues)",
                                "the Hankel singular values could not be computed"};
    const std::string w = c.info >= 1 && c.info <= 7 ? why[c.info] : "see the SLICOT documentation";
    throw InputError("sb16ad_reduction: SB16AD INFO = " + std::to_string(c.info) + ": " + w);
  }
  ControllerReduction r;
  r.method = std::string("sb16ad_") + weight;
  r.controller = c.model;
  r.weighted_hsv = c.hsv;
  r.unstable_order = k.states() - c.ns;
  return r;
}

}  // namespace hinflow::control
