#include "hinflow/control/coprime.hpp"

#include <stdexcept>

#include "hinflow/control/riccati.hpp"
#include "hinflow/io/error.hpp"

namespace hinflow::control {

CoprimeFactors normalized_lcf(const StateSpace& g) {
  try {
    g.check();
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("normalized_lcf: ") + e.what());
  }
  require(g.A.allFinite() && g.B.allFinite() && g.C.allFinite() && g.D.allFinite(),
          "normalized_lcf: model has non-finite entries");
  const int p = g.outputs(), m = g.inputs();
  const Eigen::MatrixXd R = Eigen::MatrixXd::Identity(p, p) + g.D * g.D.transpose();
  const Eigen::MatrixXd S = Eigen::MatrixXd::Identity(m, m) + g.D.transpose() * g.D;
  const Eigen::LLT<Eigen::MatrixXd> Rl(R);
  const Eigen::MatrixXd Rinv = Rl.solve(Eigen::MatrixXd::Identity(p, p));
  // R^{-1/2} through the symmetric eigendecomposition (R is symmetric positive definite).
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> Re(R);
  const Eigen::MatrixXd Rmh =
      Re.eigenvectors() * Re.eigenvalues().cwiseSqrt().cwiseInverse().asDiagonal() * Re.eigenvectors().transpose();

  const Eigen::MatrixXd Ar = g.A - g.B * g.D.transpose() * Rinv * g.C;
  const Eigen::MatrixXd Gr = g.C.transpose() * Rinv * g.C;
  // (no solve with an empty right-hand side: Eigen binds a reference to its null data, UB that
  // UBSan reports for a static gain)
  const Eigen::MatrixXd Qr =
      g.states() == 0 ? Eigen::MatrixXd(0, 0) : Eigen::MatrixXd(g.B * S.llt().solve(g.B.transpose()));
  CareResult care;
  try {
    care = solve_care(Ar.transpose(), Gr, Qr);
  } catch (const NumericalError& e) {  // the model has no normalised LCF: an assumption on the input fails
    throw InputError(std::string("normalized_lcf: filter Riccati equation: ") + e.what());
  }
  CoprimeFactors f;
  f.Y = care.X;
  f.riccati_residual = care.residual;
  f.L = -(g.B * g.D.transpose() + f.Y * g.C.transpose()) * Rinv;
  const Eigen::MatrixXd Af = g.A + f.L * g.C;
  f.M = StateSpace(Af, f.L, Rmh * g.C, Rmh);
  f.N = StateSpace(Af, g.B + f.L * g.D, Rmh * g.C, Rmh * g.D);
  return f;
}

}  // namespace hinflow::control
