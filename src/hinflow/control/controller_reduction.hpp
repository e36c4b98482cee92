#pragma once
// hinflow::control — closed-loop-aware controller order reduction.
//
// Unweighted reduction of a controller (hankel_reduction, balanced_truncation in reduce.hpp)
// bounds ||K - K_r||, which says little about the closed loop: for an H-infinity design the
// error matters only as it reaches the performance outputs, through the loop the controller
// sits in. Both methods here weight the error by that loop; every result is meant to be
// verified by the caller on the closed loop (lft + hinf_norm).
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
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "hinflow/control/statespace.hpp"

namespace hinflow::control {

// refine_controller(P, nmeas, ncon, K, options)
//   Purpose   Lower the closed-loop H-infinity norm of F_l(P, K) over the parameters of a
//             fixed-order controller K (all of A_K, B_K, C_K, D_K), from a stabilising start
//             (e.g. a reduced controller): the fixed-order counterpart of the full synthesis.
//   Method    Quasi-Newton (L-BFGS, backtracking line search) on the soft maximum
//               f = (1/beta) log sum_q exp(beta sigma_max(F_l(P, K)(j w_q)))
//             over a frequency grid, with the exact gradient of sigma_max (first-order LFT
//             perturbation: dT = P12 (I - K P22)^{-1} dK (I - P22 K)^{-1} P21, dK from dA, dB,
//             dC, dD). Every accepted step keeps the closed loop stable (poles checked). After
//             each round the true peak (AB13DD) is added to the grid and beta raised; the result
//             is the best verified iterate, never worse than the start.
//   References Burke, Henrion, Lewis & Overton, "HIFOO", IFAC 2006 (fixed-order H-infinity
//             design by nonsmooth optimisation); Apkarian & Noll, IEEE TAC 51(1), 2006.
struct RefineOptions {
  int rounds = 4;            ///< grid refinements (true peak added each round)
  int iterations = 150;      ///< L-BFGS iterations per round
  int grid_points = 300;     ///< initial log-spaced frequencies over [omega_lo, omega_hi]
  double omega_lo = 1e-4, omega_hi = 1e2;
  std::vector<double> extra_omega;  ///< frequencies added to the grid (e.g. a band of interest)
  double beta = 200;         ///< soft-max sharpness relative to the current norm (beta / gamma)
};
struct RefineResult {
  StateSpace controller;
  double gamma_start = 0, gamma = 0;  ///< verified closed-loop norms (AB13DD) before and after
  int evaluations = 0;
};
RefineResult refine_controller(const StateSpace& p, int nmeas, int ncon, const StateSpace& k,
                               const RefineOptions& options = {});

struct ControllerReduction {
  StateSpace controller;             ///< reduced controller
  Eigen::VectorXd weighted_hsv;      ///< frequency-weighted Hankel singular values of the stable part
  int unstable_order = 0;            ///< states of K kept exactly (unstable part)
  std::string method;
};

/// The Gramians do not depend on the order: compute() once, then reduce() at any order (cheap).
class ClosedLoopReduction {
 public:
  ClosedLoopReduction() = default;
  ClosedLoopReduction(const StateSpace& p, int nmeas, int ncon, const StateSpace& k) { compute(p, nmeas, ncon, k); }
  ClosedLoopReduction& compute(const StateSpace& p, int nmeas, int ncon, const StateSpace& k);
  /// Reduced controller of the given total order (at least the unstable order).
  ControllerReduction reduce(int order) const;
  const Eigen::VectorXd& weighted_hsv() const { return hsv_; }
  int unstable_order() const { return unstable_.states(); }

 private:
  StateSpace stable_, unstable_;
  Eigen::MatrixXd R_, L_, U_, V_;
  Eigen::VectorXd hsv_;
};

ControllerReduction closed_loop_reduction(const StateSpace& p, int nmeas, int ncon, const StateSpace& k, int order);
ControllerReduction sb16ad_reduction(const StateSpace& g, const StateSpace& k, int order, char weight = 'P');

}  // namespace hinflow::control
