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
  /// controller written out is converted back to physical shear). The paper's weights are tied to
  /// its own (unstated) normalisation of G_uz; this one number maps ours onto it.
  double shear_scale = 1.0;
  /// Multiplies the performance inputs W4, W5, W6 (disturbance and noise levels); 1 = as printed.
  double performance_scale = 1.0;
  double w5 = 20 * std::sqrt(2.0);
  double w6 = 20.0;
  bool lmi_scalings = true;              ///< minimise S1, S2, S3 by the LMI of Section II-B
  std::vector<double> lmi_alpha = {1.0, 1.0, 1.0};
  double lmi_epsilon = 1e-6;             ///< lower bound of the diagonal entries of S1, S2, S3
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
control::StateSpace weight_w2();   ///< 6th order (band-pass of the text)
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
