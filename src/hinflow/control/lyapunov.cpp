#include "hinflow/control/lyapunov.hpp"

#include <complex>

#include "hinflow/control/slicot.hpp"
#include "hinflow/io/error.hpp"

namespace hinflow::control {

Eigen::MatrixXd solve_lyapunov(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q) {
  const Eigen::Index n = A.rows();
  require(A.cols() == n && Q.rows() == n && Q.cols() == n, "solve_lyapunov: A and Q must be square of one size");
  if (n == 0) return Eigen::MatrixXd(0, 0);
  const auto r = slicot::sb03md(A, -Q);
  require(r.info == 0, "solve_lyapunov: SB03MD INFO = " + std::to_string(r.info) +
                           (r.info == static_cast<int>(n) + 1 ? " (A is not stable enough: nearly common eigenvalues of A and -A^T)"
                                                               : " (the real Schur form failed)"));
  for (const double re : r.eig_re)
    require(re < 0, "solve_lyapunov: A is not stable (eigenvalue with real part " + std::to_string(re) + ")");
  const Eigen::MatrixXd X = r.X / r.scale;
  return 0.5 * (X + X.transpose());
}

Eigen::MatrixXd solve_lyapunov_complex_schur(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q) {
  using Eigen::MatrixXcd;
  const Eigen::Index n = A.rows();
  require(A.cols() == n && Q.rows() == n && Q.cols() == n, "solve_lyapunov: A and Q must be square of one size");
  if (n == 0) return Eigen::MatrixXd(0, 0);
  Eigen::ComplexSchur<MatrixXcd> cs(A.cast<std::complex<double>>());
  const MatrixXcd& T = cs.matrixT();
  const MatrixXcd& U = cs.matrixU();
  for (Eigen::Index i = 0; i < n; ++i)
    require(T(i, i).real() < 0, "solve_lyapunov: A is not stable (eigenvalue with real part " +
                                    std::to_string(T(i, i).real()) + ")");
  const MatrixXcd R = -(U.adjoint() * Q.cast<std::complex<double>>() * U);
  // T Y + Y T^H = R, column by column from the last: (T + conj(t_jj) I) y_j = r_j - sum_{k>j} conj(t_jk) y_k.
  MatrixXcd Y = MatrixXcd::Zero(n, n);
  for (Eigen::Index j = n - 1; j >= 0; --j) {
    Eigen::VectorXcd rhs = R.col(j);
    for (Eigen::Index k = j + 1; k < n; ++k) rhs -= std::conj(T(j, k)) * Y.col(k);
    MatrixXcd M = T;
    M.diagonal().array() += std::conj(T(j, j));
    Y.col(j) = M.triangularView<Eigen::Upper>().solve(rhs);
  }
  const Eigen::MatrixXd X = (U * Y * U.adjoint()).real();
  return 0.5 * (X + X.transpose());
}

Eigen::MatrixXd controllability_gramian(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  return solve_lyapunov(A, B * B.transpose());
}

Eigen::MatrixXd observability_gramian(const Eigen::MatrixXd& A, const Eigen::MatrixXd& C) {
  return solve_lyapunov(A.transpose(), C.transpose() * C);
}

}  // namespace hinflow::control
