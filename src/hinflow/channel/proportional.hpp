#pragma once
// hinflow::channel — closed-loop eigenvalues of the linear channel model with the point-wise
// proportional law (33) of the paper.
//
// Purpose
//   The paper's proportional controller v_w(x, t) = -k du'/dy(x, -1, t) on a window [x_s, x_e]
//   (eq. (33); v = -psi_x, so the wall streamfunction is g(x) = -int v_w dx = k int tau dx, constant
//   downstream of the window when the law has a net mass flux) closed around the linear model of
//   model.hpp: instead of one actuator q l(x) (eqs. (4)-(7)), the lifting carries g(x_n) at every
//   grid point, and g is tied to the wall shear z_n = c^T X_n + f''(-1) g_n (eq. (7)) by the law.
//   The result is the descriptor system (R + s T) X = 0 of the finite channel (zero end conditions,
//   as the frequency responses use; the net flux leaves through the downstream end), whose
//   eigenvalues s are the closed-loop eigenvalues: Re s > 0 means the loop is unstable.
//   This is an independent discretisation of the problem the DNS solves (finite differences in x,
//   Galerkin in y, no fringe), used to decide whether a loss of stability seen in the DNS is physical
//   (the same eigenvalue in both, converging with resolution) or numerical.
// Arguments
//   ModelParameters: re, chebyshev_order (M), delta, lifting (the panels and data range are not used).
//   ProportionalLoopOptions: the law (k, window, zero_mass_flux) and the channel around the window.
// Method
//   Law on the window points W (trapezoidal rule, as cfd::proportional_wall): v_W = -k S tau_W with
//   S = I (net flux) or I - 1 1^T / |W| (zero net flux); g = G tau_W (G: the integration, constant
//   downstream of W). With tau_W = C_W X + f''(-1) g_W this gives g = Gamma X. The forcing of the
//   lifting (model.cpp, ChannelModel::forcing with l -> g) then adds Fr Gamma and Ft Gamma to the
//   banded R and T. All eigenvalues by LAPACK dggev (dense: sizes up to a few thousand), or those
//   nearest a real shift by shift-invert Arnoldi on (A - shift B)^{-1} B (LAPACK dgetrf once, full
//   reorthogonalisation); the eigenvector of the rightmost one by inverse iteration gives where its
//   wall shear peaks.
// Errors
//   InputError (names the option) for an empty window or a window outside the channel.
// References
//   Baramov, Tutty & Rogers, IEEE TCST 12(1), 2004, eqs. (4)-(12), (33).
#include <complex>
#include <vector>

#include "hinflow/channel/model.hpp"

namespace hinflow::channel {

struct ProportionalLoopOptions {
  double k = -0.005;            ///< eq. (33): v_w = -k tau (k < 0: blowing where the shear is high)
  double window_begin = 9 * M_PI, window_end = 17 * M_PI;  ///< the window [x_s, x_e] (absolute x)
  bool zero_mass_flux = false;  ///< subtract the window mean of v_w (no net flux)
  double taper = 0;             ///< smooth gain taper at both window ends (as cfd::ProportionalLaw::taper)
  double upstream = 2 * M_PI;   ///< channel upstream of the window (zero end condition there)
  double downstream = 6 * M_PI; ///< channel downstream of the window (the net flux leaves there)
  /// 0: all eigenvalues (dense QZ, dggev). Otherwise the `krylov` eigenvalues nearest to this real
  /// shift by shift-invert Arnoldi (one dense LU): for systems too large for QZ, to find fast
  /// growing real modes (shift > 0).
  double shift = 0;
  int krylov = 60;
};

struct ProportionalLoopResult {
  std::vector<cd> eigenvalues;  ///< finite eigenvalues, by decreasing real part
  double x_peak = 0;            ///< where |wall shear| of the rightmost eigenvector peaks (absolute x)
  int states = 0;               ///< size of the descriptor system
};

/// Closed-loop eigenvalues of the linear model with the proportional law (see above).
ProportionalLoopResult proportional_loop_eigenvalues(const ModelParameters& p, const ProportionalLoopOptions& o);

}  // namespace hinflow::channel
