#pragma once
// hinflow::control — LMI minimisation of the uncertainty scalings (end of Section II-B).
//
// With W1 = W1' Q1, W2 = Q2 W2', W3 = Q3 W3' (Q_k constant, diagonal) and
// S1 = Q1 Q1^T, S2 = Q2^T Q2, S3 = Q3^T Q3, the consistency matrix of eq. (24)
// (reading documented in validation.hpp) is affine in the diagonals of S1, S2, S3:
//   Lambda_i(S) = [[W3'^* S3 W3' + G^* W2'^* S2 W2' G, E^*], [E, W1' S1 W1'^*]],
//   E = M G - N.
// minimize_scalings solves
//   minimise  a1 trace S1 + a2 trace S2 + a3 trace S3      (over the free groups only)
//   subject to Lambda_i(S) >= 0 (every frequency), eps <= S_k(j, j) <= 1,
// with the groups marked fixed held at S_k = I (their primed weights).
//
// Well-posedness. Lambda_i(c S1, S2 / c, S3 / c) = diag(I/sqrt c, sqrt c I) Lambda_i(S) (...)
// is congruent to Lambda_i(S): the constraint set is invariant under that scaling, so
// with all three groups free the optimum of any linear cost lies on the box or the floor
// and is decided by alpha and eps, not by the data. Fixing at least one of S2, S3 removes
// the invariance; the design stage fixes S2 (performance weight) and S3 (control penalty)
// and minimises S1 alone, whose optimum is then unique and interior. ScalingResult lists
// which bounds are active, so a caller can check that neither eps nor the box decided.
#include <array>
#include <string>
#include <vector>

#include "hinflow/control/validation.hpp"

namespace hinflow::control {

struct ScalingOptions {
  double epsilon = 1e-6;            ///< lower bound on every diagonal entry of S1, S2, S3 (0 < S)
  double gap_tolerance = 1e-10;     ///< DSDP relative duality-gap tolerance
  int max_iterations = 500;         ///< DSDP iteration limit
  double binding_tolerance = 1e-6;  ///< a frequency binds when its normalised min eigenvalue is below this
  double feasibility_tolerance = 1e-9;  ///< allowed normalised min eigenvalue violation at the solution
  /// Which of S1, S2, S3 are decision variables; a fixed group stays at S = I.
  std::array<bool, 3> free = {true, true, true};
  double active_tolerance = 1e-6;   ///< a bound is active when S is within this (relative) of it
};

struct ScalingResult {
  Eigen::VectorXd S1, S2, S3;   ///< diagonals (k, k, m)
  Eigen::VectorXd Q1, Q2, Q3;   ///< diagonal scalings, Q = sqrt(S)
  double cost = 0.0;            ///< sum a_i trace S_i
  std::vector<int> binding_frequencies;           ///< indices whose normalised min eigenvalue ~ 0
  std::vector<double> normalized_min_eigenvalue;  ///< per frequency, at the solution (see validation.hpp)
  double worst_min_eigenvalue = 0.0;              ///< min over frequencies of the above
  bool converged = false;       ///< DSDP reported convergence and every constraint holds
  std::string solver_status;    ///< DSDP stop reason and solution type, in words
  int iterations = 0;
  double duality_gap = 0.0;
  /// Active bounds at the solution, e.g. "S3[2] >= eps", "S2[1] <= 1" (free groups only).
  std::vector<std::string> active_bounds;
};

/// Purpose
///   Minimise the constant diagonal scalings of the weights such that the data
///   remain consistent with the model set (22) (Theorem 1 at every frequency).
/// Arguments
///   primed  UncertaintyData whose W1, W2, W3 are the fixed weights W1', W2', W3'
///           (for which the model is not invalidated);
///   alpha   cost weights a1, a2, a3 (>= 0);  options see ScalingOptions.
/// Errors
///   InputError: data fail check(); alpha negative/non-finite; the data are
///   inconsistent even with S1 = S2 = S3 = I (names the first failing frequency
///   and its normalised min eigenvalue); epsilon not in (0, 1); no group free.
/// Method
///   Each Hermitian constraint H = Hr + i Hi becomes the real symmetric block
///   [[Hr, -Hi], [Hi, Hr]] >= 0 of size 2(m + k), diagonally (Jacobi) scaled so that
///   H(S = I) has unit diagonal; the blocks form one DSDP SDP cone (one block per
///   frequency, sparse data matrices: diagonal entries for S1, S3, a dense m x m
///   rank-one block for each entry of S2), the bounds a DSDP BCone. DSDP 5.8
///   (dual-scaling interior point) maximises -cost. The solution is clipped to
///   [eps, 1] and every constraint re-checked with Eigen.
/// References
///   Paper: Section II-B (last paragraph), eqs. (22)–(24); S. J. Benson, Y. Ye,
///   DSDP5 user guide, ANL/MCS-TM-277 (2005). The paper used minex of the LMI
///   Control Toolbox ([11]).
ScalingResult minimize_scalings(const UncertaintyData& primed, const std::array<double, 3>& alpha,
                                const ScalingOptions& options = {});

/// The data with the scaled weights W1 = W1' Q1, W2 = Q2 W2', W3 = Q3 W3' of a result.
UncertaintyData apply_scalings(const UncertaintyData& primed, const ScalingResult& scalings);

}  // namespace hinflow::control
