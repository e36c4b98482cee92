#pragma once
// hinflow::control — fixed-order H-infinity descent (fixed_order.cpp).
#include <functional>
#include <vector>

#include "hinflow/control/statespace.hpp"

namespace hinflow::control {

// refine_controller(P, nmeas, ncon, K, options)
//   Purpose   Lower the closed-loop H-infinity norm of F_l(P, K) over the parameters of a
//             fixed-order controller K (all of A_K, B_K, C_K, D_K), from a stabilising start
//             (e.g. a reduced controller): the fixed-order counterpart of the full synthesis.
//   Method    Nonsmooth minimax descent on the true peak (fixed_order.cpp). The objective is
//             f(K) = max_w sigma_max(F_l(P, K)(jw)): every local maximum of a log grid within
//             active_fraction of the largest is located by golden-section search (P(jw) off the
//             grid through a Hessenberg form of A), with the gradient of sigma_max there (first-
//             order LFT perturbation: dT = P12 (I - K P22)^{-1} dK (I - P22 K)^{-1} P21). The step
//             solves  min_d max_q (sigma_q + g_q' d) + d' H^{-1} d / 2  (an SQP step for the
//             minimax, through its dual QP on the simplex), with H a BFGS approximation on the
//             Lagrangian started from the inverse Gauss-Newton metric of the closed loop
//             (sum over the grid of |d T / d params|^2: a step is measured by what it does to
//             the loop, which matters because a reduced controller's entries range over many
//             orders of magnitude in sensitivity). Every accepted step keeps the closed loop
//             stable and lowers f. A round ends at a local minimum or after `iterations`; the
//             next one restarts (new scaling and metric) from the best controller verified with
//             AB13DD, whose peak joins the grid if the grid missed it. The result is never worse
//             than the start.
//   References Burke, Henrion, Lewis & Overton, "HIFOO", IFAC 2006 (fixed-order H-infinity
//             design by nonsmooth optimisation); Apkarian & Noll, IEEE TAC 51(1), 2006
//             (nonsmooth H-infinity synthesis, active frequencies); Polak, Optimization (1997),
//             ch. 2 (SQP for minimax).
struct RefineOptions {
  int rounds = 6;            ///< restarts (each from the best verified controller)
  int iterations = 80;       ///< descent iterations per round
  int grid_points = 400;     ///< log-spaced frequencies over [omega_lo, omega_hi]
  double omega_lo = 1e-4, omega_hi = 1e2;
  std::vector<double> extra_omega;  ///< frequencies added to the grid (e.g. a band of interest)
  double active_fraction = 0.1;     ///< local maxima within this fraction of the peak enter the step
  double metric_floor = 1e-6;       ///< metric regularisation, relative to its mean eigenvalue
  /// Called after every iteration with (iterations done or skipped, rounds * iterations); a round
  /// that ends early counts its remaining iterations as done.
  std::function<void(long, long)> progress;
};
struct RefineResult {
  StateSpace controller;
  double gamma_start = 0, gamma = 0;  ///< verified closed-loop norms (AB13DD) before and after
  int evaluations = 0;                ///< peak searches (each: the grid plus the local maxima)
};
RefineResult refine_controller(const StateSpace& p, int nmeas, int ncon, const StateSpace& k,
                               const RefineOptions& options = {});

// refine_controller(plants, nmeas, ncon, K, options)
//   Purpose   The multi-model form (MATLAB's hinfstruct over an array of plants): one fixed-order
//             controller that lowers the worst closed-loop H-infinity norm over a set of
//             generalised plants with the same nmeas, ncon (e.g. one plant per Reynolds number).
//   Method    The descent above on f(K) = max_p max_w sigma_max(F_l(P_p, K)(jw)): the active set
//             is every plant's near-top peaks relative to the worst plant's, the metric the mean
//             of the plants' metrics, a step is accepted only if every loop stays stable, and
//             each round is verified on every plant with AB13DD. With one plant it is the
//             single-plant descent, step for step.
//   Errors    InputError for no plant, sizes that do not match, or a start that does not
//             stabilise every plant.
struct MultiRefineResult {
  StateSpace controller;
  std::vector<double> gamma_start, gamma;  ///< verified closed-loop norm on each plant, before and after
  double worst_start = 0, worst = 0;       ///< their maxima (the objective)
  int evaluations = 0;
};
MultiRefineResult refine_controller(const std::vector<StateSpace>& plants, int nmeas, int ncon, const StateSpace& k,
                                    const RefineOptions& options = {});

}  // namespace hinflow::control
