#pragma once
// hinflow::control — continuous-time algebraic Riccati equations.
//
// Used by the normalised coprime factorisation (coprime.hpp). Generic: any
// A, G = G^T >= 0, Q = Q^T.
#include <Eigen/Dense>

namespace hinflow::control {

struct CareResult {
  Eigen::MatrixXd X;                ///< stabilising solution, symmetric
  Eigen::VectorXcd closed_loop;     ///< eigenvalues of A - G X (all Re < 0)
  double rcond = 0.0;               ///< SLICOT's reciprocal condition estimate of the U11 solve
  double residual = 0.0;            ///< ||A^T X + X A - X G X + Q||_F / (2||A^T X|| + ||X G X|| + ||Q||)
};

/// Purpose
///   Stabilising solution X of the continuous algebraic Riccati equation
///     A^T X + X A - X G X + Q = 0,   A - G X stable.
/// Arguments
///   A  n x n;  G  n x n symmetric (>= 0);  Q  n x n symmetric.
/// Errors
///   InputError when sizes disagree or data are not finite; NumericalError when no
///   stabilising solution exists (Hamiltonian has eigenvalues on the imaginary axis,
///   fewer than n stable eigenvalues, singular U11) — the message names the SLICOT
///   INFO code and its meaning.
/// Method
///   SLICOT SB02MD (Laub's Schur-vector method on the Hamiltonian
///   [[A, -G], [-Q, -A^T]], general scaling, stable eigenvalues first); the
///   returned X is symmetrised and its residual and closed-loop spectrum are
///   checked here.
/// References
///   A. J. Laub, IEEE TAC 24 (1979) 913–921; SLICOT SB02MD documentation.
CareResult solve_care(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G, const Eigen::MatrixXd& Q);

}  // namespace hinflow::control
