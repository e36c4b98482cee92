#pragma once
// hinflow::control — model reduction.
//
// hankel_reduction(G, order)
//   Purpose   Glover's optimal Hankel-norm approximation of order `order`. An unstable
//             G is split additively into its stable part G_s (poles Re < -sqrt(eps))
//             and antistable part G_u; G_u is kept exactly, G_s is approximated to
//             order (order - nu), nu = order of G_u.
//   Arguments G: any StateSpace without poles on the imaginary axis; order: total
//             order of the result, nu <= order <= n.
//   Result    ReductionResult: model (order may come out lower than asked when G_s
//             is not minimal or sigma_r has multiplicity > 1 — SLICOT's rule),
//             hankel_singular_values of G_s (decreasing), error_bound =
//             2 * sum_{i > r_s} sigma_i and error_lower_bound = sigma_{r_s + 1}, with
//             r_s = model order - nu:
//               error_lower_bound <= ||G - G_r||_inf <= error_bound.
//   Errors    InputError: order < 0 or > n, order < nu, poles on/too near the
//             imaginary axis (AB09ED INFO = 3), other SLICOT failures.
//   Method    SLICOT AB09ED (ALPHA = 0, EQUIL = 'S', ORDSEL = 'F'): stable/antistable
//             split by ordered Schur form, square-root balancing, Glover's all-pass
//             construction, stable projection.
//   References Glover, Int. J. Control 39 (1984) 1115-1193. Paper: section IV, the
//             controller reduced from order 142 to 32 (and 24) by Hankel-norm
//             approximation.
//
// balanced_truncation(G, order)
//   Purpose   Square-root balanced truncation of the stable part (unstable part kept).
//   Result    as above, error_bound = 2 * sum_{i > r_s} sigma_i, error_lower_bound =
//             sigma_{r_s + 1} (valid lower bound for any order-r_s approximant).
//   Method    SLICOT AB09MD (JOB = 'B', ALPHA = 0, EQUIL = 'S').
//   References Moore (1981); Tombs & Postlethwaite, Int. J. Control 46 (1987).
#include <Eigen/Dense>

#include "hinflow/control/statespace.hpp"

namespace hinflow::control {

struct ReductionResult {
  StateSpace model;
  Eigen::VectorXd hankel_singular_values;  ///< of the stable part, decreasing
  int unstable_order = 0;                   ///< nu, kept exactly
  double error_bound = 0.0;                 ///< ||G - G_r||_inf <= error_bound
  double error_lower_bound = 0.0;           ///< sigma_{r_s+1} <= ||G - G_r||_inf
};

ReductionResult hankel_reduction(const StateSpace& g, int order);
ReductionResult balanced_truncation(const StateSpace& g, int order);

}  // namespace hinflow::control
