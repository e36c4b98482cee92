#pragma once
// hinflow::numerics — dense complex eigenproblems through LAPACK.
//
// eig(A)     : A v = lambda v          (ZGEEV), optional left vectors u^H A = lambda u^H
// eig(A, B)  : A v = lambda B v        (ZGGEV), lambda = alpha/beta; beta ~ 0 marks an
//              infinite eigenvalue (returned as +inf, check std::isfinite).
// Errors: std::runtime_error when LAPACK reports non-convergence (info > 0).
#include <Eigen/Dense>

namespace hinflow::numerics {

struct EigenDecomposition {
  Eigen::VectorXcd values;
  Eigen::MatrixXcd right;  ///< columns v_j (empty unless requested)
  Eigen::MatrixXcd left;   ///< columns u_j with u_j^H A = lambda_j u_j^H (empty unless requested)
};

EigenDecomposition eig(Eigen::MatrixXcd A, bool want_right = true, bool want_left = false);
EigenDecomposition eig(Eigen::MatrixXcd A, Eigen::MatrixXcd B, bool want_right = true, bool want_left = false);

}  // namespace hinflow::numerics
