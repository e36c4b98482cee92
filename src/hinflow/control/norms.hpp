#pragma once
// hinflow::control — system norms.
//
// hinf_norm
//   Purpose   The peak gain sup_w sigma_max(G(jw)) of a continuous-time model, its
//             frequency, and whether G is stable (then this is the H-infinity norm;
//             for an unstable G it is the L-infinity norm and the H-infinity norm is
//             infinite — check `stable`).
//   Arguments g: any StateSpace; options.tolerance: relative accuracy passed to AB13DD.
//   Errors    std::runtime_error when AB13DD fails (INFO > 0: QR/SVD non-convergence
//             or too small tolerance). A pole on the imaginary axis gives norm = +inf.
//   Method    SLICOT AB13DD (Bruinsma & Steinbuch 1990, structure-exploiting
//             Hamiltonian eigenvalues), with equilibration (EQUIL='S').
//   References Bruinsma & Steinbuch, Systems & Control Letters 14 (1990) 287-293.
//             Paper: the closed-loop bound ||F_l(P, K)||_inf < gamma of section IV.
//
// linf_norm_bisection
//   Purpose   An independent reference for tests, written with Eigen only: the
//             Hamiltonian-eigenvalue gamma iteration of Boyd, Balakrishnan & Kabamba
//             (1989) / Boyd & Balakrishnan (1990): at gamma = lo (1 + rel_tol) the
//             imaginary-axis eigenvalues of H(gamma) give the crossing frequencies;
//             sigma_max(G(jw)) at them and at their midpoints raises lo (always an
//             attained gain); no crossing above lo (1 + rel_tol) ends the iteration.
//   Result    norm to relative accuracy `rel_tol` (default 1e-8), peak frequency.
//
// h2_norm
//   Purpose   sqrt(trace(C P C^T)) with A P + P A^T + B B^T = 0 for a stable G with
//             D = 0. Errors: InputError for an unstable G or D != 0 (infinite norm).
//   Method    Bartels–Stewart via Eigen's real Schur form (dense, O(n^3)).
#include "hinflow/control/interconnect.hpp"  // kStabilityMargin
#include "hinflow/control/statespace.hpp"

namespace hinflow::control {

struct HinfNormOptions {
  double tolerance = 1e-10;  ///< AB13DD TOL (relative accuracy of the norm), 0 <= tol < 1
  double peak_frequency_guess = -1.0;  ///< warm start for AB13DD (< 0: none)
};

struct HinfNormResult {
  double norm = 0.0;            ///< sup_w sigma_max(G(jw)); +inf with a pole on the axis
  double peak_frequency = 0.0;  ///< w at the peak (rad/time); +inf for a peak at infinity
  bool stable = false;          ///< all poles strictly in the left half-plane
};

HinfNormResult hinf_norm(const StateSpace& g, const HinfNormOptions& options = {});

struct BisectionNormResult {
  double norm = 0.0;
  double peak_frequency = 0.0;
  int iterations = 0;
};
BisectionNormResult linf_norm_bisection(const StateSpace& g, double rel_tol = 1e-8);

/// ||F_l(P, K)||_inf (hinf_norm of lft(P, K, nmeas, ncon)) when every closed-loop pole has
/// Re < -margin, +inf otherwise; peak_frequency (if given) receives where the gain peaks.
double closed_loop_hinf_norm(const StateSpace& p, const StateSpace& k, int nmeas, int ncon,
                             double margin = kStabilityMargin,
                        double* peak_frequency = nullptr);

/// Largest singular value of G(j w).
double sigma_max(const StateSpace& g, double omega);

double h2_norm(const StateSpace& g);

}  // namespace hinflow::control
