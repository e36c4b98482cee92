#pragma once
// hinflow::control — normalised left-coprime factorisation G = M^{-1} N.
//
// The nominal model of the paper's uncertainty set (22) is written through the
// normalised left-coprime factors of the fitted plant; validation.hpp and lmi.hpp
// evaluate them on the frequency grid.
#include "hinflow/control/statespace.hpp"

namespace hinflow::control {

struct CoprimeFactors {
  StateSpace M;          ///< p x p, shares A + L C with N; M(s) is stable and minimum phase (M^{-1} = G's poles)
  StateSpace N;          ///< p x m
  Eigen::MatrixXd Y;     ///< stabilising solution of the filter Riccati equation (symmetric, >= 0)
  Eigen::MatrixXd L;     ///< output injection L = -(B D^T + Y C^T) R^{-1}, R = I + D D^T
  double riccati_residual = 0.0;  ///< relative residual of the Riccati equation
};

/// Purpose
///   Normalised left-coprime factorisation G = M^{-1} N of a state-space model
///   G = (A, B, C, D), stable or not, with M M~ + N N~ = I on the imaginary axis
///   (M~(s) = M(-s)^T) and M, N stable.
/// Arguments
///   g  p outputs, m inputs, n states; (C, A) must be detectable and (A, B)
///      free of uncontrollable modes on the imaginary axis.
/// Errors
///   InputError when g is inconsistent or has non-finite entries, or when the
///   filter Riccati equation has no stabilising solution (g has no normalised LCF;
///   message from solve_care, prefixed "normalized_lcf").
/// Method
///   R = I + D D^T, Ar = A - B D^T R^{-1} C. Y >= 0 solves the filter Riccati
///     Ar Y + Y Ar^T - Y C^T R^{-1} C Y + B (I + D^T D)^{-1} B^T = 0
///   (solve_care with SLICOT SB02MD on the transposed data), L = -(B D^T + Y C^T) R^{-1},
///     M = (A + L C, L,       R^{-1/2} C, R^{-1/2}),
///     N = (A + L C, B + L D, R^{-1/2} C, R^{-1/2} D).
/// References
///   K. Zhou, J. C. Doyle, Essentials of Robust Control (1998), §13 (normalised
///   coprime factorisations); D. McFarlane, K. Glover (1990). Paper: Section II-B,
///   model set (22).
CoprimeFactors normalized_lcf(const StateSpace& g);

}  // namespace hinflow::control
