#pragma once
// hinflow::control — state-space algebra: interconnections, poles, PBH tests, minimal
// realisations, and the mixed-sensitivity generalised plant.
//
// Conventions (python-control vocabulary, continuous time, no channel knowledge)
//   series(G1, G2)        = G2 * G1   (G1's outputs drive G2's inputs); states [x1; x2].
//   parallel(G1, G2)      = G1 + G2;  states [x1; x2].
//   append(G1, G2, ...)   = blockdiag(G1, G2, ...): inputs and outputs stacked in order.
//   feedback(G, H, sign)  : u = r + sign * H(y), y = G(u); returns r -> y, states [xG; xH].
//                           sign = -1 is negative feedback (python-control's default).
//   lft(P, K, nmeas, ncon): lower LFT F_l(P, K). P's inputs are [w; u] with u the LAST
//                           ncon inputs, its outputs [z; y] with y the LAST nmeas outputs;
//                           u = K y. Returns w -> z with states [xP; xK].
//   mixed_sensitivity_plant(G, WS, WU, WT): MATLAB/python-control `augw`:
//       inputs [w; u], outputs [WS e; WU u; WT G u; e] with e = w - G u.
//       A weight with no inputs and no outputs (StateSpace{}) is left out.
// Errors
//   InputError when sizes do not conform (names the operation) or when an algebraic
//   loop is ill-posed (I - D22 DK singular to working precision).
#include <complex>
#include <limits>
#include <vector>

#include <Eigen/Dense>

#include "hinflow/control/statespace.hpp"

namespace hinflow::control {

/// G2 * G1 (G1 first).
StateSpace series(const StateSpace& g1, const StateSpace& g2);
/// G1 + G2.
StateSpace parallel(const StateSpace& g1, const StateSpace& g2);
/// Block-diagonal composition (inputs and outputs stacked).
StateSpace append(const StateSpace& g1, const StateSpace& g2);
StateSpace append(const std::vector<StateSpace>& gs);
/// Closed loop r -> y of y = G u, u = r + sign * H y (sign = -1: negative feedback).
StateSpace feedback(const StateSpace& g, const StateSpace& h, double sign = -1.0);
/// Lower linear fractional transformation F_l(P, K): u = K y, see header comment.
StateSpace lft(const StateSpace& p, const StateSpace& k, int nmeas, int ncon);
/// Mixed-sensitivity generalised plant (augw). Pass StateSpace{} for an absent weight.
StateSpace mixed_sensitivity_plant(const StateSpace& g, const StateSpace& ws, const StateSpace& wu,
                                   const StateSpace& wt);

/// Eigenvalues of A.
Eigen::VectorXcd poles(const StateSpace& g);
/// max Re(poles); -inf for a static gain.
double spectral_abscissa(const StateSpace& g);
/// The stability margin of every closed-loop check: a loop counts as stable when every pole has
/// Re < -kStabilityMargin. Eigenvalue round-off of the loops here (up to ~300 states, |A| ~ 1e3)
/// is ~1e-12; a pole closer to the axis than 1e-9 is no stability a design can rely on.
inline constexpr double kStabilityMargin = 1e-9;
/// True when every pole has Re < -margin (margin >= 0).
bool is_stable(const StateSpace& g, double margin = kStabilityMargin);

/// PBH test. Eigenvalues lambda of A with re_min <= Re(lambda) <= re_max for which
/// sigma_min([A - lambda I, B]) <= rank_tol * max(1, ||[A B]||_F) (uncontrollable modes).
Eigen::VectorXcd uncontrollable_modes(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double re_min,
                                      double rank_tol = 1e-10,
                                      double re_max = std::numeric_limits<double>::infinity());
/// (A, B) stabilisable: no uncontrollable mode with Re >= -stability_margin.
bool is_stabilizable(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double stability_margin = 0.0,
                     double rank_tol = 1e-10);
/// (C, A) detectable (dual of is_stabilizable).
bool is_detectable(const Eigen::MatrixXd& c, const Eigen::MatrixXd& a, double stability_margin = 0.0,
                   double rank_tol = 1e-10);

/// Minimal realisation by SLICOT TB01PD (removes uncontrollable and unobservable
/// states; tol <= 0 selects SLICOT's default rank tolerance). InputError if TB01PD fails.
StateSpace minreal(const StateSpace& g, double tol = 0.0);

/// A similarity transform x = T z: returns (T^{-1} A T, T^{-1} B, C T, D).
StateSpace similarity(const StateSpace& g, const Eigen::MatrixXd& t);

}  // namespace hinflow::control
