#include "hinflow/control/interconnect.hpp"

#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Eigenvalues>

#include "hinflow/control/slicot.hpp"
#include "hinflow/io/error.hpp"

namespace hinflow::control {
namespace {
using Eigen::MatrixXd;

void conform(bool ok, const std::string& what) {
  if (!ok) throw InputError(what);
}
std::string dims(const StateSpace& g) {
  return std::to_string(g.outputs()) + "x" + std::to_string(g.inputs()) + " (n=" + std::to_string(g.states()) + ")";
}
}  // namespace

StateSpace series(const StateSpace& g1, const StateSpace& g2) {
  conform(g1.outputs() == g2.inputs(), "series: outputs of G1 " + dims(g1) + " do not match inputs of G2 " + dims(g2));
  const int n1 = g1.states(), n2 = g2.states();
  MatrixXd A = MatrixXd::Zero(n1 + n2, n1 + n2);
  A.topLeftCorner(n1, n1) = g1.A;
  A.bottomLeftCorner(n2, n1) = g2.B * g1.C;
  A.bottomRightCorner(n2, n2) = g2.A;
  MatrixXd B(n1 + n2, g1.inputs());
  B << g1.B, g2.B * g1.D;
  MatrixXd C(g2.outputs(), n1 + n2);
  C << g2.D * g1.C, g2.C;
  return StateSpace(A, B, C, g2.D * g1.D);
}

StateSpace parallel(const StateSpace& g1, const StateSpace& g2) {
  conform(g1.inputs() == g2.inputs() && g1.outputs() == g2.outputs(),
          "parallel: sizes differ, G1 " + dims(g1) + ", G2 " + dims(g2));
  const int n1 = g1.states(), n2 = g2.states();
  MatrixXd A = MatrixXd::Zero(n1 + n2, n1 + n2);
  A.topLeftCorner(n1, n1) = g1.A;
  A.bottomRightCorner(n2, n2) = g2.A;
  MatrixXd B(n1 + n2, g1.inputs());
  B << g1.B, g2.B;
  MatrixXd C(g1.outputs(), n1 + n2);
  C << g1.C, g2.C;
  return StateSpace(A, B, C, g1.D + g2.D);
}

StateSpace append(const StateSpace& g1, const StateSpace& g2) {
  const int n1 = g1.states(), n2 = g2.states(), m1 = g1.inputs(), m2 = g2.inputs(), p1 = g1.outputs(),
            p2 = g2.outputs();
  MatrixXd A = MatrixXd::Zero(n1 + n2, n1 + n2), B = MatrixXd::Zero(n1 + n2, m1 + m2),
           C = MatrixXd::Zero(p1 + p2, n1 + n2), D = MatrixXd::Zero(p1 + p2, m1 + m2);
  A.topLeftCorner(n1, n1) = g1.A;
  A.bottomRightCorner(n2, n2) = g2.A;
  B.topLeftCorner(n1, m1) = g1.B;
  B.bottomRightCorner(n2, m2) = g2.B;
  C.topLeftCorner(p1, n1) = g1.C;
  C.bottomRightCorner(p2, n2) = g2.C;
  D.topLeftCorner(p1, m1) = g1.D;
  D.bottomRightCorner(p2, m2) = g2.D;
  return StateSpace(A, B, C, D);
}

StateSpace append(const std::vector<StateSpace>& gs) {
  StateSpace r = StateSpace::gain(MatrixXd(0, 0));
  for (const auto& g : gs) r = append(r, g);
  return r;
}

StateSpace lft(const StateSpace& p, const StateSpace& k, int nmeas, int ncon) {
  conform(nmeas >= 0 && ncon >= 0 && nmeas <= p.outputs() && ncon <= p.inputs(),
          "lft: nmeas/ncon out of range for plant " + dims(p));
  conform(k.inputs() == nmeas && k.outputs() == ncon,
          "lft: controller " + dims(k) + " must have nmeas=" + std::to_string(nmeas) + " inputs and ncon=" +
              std::to_string(ncon) + " outputs");
  const int n = p.states(), nk = k.states(), m1 = p.inputs() - ncon, p1 = p.outputs() - nmeas;
  const MatrixXd B1 = p.B.leftCols(m1), B2 = p.B.rightCols(ncon);
  const MatrixXd C1 = p.C.topRows(p1), C2 = p.C.bottomRows(nmeas);
  const MatrixXd D11 = p.D.topLeftCorner(p1, m1), D12 = p.D.topRightCorner(p1, ncon);
  const MatrixXd D21 = p.D.bottomLeftCorner(nmeas, m1), D22 = p.D.bottomRightCorner(nmeas, ncon);
  // Solve [I -DK; -D22 I] [u; y] = [CK xk; C2 x + D21 w] for [u; y] as affine maps of
  // xi = [x; xk; w].
  MatrixXd M = MatrixXd::Identity(ncon + nmeas, ncon + nmeas);
  M.topRightCorner(ncon, nmeas) = -k.D;
  M.bottomLeftCorner(nmeas, ncon) = -D22;
  MatrixXd R = MatrixXd::Zero(ncon + nmeas, n + nk + m1);
  R.block(0, n, ncon, nk) = k.C;
  R.block(ncon, 0, nmeas, n) = C2;
  R.block(ncon, n + nk, nmeas, m1) = D21;
  Eigen::FullPivLU<MatrixXd> lu(M);
  const double scale = 1.0 + M.lpNorm<Eigen::Infinity>();
  if (lu.rank() < M.rows() || (M.rows() > 0 && lu.rcond() < 1e3 * std::numeric_limits<double>::epsilon() / scale))
    throw InputError("lft: ill-posed interconnection (I - D22*DK singular)");
  const MatrixXd UY = M.rows() > 0 ? MatrixXd(lu.solve(R)) : MatrixXd(0, n + nk + m1);
  const MatrixXd U = UY.topRows(ncon), Y = UY.bottomRows(nmeas);
  MatrixXd A = MatrixXd::Zero(n + nk, n + nk);
  A.topLeftCorner(n, n) = p.A;
  A.topRows(n) += B2 * U.leftCols(n + nk);
  A.bottomRightCorner(nk, nk) = k.A;
  A.bottomRows(nk) += k.B * Y.leftCols(n + nk);
  MatrixXd B = MatrixXd::Zero(n + nk, m1);
  B.topRows(n) = B1 + B2 * U.rightCols(m1);
  B.bottomRows(nk) = k.B * Y.rightCols(m1);
  MatrixXd C = D12 * U.leftCols(n + nk);
  C.leftCols(n) += C1;
  const MatrixXd D = D11 + D12 * U.rightCols(m1);
  return StateSpace(A, B, C, D);
}

StateSpace feedback(const StateSpace& g, const StateSpace& h, double sign) {
  conform(h.inputs() == g.outputs() && h.outputs() == g.inputs(),
          "feedback: H " + dims(h) + " does not fit G " + dims(g));
  // Generalised plant with inputs [r; v], outputs [y; y]: u = r + sign*v, y = G u;
  // closing v = H y is the lower LFT.
  const int m = g.inputs(), p = g.outputs();
  MatrixXd B(g.states(), 2 * m);
  B << g.B, sign * g.B;
  MatrixXd C(2 * p, g.states());
  C << g.C, g.C;
  MatrixXd D(2 * p, 2 * m);
  D << g.D, sign * g.D, g.D, sign * g.D;
  return lft(StateSpace(g.A, B, C, D), h, p, m);
}

StateSpace mixed_sensitivity_plant(const StateSpace& g, const StateSpace& ws, const StateSpace& wu,
                                   const StateSpace& wt) {
  const int ny = g.outputs(), nu = g.inputs(), n = g.states();
  auto present = [](const StateSpace& w) { return w.inputs() > 0 || w.outputs() > 0; };
  if (present(ws)) conform(ws.inputs() == ny, "mixed_sensitivity_plant: WS must have " + std::to_string(ny) + " inputs");
  if (present(wu)) conform(wu.inputs() == nu, "mixed_sensitivity_plant: WU must have " + std::to_string(nu) + " inputs");
  if (present(wt)) conform(wt.inputs() == ny, "mixed_sensitivity_plant: WT must have " + std::to_string(ny) + " inputs");
  // H: [w; u] -> [e; u; G u; e] with e = w - G u.
  const int rows = 3 * ny + nu;
  MatrixXd C = MatrixXd::Zero(rows, n), D = MatrixXd::Zero(rows, ny + nu);
  C.topRows(ny) = -g.C;
  D.topLeftCorner(ny, ny).setIdentity();
  D.topRightCorner(ny, nu) = -g.D;
  D.block(ny, ny, nu, nu).setIdentity();
  C.middleRows(ny + nu, ny) = g.C;
  D.block(ny + nu, ny, ny, nu) = g.D;
  C.bottomRows(ny) = -g.C;
  D.bottomLeftCorner(ny, ny).setIdentity();
  D.bottomRightCorner(ny, nu) = -g.D;
  MatrixXd B(n, ny + nu);
  B << MatrixXd::Zero(n, ny), g.B;
  const StateSpace h(g.A, B, C, D);
  auto or_drop = [&](const StateSpace& w, int width) {
    return present(w) ? w : StateSpace(MatrixXd(0, 0), MatrixXd(0, width), MatrixXd(0, 0), MatrixXd(0, width));
  };
  const StateSpace weights = append({or_drop(ws, ny), or_drop(wu, nu), or_drop(wt, ny),
                                     StateSpace::gain(MatrixXd::Identity(ny, ny))});
  return series(h, weights);
}

Eigen::VectorXcd poles(const StateSpace& g) {
  if (g.states() == 0) return Eigen::VectorXcd(0);
  Eigen::EigenSolver<MatrixXd> es(g.A, false);
  if (es.info() != Eigen::Success) throw std::runtime_error("poles: eigenvalue iteration did not converge");
  return es.eigenvalues();
}

double spectral_abscissa(const StateSpace& g) {
  const auto p = poles(g);
  double r = -std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < p.size(); ++i) r = std::max(r, p[i].real());
  return r;
}

bool is_stable(const StateSpace& g, double margin) { return spectral_abscissa(g) < -margin; }

Eigen::VectorXcd uncontrollable_modes(const MatrixXd& a, const MatrixXd& b, double re_min, double rank_tol,
                                      double re_max) {
  const Eigen::Index n = a.rows();
  if (n == 0) return Eigen::VectorXcd(0);
  Eigen::EigenSolver<MatrixXd> es(a, false);
  if (es.info() != Eigen::Success) throw std::runtime_error("uncontrollable_modes: eigenvalues did not converge");
  const double scale = std::max(1.0, std::sqrt(a.squaredNorm() + b.squaredNorm()));
  std::vector<std::complex<double>> bad;
  Eigen::MatrixXcd M(n, n + b.cols());
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::complex<double> lam = es.eigenvalues()[i];
    if (lam.real() < re_min || lam.real() > re_max) continue;
    M.leftCols(n) = a.cast<std::complex<double>>();
    M.leftCols(n).diagonal().array() -= lam;
    M.rightCols(b.cols()) = b.cast<std::complex<double>>();
    Eigen::BDCSVD<Eigen::MatrixXcd> svd(M);
    const auto& s = svd.singularValues();
    if (s.size() < n || s[n - 1] <= rank_tol * scale) bad.push_back(lam);
  }
  return Eigen::Map<Eigen::VectorXcd>(bad.data(), static_cast<Eigen::Index>(bad.size()));
}

bool is_stabilizable(const MatrixXd& a, const MatrixXd& b, double stability_margin, double rank_tol) {
  return uncontrollable_modes(a, b, -stability_margin, rank_tol).size() == 0;
}

bool is_detectable(const MatrixXd& c, const MatrixXd& a, double stability_margin, double rank_tol) {
  return uncontrollable_modes(a.transpose(), c.transpose(), -stability_margin, rank_tol).size() == 0;
}

StateSpace minreal(const StateSpace& g, double tol) {
  if (g.states() == 0) return g;
  auto r = slicot::tb01pd(g, tol);
  if (r.info != 0) throw InputError("minreal: SLICOT TB01PD failed, INFO = " + std::to_string(r.info));
  return r.model;
}

StateSpace similarity(const StateSpace& g, const MatrixXd& t) {
  Eigen::PartialPivLU<MatrixXd> lu(t);
  return StateSpace(lu.solve(g.A * t), lu.solve(g.B), g.C * t, g.D);
}

}  // namespace hinflow::control
