#pragma once
// hinflow::control — continuous Lyapunov equations and Gramians.
//
// solve_lyapunov(A, Q)
//   Purpose   X with A X + X A^T + Q = 0 for a stable A (all eigenvalues Re < 0).
//   Arguments A n x n; Q n x n symmetric.
//   Errors    InputError: sizes disagree, A not stable (the solution would not be the Gramian).
//   Method    SLICOT SB03MD (Bartels–Stewart on the real Schur form, LAPACK), symmetrised. O(n^3).
// solve_lyapunov_complex_schur(A, Q)
//   The same equation by a second, independent method (for tests): Bartels–Stewart on the complex
//   Schur form T = U^H A U (Eigen): T Y + Y T^H = -U^H Q U column by column from the last.
//   References Bartels & Stewart, CACM 15 (1972) 820–826.
// controllability_gramian(A, B) = solve_lyapunov(A, B B^T); observability_gramian(A, C) =
//   solve_lyapunov(A^T, C^T C).
#include <Eigen/Dense>

namespace hinflow::control {

Eigen::MatrixXd solve_lyapunov(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q);
Eigen::MatrixXd solve_lyapunov_complex_schur(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q);
Eigen::MatrixXd controllability_gramian(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B);
Eigen::MatrixXd observability_gramian(const Eigen::MatrixXd& A, const Eigen::MatrixXd& C);

}  // namespace hinflow::control
