#pragma once
// hinflow::design — the paper's robust H-infinity design from the channel's frequency data.
//
// Purpose
//   run_design() carries out Sections II-B, II-C, III-A and III-B of the paper on top of
//   the generic control stage:
//     1. MIMO data G_uz(jw) (eq. (21)): k sensors, m panel pairs, spacings ds = dp, first
//        sensor x_s1 - x0_1 = first_sensor, plus an upstream sensor 4 pi before sensor 1;
//        assembled from the single-pair response of the (translation-invariant) channel.
//     2. Row fits with common denominators (orders 8, 10, 12, 16), weight |(30jw+1)/(2.5jw+1)^2|.
//     3. Normalised left-coprime factors, the model set (22), Theorem 1 (24) and the LMI
//        minimisation of the diagonal scalings S1, S2, S3.
//     4. Disturbance model: F_2pi (25) far downstream, a 4th-order fit on [0.15, 0.3], and
//        F(s) of (26) (order 20); a time-domain check of the prediction.
//     5. The generalised plant of Fig. 7 (order 46 + 20 + 4 + 24 + 48 = 142).
//     6. gamma-optimal H-infinity synthesis (SLICOT, verified), 7. Hankel-norm reduction to
//        32 and 24 states (balanced truncation for comparison), 8. the closed-loop frequency
//        analysis with a panel-pair disturbance 80 pi upstream (Figs. 9–11).
// Readings of the printed text (garbled in extraction; see design.cpp for the details)
//   - (24): the off-diagonal blocks are (M G - N) and its conjugate transpose.
//   - w3(s) = 5.12e5 W4(s)^{-3}: a 12th-order band-stop, as the text says W3 must be
//     (higher order and larger max/min gain ratio than the band-pass W2).
//   - Q2 = diag(2.4, 2.4, 2, 3.27) (printed "2.4, 2, .4, 2, 3.27": five numbers for four).
//   - z1 = W2 y_shear and z2 = W3 u: the "filtered shear measurements and controls" are the
//     coprime-factor uncertainty outputs, so that gamma < 1 guarantees robust stability;
//     this is also the only reading that gives the stated plant order 142.
//   - w2 gain 2.8e-4 (printed 2.8e4), see DesignParameters::w2_gain.
// Choices not in the paper (our data and units differ; each argued at its DesignParameters
// field): shear_scale = 1e4 (plant gains O(1) in the band, where the normalised coprime
// factorisation is balanced), primed weights W' = (1e4, 1, 100) x printed (the LMI box S <= I
// must not decide the allocation), LMI alpha = (1, 1e-6, 1e5), epsilon = 1e-10 (keep the
// performance weight W2, put the uncertainty on W1 rather than on the control penalty W3),
// performance_scale = 0.2 (the printed noise levels give a noise floor W2 W6 = 2.9 > 1).
// With these the synthesis gives gamma = 0.9454 (verified; < 1: robust stability for the
// model set (22), which passes Theorem 1 at all 320 frequencies); that it is close to the
// paper's 0.945 is a coincidence (gamma 0.59, 0.945, 1.38 at performance_scale 0.1, 0.2, 0.3;
// the robust-stability channel alone is ~0.55-0.64; without the LMI step gamma is 43). The printed
// weights themselves are not consistent with our data in any of these units (Theorem 1
// ratio 4.5 at shear_scale 1, 179 at 1e4).
// References
//   Baramov, Tutty & Rogers, IEEE TCST 12(1), 2004, eqs. (21)–(26), Figs. 6–11.
#include <string>
#include <vector>

#include "hinflow/channel/freqresp.hpp"
#include "hinflow/control/statespace.hpp"
#include "hinflow/io/config.hpp"
#include "hinflow/io/json.hpp"

namespace hinflow::design {

struct DesignParameters {
  int sensors = 4;                       ///< k of eq. (21)
  int pairs = 4;                         ///< m of eq. (21)
  double sensor_spacing = 2 * M_PI;      ///< delta_s
  double pair_spacing = 2 * M_PI;        ///< delta_p
  double first_sensor = 2.3 * M_PI;      ///< x of eq. (21): sensor 1 relative to x0 of pair 1
  double upstream_sensor = 4 * M_PI;     ///< the fifth sensor, this far upstream of sensor 1
  std::vector<int> row_orders = {8, 10, 12, 16};
  /// Starting poles of the row fits (one list per row; a row whose list does not have its
  /// order's length starts from the default). Set by a design study from the neighbouring
  /// point's DesignResult::row_poles; empty for a single design.
  std::vector<std::vector<std::complex<double>>> warm_start_poles;
  double error_band_lo = 0.03, error_band_hi = 0.4;   ///< where fit errors are reported
  // disturbance model (Section II-C)
  double disturbance_x = 86 * M_PI;      ///< x - x0 where F_2pi(jw, x) is evaluated
  int disturbance_order = 4;
  double disturbance_lo = 0.15, disturbance_hi = 0.3;
  // weights (Section III-A)
  std::vector<double> q1 = {2.2e-3, 3.1e-3, 3.2e-3, 2.4e-3};
  std::vector<double> q2 = {2.4, 2.4, 2.0, 3.27};
  std::vector<double> q3 = {1.95, 2.5, 1.72, 1.44};
  /// Units of the shear in the design: the plant seen by the design is G / shear_scale (and the
  /// controller written out is converted back to physical shear). The normalised coprime
  /// factorisation, and with it the model set (22), is not scale invariant: in physical units
  /// sigma_max(G) ~ 4e4 in the growth band, so |M^{-1}| ~ |G| and even K = 0 leaves the w1 -> z1
  /// channel W1 W2 M^{-1} W1 at ~76 (gamma 16 after synthesis). In units of 1e4 the plant gains
  /// are O(1) in the band (singular values ~0.03 .. 4.3), the factorisation is balanced and the
  /// robust-stability channel is no longer the bottleneck. The paper does not state its units.
  double shear_scale = 1e4;
  /// Multiplies the performance inputs W4, W5, W6 (disturbance and noise levels); 1 = as printed.
  /// 0.2 (chosen, not printed): with the printed levels and our reading of w2 the problem has a
  /// noise floor above 1 — a controller that attenuates the disturbance has T ~ I in the band, so
  /// z1 <- w4 ~ W2(j0.22) W6 = 0.145 * 20 = 2.9 (unit free, independent of shear_scale), and
  /// likewise z1 <- w3 through the upstream sensor. gamma < 1 therefore needs the disturbance and
  /// noise levels ~5x below the printed ones relative to the shear penalty W2 (equivalently a w2
  /// gain ~5x below our reading in the performance channels). With 0.2 the closed loop still
  /// attenuates the open-loop z1 <- w2 peak (67) to 0.77 and the downstream shear by ~43 at 0.22.
  double performance_scale = 0.2;
  /// Gain of w2(s). Printed as 2.8e4; we read 2.8e-4 (a lost minus sign): with 2.8e4 the
  /// M-uncertainty W1 W2 would be ~3e4 in the growth band, where the text says the model is
  /// most accurate and |M| <= 1; with 2.8e-4 it is ~3e-4 there.
  double w2_gain = 2.8e-4;
  double w5 = 20 * std::sqrt(2.0);
  double w6 = 20.0;
  /// The primed weights of the LMI step (Section II-B): W1' = f1 diag(q1), W2' = f2 diag(q2) w2,
  /// W3' = f3 diag(q3) w3. The paper only asks that W' be weights for which the model set is not
  /// invalidated; the printed Q1, Q2, Q3 are the paper's LMI result for its own data and units,
  /// so using them as W' makes the box S_k <= I (not the data) decide the allocation: W1 has to
  /// be enlarged uniformly to pass Theorem 1 (ratio 4.5 at omega ~ 0.40), which inflates W1 W2
  /// in the band. With f1 = 1e4 and f3 = 100 the box does not bind for S1 and S3 (the LMI returns
  /// S1 ~ 3e-3, S3 at its floor), so Theorem 1 and the cost alone fix W1 and W3; f2 = 1 keeps W2
  /// at the printed Q2 w2 (see lmi_alpha).
  std::vector<double> prime_factors = {1e4, 1.0, 100.0};
  bool lmi_scalings = true;              ///< minimise S1, S2, S3 by the LMI of Section II-B
  /// Cost weights of sum alpha_i trace S_i. alpha2 = 1e-6: W2 is also the performance weight of
  /// Fig. 7 (z1 = W2 y), so the LMI must not shrink it (it keeps S2 = I, i.e. the printed Q2;
  /// letting it shrink gives gamma ~0.5 for a controller that does nothing: reduction factor 1.5).
  /// alpha3 = 1e5 >> alpha1: W3 is the control penalty (z2 = W3 u) and costs performance
  /// directly, W1 only enters the robust-stability channel, which has slack; so the uncertainty
  /// is put on W1 (the RS channel z <- w1 ends at ~0.64, performance channels at ~0.9).
  std::vector<double> lmi_alpha = {1.0, 1e-6, 1e5};
  /// Lower bound of the diagonal entries of S1, S2, S3 (0 < S). 1e-10: with alpha3 = 1e5 the
  /// floor binds for S3 in channels 1, 3, 4 (W3 = 1e-3 of the printed Q3 w3 there).
  double lmi_epsilon = 1e-10;
  // synthesis and reduction
  double gamma_tolerance = 1e-4;
  std::vector<int> reduced_orders = {32, 24};
  // closed-loop analysis (Section III-B)
  double disturbance_pair = -80 * M_PI;  ///< x0 of the disturbing pair relative to x0 of pair 1
  double analysis_lo = 0.1, analysis_hi = 0.35;
  int analysis_points = 101;
  double analysis_downstream = 20 * M_PI;  ///< Fig. 11: this far downstream of the last sensor
};

DesignParameters read_design_parameters(io::Config& cfg);

// ---- weights of Section III-A -------------------------------------------------------------
/// 6th order band-pass of the text; gain: see DesignParameters::w2_gain.
control::StateSpace weight_w2(double gain);
control::StateSpace weight_W4();   ///< 4th order
control::StateSpace weight_w3();   ///< 5.12e5 W4^{-3}, 12th order (band-stop)
control::StateSpace fit_weight();  ///< (30 s + 1)/(2.5 s + 1)^2

/// The generalised plant of Fig. 7. Inputs [w1 (k); w2; w3; w4 (k); u (m)], outputs
/// [z1 = W2 y (k); z2 = W3 u (m); y1; y2 (k)]. W1, W2, W3 are diagonal: W1 = diag(q1),
/// W2 = diag(q2) w2(s), W3 = diag(q3) w3(s).
struct PlantBlocks {
  control::StateSpace G;        ///< fitted model, k x m
  control::StateSpace Minv_W1;  ///< M^{-1} W1 (same A as G)
  control::StateSpace F;        ///< disturbance model (26), 1 input, k outputs
  control::StateSpace W4, w2, w3;
  std::vector<double> q1, q2, q3;
  double w5 = 0, w6 = 0;
};
control::StateSpace generalized_plant(const PlantBlocks& b);

struct DesignResult {
  io::Json report;                      ///< everything design.json holds
  control::StateSpace plant, controller;
  std::vector<control::StateSpace> reduced;  ///< one per reduced order
  int nmeas = 0, ncon = 0;
  // data behind the figures (written to design_data.h5 and closedloop.h5)
  control::StateSpace fit, f2pi_fit;
  std::vector<std::vector<std::complex<double>>> row_poles;  ///< poles of each row fit (warm start of a neighbour)
  control::FrequencyResponse mimo_data;
  std::vector<double> f2pi_omega;
  std::vector<std::complex<double>> f2pi_data;
  std::vector<double> analysis_omega, analysis_x, sensors, panel_centres;  ///< x relative to x0 of pair 1
  Eigen::MatrixXcd Zu, Zc, U;  ///< uncontrolled / controlled shear (omega x x), controls (omega x pairs)
};

/// Runs steps 1–8; writes nothing. progress: print stage names to stderr.
DesignResult run_design(const channel::ModelParameters& channel, const DesignParameters& p,
                        const std::vector<double>& omega, bool progress = true, const std::string& figure_dir = "");

/// Writes plant/controller(.mat, .h5), design.json, closedloop.h5, design_data.h5 and the figures to dir.
void write_design(const std::string& dir, const DesignResult& r, const std::string& resolved_toml);

}  // namespace hinflow::design
