#pragma once
// hinflow::control — closed-loop-aware controller order reduction.
//
// Unweighted reduction of a controller (hankel_reduction, balanced_truncation in reduce.hpp)
// bounds ||K - K_r||, which says little about the closed loop: for an H-infinity design the
// error matters only as it reaches the performance outputs, through the loop the controller
// sits in. The methods here weight the error by that loop (closed_loop_reduction, to first
// order), by the parametrisation of all controllers that keep a level (PerformanceReduction,
// exactly) or by SLICOT's stability weights (sb16ad_reduction); every result is meant to be
// verified by the caller on the closed loop (lft + hinf_norm; PerformanceLadder does).
//
// closed_loop_reduction(P, nmeas, ncon, K, order)
//   Purpose   Reduce K so that the closed-loop H-infinity performance of F_l(P, K) is kept.
//   Method    First-order effect of a controller error dK on the closed loop (positive feedback
//             u = K y, as lft()):  F_l(P, K + dK) - F_l(P, K) = V dK W + O(dK^2), with
//               V = P12 (I - K P22)^{-1}   (z <- an input added at u, closed loop),
//               W = (I - P22 K)^{-1} P21   (y <- w, closed loop),
//             both stable when K stabilises P. Enns' frequency-weighted balanced truncation of
//             the stable part of K with the input weight W and the output weight V: the
//             controllability Gramian of K driven by W, the observability Gramian of V after K,
//             their K-blocks balanced (square root method) and truncated; the feedthrough D_K is
//             kept, so the reduced loop keeps the high-frequency behaviour of the full one (no
//             peak at infinity). An unstable part of K (TB01KD split) is kept exactly. This is
//             the performance-preserving weighting of Goddard & Glover, to first order, built from
//             the whole generalised plant rather than from P22 alone.
//   Errors    InputError: sizes, K does not stabilise P, order out of range.
//   References Enns, IEEE CDC 1984; Goddard & Glover, IEEE TAC 43(7), 1998; Anderson & Liu,
//             IEEE TAC 34(8), 1989; Zhou, Doyle & Glover, Robust and Optimal Control, ch. 19.
//
// sb16ad_reduction(G, K, order, weight)
//   Purpose   SLICOT SB16AD: frequency-weighted balancing-related controller reduction with the
//             stability (and performance) enforcing weights built from the open-loop plant G =
//             P22 alone: 'O' V = (I - G K)^{-1} G, 'I' W = (I - G K)^{-1} G, 'P' both
//             V = (I - G K)^{-1} G, W = (I - G K)^{-1}. Stability-enhanced Gramians (JOBC = JOBO =
//             'E'), square-root B&T; feedthrough kept.
//   Errors    InputError naming the SLICOT INFO code.
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "hinflow/control/fixed_order.hpp"  // refine_controller, used with the reductions below
#include "hinflow/control/statespace.hpp"

namespace hinflow::control {

struct ControllerReduction {
  StateSpace controller;             ///< reduced controller
  Eigen::VectorXd weighted_hsv;      ///< frequency-weighted Hankel singular values of the stable part
  int unstable_order = 0;            ///< states of K kept exactly (unstable part)
  std::string method;
};

/// Enns' frequency-weighted balanced truncation of a controller K between an input weight Wi
/// (K driven by Wi) and an output weight Wo (Wo after K), both stable: the K-blocks of the
/// controllability Gramian of K Wi and the observability Gramian of Wo K, balanced by the square
/// root method and truncated. The unstable part of K (TB01KD split) is kept exactly, the
/// feedthrough D_K too. The Gramians do not depend on the order: compute() once, then
/// reduce() at any order (cheap). The mechanism of both closed-loop-aware methods below.
class WeightedTruncation {
 public:
  WeightedTruncation& compute(const StateSpace& k, const StateSpace& wi, const StateSpace& wo);
  /// Reduced controller of the given total order (at least the unstable order).
  ControllerReduction reduce(int order, const std::string& method) const;
  const Eigen::VectorXd& weighted_hsv() const { return hsv_; }
  int unstable_order() const { return unstable_.states(); }

 private:
  StateSpace stable_, unstable_;
  Eigen::MatrixXd R_, L_, U_, V_;
  Eigen::VectorXd hsv_;
};

/// closed_loop_reduction's weights (Wi = W, Wo = V above), computed once.
class ClosedLoopReduction {
 public:
  ClosedLoopReduction() = default;
  ClosedLoopReduction(const StateSpace& p, int nmeas, int ncon, const StateSpace& k) { compute(p, nmeas, ncon, k); }
  ClosedLoopReduction& compute(const StateSpace& p, int nmeas, int ncon, const StateSpace& k);
  ControllerReduction reduce(int order) const { return truncation_.reduce(order, "closed_loop"); }
  const Eigen::VectorXd& weighted_hsv() const { return truncation_.weighted_hsv(); }
  int unstable_order() const { return truncation_.unstable_order(); }

 private:
  WeightedTruncation truncation_;
};

ControllerReduction closed_loop_reduction(const StateSpace& p, int nmeas, int ncon, const StateSpace& k, int order);

// hinf_parametrisation(P, nmeas, ncon, gamma)
//   Purpose   Every controller with ||F_l(P, K)||_inf < gamma: K = F_l(M, Q) = lft(M, Q, nmeas, ncon)
//             for a stable Q (ncon x nmeas) with ||Q||_inf < gamma; Q = 0 gives the central
//             controller (SB10FD's at the same gamma). M has inputs [y; v2] (nmeas + ncon) and
//             outputs [u; v1] (ncon + nmeas) and the plant's own units (scalings and D22 folded in).
//   Method    Normalise D12' D12 = I and D21 D21' = I by u = Su u~, y~ = Sy y (Su, Sy the inverse
//             square roots); with D11 = D22 = 0 but no orthogonality (D12' C1, B1 D21' kept), the
//             stabilising Riccati solutions X, Y >= 0 of
//               X: (A - B2 D12' C1)' X + X (A - B2 D12' C1) - X (B2 B2' - B1 B1'/g^2) X + C1' (I - D12 D12') C1 = 0
//               Y: the dual, (A - B1 D21' C2), C2' C2 - C1' C1/g^2, B1 (I - D21' D21) B1'
//             with rho(X Y) < g^2; F = -(D12' C1 + B2' X), L = -(B1 D21' + Y C2'),
//             Z = (I - Y X/g^2)^{-1}, C2h = C2 + D21 B1' X/g^2, B2h = Z (B2 + Y C1' D12/g^2),
//               M = [ A + B1 B1' X/g^2 + B2 F + Z L C2h | -Z L   B2h ]
//                   [ F                                |  0     I   ]
//                   [ -C2h                             |  I     0   ],
//             then D22 folded back in (y~ = y - D22 u) and the scalings undone. D11 is set to
//             zero: M parametrises the controllers of P0 = P with D11 = 0. Since D11 enters the
//             closed loop only additively, F_l(P, K) = F_l(P0, K) + D11, a controller from M has
//             ||F_l(P, K)|| < gamma + sigma_max(D11) (PerformanceReduction uses this).
//   Errors    InputError: sizes, D12 / D21 not of full rank; NumericalError: no stabilising
//             X or Y >= 0, or rho(X Y) >= g^2 (gamma at or below the optimum) — the message
//             says which.
//   References Glover & Doyle, Systems & Control Letters 11 (1988); Zhou, Doyle & Glover,
//             Robust and Optimal Control (1996), ch. 16-17 (all suboptimal controllers).
struct HinfParametrisation {
  StateSpace M;        ///< inputs [y; v2], outputs [u; v1]
  StateSpace central;  ///< F_l(M, 0)
  double gamma = 0;
  double rho_xy = 0;   ///< spectral radius of X Y / gamma^2 (< 1)
};
HinfParametrisation hinf_parametrisation(const StateSpace& p, int nmeas, int ncon, double gamma);

// PerformanceReduction(P, nmeas, ncon, gamma_p)
//   Purpose   A reduced controller that keeps ||F_l(P, K_r)||_inf < gamma_p: reduce the central
//             controller K0 of the gamma_p-parametrisation so that the Q it corresponds to stays
//             inside the admissible ball. InputError when gamma_p <= sigma_max(D11) or gamma_0 is
//             at or below P0's optimum.
//   Method    The parametrisation of P0 (D11 = 0) at gamma_0 = gamma_p - sigma_max(D11), so that
//             every controller it holds keeps the true loop below gamma_p (see above).
//             K_r = F_l(M, Q_r) exactly when Q_r = D (I + M22 D)^{-1} with
//             D = M12^{-1} (K_r - K0) M21^{-1}; ||Q_r||_inf < gamma_p (and Q_r stable) keeps
//             the closed loop below gamma_p. So the error K_r - K0 is weighted by the output
//             weight Wo = M12^{-1} and the input weight Wi = M21^{-1} (both stable: their state
//             matrices are A + B1 B1' X/g^2 + Z L C2h and A + B1 B1' X/g^2 + B2 F) and
//             WeightedTruncation reduces K0. Unlike closed_loop_reduction's first-order weights,
//             these see how much of the ball a direction has left: the slack gamma_p - gamma_opt
//             is what the reduction may spend. gamma_p is a choice (the caller's rule; the
//             design takes the best of a ladder above the full-order gamma).
//   References Goddard & Glover, "Controller approximation: approaches for preserving
//             H-infinity performance", IEEE TAC 43(7), 1998; Zhou, Doyle & Glover, ch. 19.
class PerformanceReduction {
 public:
  PerformanceReduction(const StateSpace& p, int nmeas, int ncon, double gamma_p);
  ControllerReduction reduce(int order) const { return truncation_.reduce(order, "performance"); }
  const HinfParametrisation& parametrisation() const { return par_; }
  const Eigen::VectorXd& weighted_hsv() const { return truncation_.weighted_hsv(); }

 private:
  HinfParametrisation par_;
  WeightedTruncation truncation_;
};

// PerformanceLadder(P, nmeas, ncon, gamma_ref, levels)
//   Purpose   The rule that picks gamma_p for PerformanceReduction: one parametrisation at each
//             gamma_p = level * gamma_ref (gamma_ref: the full-order controller's verified gamma;
//             levels > 1), and at each order the reduced controller whose closed loop, verified
//             with AB13DD, has the smallest gamma. A level at or below the optimum has no
//             parametrisation; it is reported, not used. Built once, best() at any order.
struct PerformanceChoice {
  StateSpace controller;
  double gamma_p = 0;
  double gamma = 0;  ///< verified closed-loop gamma of the controller kept (+inf: unstable loop)
  /// every level's gamma_p with the verified gamma it gave (+inf: unstable loop; NaN: none)
  std::vector<std::pair<double, double>> levels;
};
class PerformanceLadder {
 public:
  PerformanceLadder(const StateSpace& p, int nmeas, int ncon, double gamma_ref, const std::vector<double>& levels);
  /// InputError when no level has a parametrisation (with the first level's reason).
  PerformanceChoice best(int order) const;

 private:
  struct Level {
    double gamma_p = 0;
    std::shared_ptr<const PerformanceReduction> reduction;  ///< null: none at this level
    std::string error;
  };
  StateSpace p_;
  int nmeas_ = 0, ncon_ = 0;
  std::vector<Level> levels_;
};
ControllerReduction sb16ad_reduction(const StateSpace& g, const StateSpace& k, int order, char weight = 'P');

}  // namespace hinflow::control
