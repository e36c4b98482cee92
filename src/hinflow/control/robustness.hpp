#pragma once
// hinflow::control — robustness margins: the generalised stability margin and the nu-gap.
//
// stability_margin(P, K)
//   Purpose   b(P, K) = || [P; I] (I - K P)^{-1} [-K, I] ||_inf^{-1} for the positive-feedback loop
//             u = K y, y = P u (Vinnicombe); 0 when K does not stabilise P.
//   Method    The closed loop of the augmented plant (AB13DD on its state space).
//   References G. Vinnicombe, "Uncertainty and Feedback", Imperial College Press, 2001, ch. 3.
//
// nu_gap(P1, data)
//   Purpose   The nu-gap between a model P1 and a second plant given by frequency data P2(j w):
//             delta_nu = sup_w kappa(P1(j w), P2(j w)), kappa the pointwise chordal distance
//               kappa = sigma_max( (I + P2 P2^*)^{-1/2} (P2 - P1) (I + P1^* P1)^{-1/2} ),
//             provided the winding-number condition holds: det(I + P2^* P1)(j w) != 0 on the axis
//             and its winding number over w in (-inf, inf) is 0 (both plants stable here; the
//             data are extended to -w by conjugate symmetry). When the condition fails the gap is 1.
//             If delta_nu(P1, P2) < b(P1, K) then K stabilises P2 (Vinnicombe 2001, Thm 3.8); on data
//             this holds for the sampled frequencies, as Theorem 1 does for the model set.
//   Result    NuGap{gap, chordal_max, peak_omega, winding, winding_ok}.
//   References Vinnicombe, IEEE TAC 38(9), 1993.
#include <vector>

#include "hinflow/control/statespace.hpp"

namespace hinflow::control {

double stability_margin(const StateSpace& p, const StateSpace& k);

struct NuGap {
  double gap = 1.0;           ///< delta_nu (1 when the winding condition fails)
  double chordal_max = 0.0;   ///< sup of the pointwise chordal distance over the data
  double peak_omega = 0.0;
  int winding = 0;            ///< winding number of det(I + P2^* P1) over the doubled grid
  bool winding_ok = false;
};
NuGap nu_gap(const StateSpace& p1, const FrequencyResponse& p2);

}  // namespace hinflow::control
