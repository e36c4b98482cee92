#pragma once
// hinflow::control — H-infinity output-feedback synthesis (continuous time).
//
// Plant convention (same as lft() in interconnect.hpp):
//        | A  | B1  B2  |     inputs  [w; u], u = the LAST ncon inputs (controls)
//    P = |----|---------|     outputs [z; y], y = the LAST nmeas outputs (measurements)
//        | C1 | D11 D12 |     controller u = K y; closed loop F_l(P, K): w -> z.
//        | C2 | D21 D22 |
//
// hinf_synthesis
//   Purpose   A gamma-optimal central controller: the smallest gamma (to the relative
//             tolerance options.gamma_tolerance) for which SLICOT SB10FD returns a
//             controller that PASSES VERIFICATION, namely
//               (i)  closed-loop poles strictly stable: every pole has
//                    Re < -stability_margin * max(1, |pole|);
//               (ii) ||F_l(P, K)||_inf recomputed with AB13DD on the ORIGINAL plant is
//                    <= gamma * (1 + norm_slack).
//             SB10FD can return INFO = 0 just below the optimum with an unstable or
//             norm-violating closed loop; such gammas are rejected (treated as infeasible).
//   Arguments p: generalised plant; nmeas, ncon: sizes of y and u; options below.
//   Result    HinfResult: controller (n states), gamma (the best verified upper bound on
//             the optimum), gamma_lower (largest gamma rejected; the optimum lies in
//             (gamma_lower, gamma] up to the verification tolerances), closed_loop,
//             closed_loop_norm (AB13DD, <= gamma), closed_loop_stable, iterations.
//   Errors    InputError naming the violated assumption:
//               "D12 does not have full column rank", "D21 does not have full row rank",
//               "(A, B2) is not stabilisable", "(C2, A) is not detectable",
//               "(A, B2, C1, D12) has a zero on the imaginary axis",
//               "(A, B1, C2, D21) has a zero on the imaginary axis", bad sizes;
//             NumericalError: "no stabilising controller for any gamma <= gamma_max".
//   Method    Assumptions are checked first (SVD ranks; PBH tests on A; the pencil
//             zeros as unobservable/uncontrollable modes of the projected pairs, see
//             hinf.cpp). Scaling: the plant's (A, B, C) are balanced with SLICOT
//             TB01ID (a state similarity; the controller's transfer function is
//             unaffected) before SB10FD; general D12/D21 are normalised inside SB10FD
//             (SB10PD: QR/SVD transformations Tu, Ty); verification always uses the
//             unscaled plant. The gamma search is a bracketed geometric bisection:
//             every verified gamma lowers the upper end to the achieved closed-loop
//             norm (the controller found at gamma attains ||T_zw|| <= gamma, often much
//             less), every rejected gamma raises the lower end (and a controller
//             rejected only by (ii) — stable loop, norm N > gamma — is kept as a
//             verified design at the level N(1 + 2 norm_tolerance) when that lowers
//             the upper end). Probes sit at lo (hi/lo)^probe_fraction; it stops when
//             gamma_hi / gamma_lo - 1 <= gamma_tolerance. All loops are bounded by
//             options.max_iterations.
//   References Glover & Doyle, Systems & Control Letters 11 (1988) 167-172; SLICOT
//             SB10FD/SB10PD/SB10QD/SB10RD. Paper: section IV (gamma = 0.945 for the
//             channel plant of order 142).
//
// hinf_controller
//   Purpose   The verified central controller at ONE gamma (suboptimal design).
//   Result    HinfAttempt{feasible, reason, ...}. feasible == false when SB10FD fails
//             (info 6/7/8/9) or verification (i)/(ii) fails; `reason` says which.
//   Errors    as hinf_synthesis for violated assumptions (checked every call).
#include <string>

#include <Eigen/Dense>

#include "hinflow/control/interconnect.hpp"  // kStabilityMargin
#include "hinflow/control/statespace.hpp"

namespace hinflow::control {

struct HinfOptions {
  double gamma_tolerance = 1e-4;   ///< relative: stop when gamma_hi/gamma_lo - 1 <= tol
  double gamma_max = 1e8;          ///< no verified controller at gamma_max -> InputError
  double gamma_initial = 0.0;      ///< first probe (0: gamma_max)
  int max_iterations = 200;        ///< bound on SB10FD calls
  double stability_margin = kStabilityMargin;  ///< every closed-loop pole: Re < -margin * max(1, |pole|)
  double norm_slack = 1e-6;        ///< accept when ||T_zw||_inf <= gamma * (1 + slack)
  double norm_tolerance = 1e-7;    ///< AB13DD relative accuracy; accept when ||T||(1+2 tol) <= gamma(1+slack)
  bool balance = true;             ///< TB01ID scaling of (A, B, C) before SB10FD
  bool check_assumptions = true;   ///< run the assumption checks (InputError on violation)
  double rank_tolerance = 1.4901161193847656e-08;  ///< relative rank tolerance (sqrt(eps))
  bool use_norm_bound = true;      ///< lower gamma_hi to the achieved closed-loop norm
  /// Next probe at lo * (hi/lo)^probe_fraction (0.5: geometric bisection). A rejected
  /// gamma costs one SB10FD call, an accepted one SB10FD + poles + AB13DD (about 4x
  /// more at order 142), so probing nearer the lower end lowers the expected cost.
  double probe_fraction = 0.35;
  /// false (default): every accepted gamma passes (i) and (ii). true: intermediate
  /// gammas of the search are accepted on (i) alone and only the final candidate is
  /// checked with AB13DD; if it fails, its gamma is rejected and the search resumes
  /// from the last fully verified controller. The result is verified either way.
  /// Not recommended: near the optimum SB10FD often returns STABLE loops whose norm is
  /// far above gamma, so deferred checks fail and restart (bench_synth, order 142:
  /// 54 SB10FD calls deferred vs 15 strict).
  bool defer_norm_check = false;
};

struct HinfAttempt {
  bool feasible = false;
  std::string reason;              ///< empty when feasible, else why gamma was rejected
  int sb10fd_info = 0;
  bool norm_verified = false;      ///< (ii) was checked and passed
  double gamma = 0.0;
  StateSpace controller;
  StateSpace closed_loop;
  double closed_loop_norm = 0.0;   ///< AB13DD on F_l(P, K) (0 when not computed)
  double peak_frequency = 0.0;
  double closed_loop_abscissa = 0.0;
  Eigen::Vector4d rcond = Eigen::Vector4d::Zero();
};

struct HinfResult {
  StateSpace controller;
  double gamma = 0.0;              ///< verified upper bound on the optimal gamma
  double gamma_lower = 0.0;        ///< largest rejected gamma (0 if none was rejected)
  StateSpace closed_loop;          ///< F_l(P, K) on the original plant, states [x; xK]
  double closed_loop_norm = 0.0;   ///< ||F_l(P, K)||_inf (AB13DD), <= gamma (1 + slack)
  double peak_frequency = 0.0;     ///< where the closed-loop gain peaks
  bool closed_loop_stable = false;
  double closed_loop_abscissa = 0.0;
  int iterations = 0;              ///< SB10FD calls
  int norm_evaluations = 0;        ///< AB13DD calls
  Eigen::Vector4d rcond = Eigen::Vector4d::Zero();  ///< SB10FD RCOND of the accepted design
};

HinfResult hinf_synthesis(const StateSpace& p, int nmeas, int ncon, const HinfOptions& options = {});
HinfAttempt hinf_controller(const StateSpace& p, int nmeas, int ncon, double gamma, const HinfOptions& options = {});

/// Throws InputError naming the first violated standard assumption (see above).
void check_hinf_assumptions(const StateSpace& p, int nmeas, int ncon, const HinfOptions& options = {});

}  // namespace hinflow::control
