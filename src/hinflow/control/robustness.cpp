#include "hinflow/control/robustness.hpp"

#include <cmath>

#include "hinflow/control/interconnect.hpp"
#include "hinflow/control/norms.hpp"
#include "hinflow/io/error.hpp"

namespace hinflow::control {
namespace {

using Eigen::MatrixXcd;
using Eigen::MatrixXd;

// (I + A A^*)^{-1/2} for a complex matrix A (Hermitian positive definite argument).
MatrixXcd inv_sqrt_plus(const MatrixXcd& H) {
  Eigen::SelfAdjointEigenSolver<MatrixXcd> es(H);
  return es.eigenvectors() * es.eigenvalues().cwiseSqrt().cwiseInverse().asDiagonal() * es.eigenvectors().adjoint();
}

}  // namespace

double stability_margin(const StateSpace& p, const StateSpace& k) {
  const int ny = p.outputs(), nu = p.inputs();
  require(k.inputs() == ny && k.outputs() == nu, "stability_margin: controller size does not match the plant");
  // Augmented plant: exogenous [w1 (disturbance at u); w2 (disturbance at y)], outputs [y; u]:
  //   u = K y_m + w1 ... write the loop as lft: inputs [w1 (nu); w2 (ny); u], outputs [y (ny); u (nu); y_m]
  //   y = P (u + w1), y_m = y + w2; the closed loop maps [w1; w2] to [y; u_total] and equals
  //   [P; I] (I - K P)^{-1} [I, K] up to signs of blocks, whose norm equals that of the formula.
  const int n = p.states();
  MatrixXd B(n, nu + ny + nu), C(ny + nu + ny, n), D = MatrixXd::Zero(ny + nu + ny, nu + ny + nu);
  B << p.B, MatrixXd::Zero(n, ny), p.B;
  C << p.C, MatrixXd::Zero(nu, n), p.C;
  D.block(0, 0, ny, nu) = p.D;                           // y <- w1
  D.block(0, nu + ny, ny, nu) = p.D;                     // y <- u
  D.block(ny, 0, nu, nu).setIdentity();                  // u_total <- w1
  D.block(ny, nu + ny, nu, nu).setIdentity();            // u_total <- u
  D.block(ny + nu, 0, ny, nu) = p.D;                     // y_m <- w1
  D.block(ny + nu, nu, ny, ny).setIdentity();            // y_m <- w2
  D.block(ny + nu, nu + ny, ny, nu) = p.D;               // y_m <- u
  const StateSpace cl = lft(StateSpace(p.A, B, C, D), k, ny, nu);
  if (!is_stable(cl)) return 0.0;
  return 1.0 / hinf_norm(cl).norm;
}

NuGap nu_gap(const StateSpace& p1, const FrequencyResponse& p2) {
  NuGap r;
  require(!p2.data.empty() && p2.data.front().rows() == p1.outputs() && p2.data.front().cols() == p1.inputs(),
          "nu_gap: data and model sizes differ");
  const int ny = p1.outputs(), nu = p1.inputs();
  // chordal distance and the phase of det(I + P2^* P1) along the grid, then along its mirror
  std::vector<std::complex<double>> dets;
  for (std::size_t q = 0; q < p2.omega.size(); ++q) {
    const MatrixXcd P1 = p1.eval({0.0, p2.omega[q]}), P2 = p2.data[q];
    const MatrixXcd L = inv_sqrt_plus(MatrixXcd::Identity(ny, ny) + P2 * P2.adjoint());
    const MatrixXcd R = inv_sqrt_plus(MatrixXcd::Identity(nu, nu) + P1.adjoint() * P1);
    const double k = (L * (P2 - P1) * R).jacobiSvd().singularValues()(0);
    if (k > r.chordal_max) r.chordal_max = k, r.peak_omega = p2.omega[q];
    dets.push_back((MatrixXcd::Identity(nu, nu) + P2.adjoint() * P1).determinant());
  }
  // winding over w from -w_max to w_max: the mirrored half contributes the conjugate path
  double turn = 0;
  auto add = [&](std::complex<double> a, std::complex<double> b) { turn += std::arg(b / a); };
  for (std::size_t q = dets.size() - 1; q > 0; --q) add(std::conj(dets[q]), std::conj(dets[q - 1]));
  add(std::conj(dets.front()), dets.front());
  for (std::size_t q = 0; q + 1 < dets.size(); ++q) add(dets[q], dets[q + 1]);
  r.winding = static_cast<int>(std::lround(turn / (2 * M_PI)));
  bool nonsingular = true;
  for (const auto& d : dets) nonsingular = nonsingular && std::abs(d) > 1e-12;
  r.winding_ok = nonsingular && r.winding == 0;
  r.gap = r.winding_ok ? r.chordal_max : 1.0;
  return r;
}

}  // namespace hinflow::control
