#pragma once
// hinflow::design — the stages of the robust design, each a function with its own result.
//
// run_design() (design.hpp) calls them in this order; each can be called and tested alone,
// and a design study (hinflow study) reuses them:
//   1. channel_data        the MIMO data G_uz(jw) of eq. (21) from the single-pair response
//   2. disturbance_model   F_2pi of eq. (25), its 4th-order fit and F(s) of eq. (26); the growth
//                          band of this configuration (|F_2pi| > 1), which places the weights
//   3. fit_rows            the row fits of Section II-B (common denominator per row)
//   4. design_weights      the shapes w2, w3, W4 of Section III-A, shifted to the growth band
//   5. uncertainty_model   normalised LCF, Theorem 1 (24) and the LMI for the uncertainty weight W1
//   6. plant_blocks /      the generalised plant of Fig. 7 at a performance weighting rho
//      generalized_plant
//   7. performance_level   the largest rho whose verified gamma <= gamma_target (bisection), and
//                          the gamma-optimal controller there
//   8. reduce_controllers  reduced-order controllers, each verified in the closed loop
//   9. closed_loop_analysis the shear along the channel without and with a controller (Figs. 9-11)
//
// Units. The design sees the shear in units of shear_scale (y_design = y / shear_scale, see
// DesignParameters::shear_scale); everything a stage returns to the outside (the exported plant,
// the controllers) is converted to physical shear du/dy at the wall: see to_physical_plant /
// to_physical_controller.
#include <complex>
#include <string>
#include <vector>

#include "hinflow/channel/freqresp.hpp"
#include "hinflow/channel/model.hpp"
#include "hinflow/control/coprime.hpp"
#include "hinflow/control/fit.hpp"
#include "hinflow/control/hinf.hpp"
#include "hinflow/control/lmi.hpp"
#include "hinflow/control/reduce_model.hpp"
#include "hinflow/control/statespace.hpp"
#include "hinflow/control/validation.hpp"
#include "hinflow/io/json.hpp"

namespace hinflow::design {

struct DesignParameters;  // design.hpp

// ---- 1. data ------------------------------------------------------------------------------------

/// Positions relative to x0 of pair 1 (the most upstream pair), eq. (21).
struct Geometry {
  std::vector<double> sensors;   ///< sensors 1..k
  double upstream = 0;           ///< the upstream (disturbance) sensor, Section II-C
  std::vector<double> pairs;     ///< x0 of pairs 1..m
  double analysis_lo = 0, analysis_hi = 0;  ///< x-range of the closed-loop analysis
  double xi_lo = 0, xi_hi = 0;   ///< range of offsets x - x0 the stages need from the pair response
  /// [upstream, 1..k]: the measurement order of the controller (y1, y2 of Fig. 7).
  std::vector<double> measured() const;
};
Geometry design_geometry(const DesignParameters& p);

/// Response of one panel pair at offsets xi from its x0 (the channel is translation invariant).
struct PairResponse {
  channel::FrequencyResponseData data;
  double step = 0;
  channel::Pump pump;  ///< eqs. (18)-(19): q = pump.transfer(s) u
  /// G(j omega_q, xi); InputError when xi is not a multiple of the output step.
  std::complex<double> at(int q, double xi) const;
};
PairResponse pair_response(const channel::ModelParameters& channel, double xi_lo, double xi_hi,
                           const std::vector<double>& omega, bool progress);

struct ChannelData {
  Geometry geometry;
  PairResponse pair;
  control::FrequencyResponse G;  ///< k x m, physical shear per pump input (eq. (21))
};
/// Purpose  Stage 1: the k x m data G_uz(j omega) of eq. (21) from one pair response.
/// Errors   InputError when a sensor/pair offset is not on the output grid (multiples of
///          5 channel.delta), from the channel stage otherwise.
ChannelData channel_data(const channel::ModelParameters& channel, const DesignParameters& p,
                         const std::vector<double>& omega, bool progress);

// ---- 2. disturbance model ------------------------------------------------------------------------

struct GrowthBand {
  double lo = 0.17, hi = 0.27;  ///< where |F_2pi| > 1
  double peak = 0.22;           ///< where |F_2pi| peaks
};

struct DisturbanceModel {
  std::vector<double> omega;
  std::vector<std::complex<double>> f2pi;  ///< F_2pi(j omega, x) of eq. (25)
  control::RowFit fit;                     ///< the low-order F_2pi(s)
  control::StateSpace F;                   ///< eq. (26): upstream shear -> shear at sensors 1..k
  /// The stages of F that are not F_2pi: where design.upstream_sensor or design.sensor_spacing
  /// is not a whole multiple of 2 pi, the rest r of it as one stage F_r, fitted like F_2pi from
  /// G(x + r) / G(x) (eq. (25) with r for 2 pi). Empty for the paper's geometry.
  struct Stage {
    double distance = 0;  ///< r
    control::RowFit fit;
  };
  std::vector<Stage> other_stages;
  /// F(s) of further configurations (DesignParameters::disturbance_re), each its own disturbance
  /// input of the plant: the controller must handle the wave propagation of every one.
  std::vector<control::StateSpace> F_extra;
  double x = 0;                            ///< F_2pi from x to x + 2 pi (design.disturbance_x on the grid)
  double band_lo = 0, band_hi = 0;         ///< growth band: growth per 2 pi > 1 (interpolated crossings)
  double band_centre = 0;                  ///< sqrt(band_lo band_hi)
  double peak_omega = 0;                   ///< where the spatial growth peaks
  double peak_growth = 0;                  ///< the growth per 2 pi there
  std::vector<double> growth;              ///< growth per 2 pi at each omega (ln|G| slope before x)
  GrowthBand band() const { return {band_lo, band_hi, peak_omega}; }
  double fit_lo = 0, fit_hi = 0;           ///< fitting range actually used (shifted with the band)
  double weight_shift = 1;                 ///< the band shift of the weights (rule of design_weights)
  double fit_peak_gain = 0, fit_peak_omega = 0;  ///< max |F_2pi| over the fitting range, and where
  /// The unmeasured points of the downstream objective (rule (e) of design.hpp); empty for the
  /// sensors objective. disturbance_model sets distance, stages and F; run_design sets G and q
  /// after the row fits, so that every plant of the design (plant_blocks) penalises them.
  struct FarPoints {
    std::vector<double> distance;  ///< past the last sensor (whole multiples of 2 pi)
    std::vector<int> stages;       ///< stages of F (F_2pi and other_stages) between the upstream sensor and each point
    control::StateSpace F;         ///< eq. (26) with further taps: upstream shear -> [sensors 1..k; far points]
    control::StateSpace G;         ///< pump inputs -> shear at the far points (row fits, design units)
    std::vector<double> q;         ///< z1_f = q_f w2(s) y_f
    bool empty() const { return distance.empty(); }
  } far;
};
/// Purpose  Stage 2: F_2pi far downstream, its growth band, the fit on the band and F(s).
/// Errors   InputError when the data show no spatial growth (|F_2pi| <= 1 everywhere: the
///          configuration is stable, there is nothing to control).
DisturbanceModel disturbance_model(const PairResponse& pair, const DesignParameters& p,
                                   const std::vector<double>& omega);

// ---- 3. row fits ----------------------------------------------------------------------------------

struct RowFits {
  control::MimoFit fit;     ///< in design units (shear / shear_scale)
  std::vector<int> orders;  ///< the orders used (given or chosen by the automatic rule)
  bool automatic_orders = false;
  bool warm_started = false;
  double error_band_lo = 0, error_band_hi = 0;  ///< where relative_error_in_band is measured
};
/// Purpose  Stage 3: fit each row of the (scaled) data with a common denominator.
/// Method   Orders as given; automatic orders (row_orders empty): the smallest even order in
///          [order_min, order_max] whose relative error in the error band is <= fit_tolerance.
RowFits fit_rows(const control::FrequencyResponse& scaled_data, const DesignParameters& p);

// ---- 4. weights -----------------------------------------------------------------------------------

struct Weights {
  control::StateSpace w2;  ///< shear weight shape (band-pass), |w2(j centre)| = 1
  control::StateSpace w3;  ///< control penalty / input uncertainty shape (band-stop), |w3(j centre)| = 1
  control::StateSpace W4;  ///< disturbance shape (band-pass, printed gain 2)
  double shift = 1;        ///< frequency scaling: w(s) here = w_printed(s / shift)
  double centre = 0;       ///< growth band centre w_c where w2 and w3 are normalised
  double bandwidth = 1;    ///< rule (d2): the printed band stretched by this factor in log frequency
};
/// Purpose  Stage 4: the printed weight shapes, their frequency axis scaled by `shift`, w2 and
///          w3 normalised to unit gain at the growth-band centre (their printed gains are levels,
///          absorbed by q2, the control-penalty rule and rho).
///          With bandwidth != 1 the shapes' band is first stretched about band_reference (the
///          printed axis's centre) by rule (d2) of design.hpp.
Weights design_weights(double shift, double centre, double bandwidth = 1.0, double band_reference = 0.0);

/// v itself (n entries) or its one entry repeated n times; InputError naming `what` otherwise.
std::vector<double> per_channel(const std::vector<double>& v, int n, const char* what);
/// Rule (b) of design.hpp: q3_j = control_penalty_j ||diag(q2) G(j w_c) e_j|| (w3 normalised at w_c).
std::vector<double> control_penalty_scalings(const control::StateSpace& model, const Weights& w,
                                             const std::vector<double>& c, const std::vector<double>& q2);

/// The residual spectrum of the block upstream (cascaded blocks, design.disturbance.residual): what
/// reaches a block that sits behind another is the wave that block lets through, T(j omega) times
/// the inlet's, T = Zc / Zu the upstream block's closed-loop transmission far behind it.
struct ResidualSpectrum {
  std::string file;                     ///< the upstream block's closedloop.h5 (hinflow design)
  double x = 0;                         ///< where T is taken: the file's last analysis point
  double x_variation = 0;               ///< max over the growth band of | |T(x)| / |T(x - 10 pi)| - 1 |
  std::vector<double> omega;            ///< the file's analysis frequencies
  std::vector<std::complex<double>> T;  ///< Zc / Zu at x
  double peak = 0, peak_omega = 0;      ///< max |T| over the growth band, and where
  double fit_lo = 0, fit_hi = 0;        ///< the fitting range: where T is settled in x (rule in residual.cpp)
  control::RowFit fit;                  ///< T(s) over [fit_lo, fit_hi], uniform weight
  double relative_error = 0;            ///< max of |fit - T| / peak over [fit_lo, fit_hi]
  control::StateSpace weight;           ///< fit / peak: the disturbance shape W_r, multiplies W4
  bool empty() const { return file.empty(); }
};
/// Purpose  Stage 4b: reads Zu, Zc of an upstream block's closed-loop analysis (closedloop.h5 of
///          hinflow design), takes T = Zc / Zu at its last analysis point, fits T(s) of the given
///          order around the growth peak, where |T| changes by less than 5 % over the last 10 pi
///          (the TS wave alone), and normalises it by its worst (largest) |T| over `band`.
/// Method   Far behind a block only the TS wave is left, uncontrolled and controlled alike, so T
///          no longer depends on x there (x_variation reports it over the last 10 pi); a block
///          further downstream meets T times the inlet's wave. Only |W_r| counts in the plant: W_r
///          scales the one disturbance input w2, a column of the closed loop, whose singular values
///          a unimodular factor does not change. T itself may have poles in the right half-plane
///          (zeros of Zu), so the fit is of the minimum-phase function with |T|'s magnitude
///          (minimum_phase), stable and without right half-plane zeros. Normalised by its band peak, the disturbance the
///          design sees is as large as before at the frequency the upstream block lets through most.
/// Errors   InputError: a file that is not a closed-loop analysis (names the file and dataset), no
///          analysis point 10 pi before its last, a fit that misses T by more than 5 % of its peak
///          (names the order to raise).
ResidualSpectrum residual_spectrum(const std::string& closedloop_h5, const GrowthBand& band, int order);
/// The phase of the minimum-phase function with |H(j omega)| = magnitude on [omega_0, omega_last]
/// and |H| held at its end values outside, by Bode's gain-phase relation
///   arg H(j w) = (2 w / pi) int_0^inf (ln|H(j v)| - ln|H(j w)|) / (v^2 - w^2) dv
/// (the held ends in closed form, the data range by the trapezoidal rule on a 16x refined grid,
/// ln|H| linear between the samples). InputError for non-positive or unordered input.
std::vector<double> minimum_phase(const std::vector<double>& omega, const std::vector<double>& magnitude);

// ---- 5. uncertainty model -------------------------------------------------------------------------

/// Theorem 1's worst ratio up to 1 + kModelSetRatioTolerance counts as inside the model set (22):
/// the LMI's W1 is accepted without correction up to it (uncertainty_model), and every "inside the
/// model set" decision uses it (reynolds_robustness). The LMI solves to ~1e-7 in the ratio.
inline constexpr double kModelSetRatioTolerance = 1e-6;
struct UncertaintyModel {
  control::CoprimeFactors lcf;       ///< normalised LCF of the fitted model (design units)
  std::vector<double> q1, q2, q3;    ///< W1 = diag(q1), W2 = diag(q2) w2, W3 = diag(q3) w3
  control::ConsistencyResult validation;  ///< Theorem 1 with the final weights, all data sets
  control::ScalingResult scalings;   ///< the LMI result (S1 of W1 = W1' sqrt(S1))
  /// How W1 was reached: the primed W1' = w1_prime I (Theorem 1 ratio primed_worst_ratio there),
  /// enlarged by `enlargement` before the LMI, the LMI's answer enlarged by `lmi_correction`
  /// where it violated Theorem 1.
  double w1_prime = 0, primed_worst_ratio = 0, enlargement = 1, lmi_correction = 1, lmi_epsilon = 0;
  std::size_t data_sets = 0, frequencies = 0;
  std::vector<double> binding_omega;  ///< where the LMI's constraints bind
};
/// Purpose  Stage 5: the coprime-factor model set (22) and the smallest W1 for which every data
///          set is consistent with it (Theorem 1), W2 and W3 given.
/// Arguments data: one or more k x m data sets in design units (several: models at other
///          Reynolds numbers that the set must cover); model: the fitted model.
/// Errors   NumericalError when the data are inconsistent even with the primed W1' (names omega).
UncertaintyModel uncertainty_model(const std::vector<control::FrequencyResponse>& data,
                                   const control::StateSpace& model, const Weights& w,
                                   const std::vector<double>& q2, const std::vector<double>& q3,
                                   const DesignParameters& p);
/// diag(q) w as one SISO weight per channel: w with its output scaled by q_i.
std::vector<control::StateSpace> diagonal_weight(const control::StateSpace& w, const std::vector<double>& q);
/// Theorem 1 for a further data set (design units) with a finished model set: the worst norm
/// ratio over its frequencies (<= 1: the model set (22) covers these data).
double model_set_worst_ratio(const control::FrequencyResponse& data, const UncertaintyModel& u, const Weights& w);

// ---- 6. generalised plant -------------------------------------------------------------------------

/// The generalised plant of Fig. 7. Inputs [w1 (k); w2 (1 + extra models); w3; w4 (k); u (m)], outputs
/// [z1 = W2 y (k + nf); z2 = W3 u (m); y1; y2 (k)]. W1, W2, W3 diagonal: W1 = diag(q1),
/// W2 = diag(q2) w2(s), W3 = diag(q3) w3(s); W4 includes the performance weighting rho and
/// w5 = rho W5, w6 = rho W6. nf = G_far.outputs() unmeasured rows of the downstream objective
/// (rule (e) of design.hpp; 0 for the sensors objective): z1_f = q_far_f w2(s) (G_far u + F_f W4 w2),
/// F then has k + nf outputs (sensors, then far points), every model of F_extra too.
struct PlantBlocks {
  control::StateSpace G;        ///< fitted model, k x m
  control::StateSpace Minv_W1;  ///< M^{-1} W1 (same A as G)
  control::StateSpace F;        ///< disturbance model (26), 1 input, k outputs
  /// Further disturbance models (e.g. F(s) at other Reynolds numbers), each with its own
  /// disturbance input w2_i through W4 (robust performance over the models).
  std::vector<control::StateSpace> F_extra;
  control::StateSpace W4, w2, w3;
  std::vector<double> q1, q2, q3;
  double w5 = 0, w6 = 0;
  control::StateSpace G_far;   ///< pump inputs -> far-point shear, nf x m (empty: no far rows)
  std::vector<double> q_far;   ///< nf weights of the far rows
};
control::StateSpace generalized_plant(const PlantBlocks& b);
/// The blocks of the design at performance weighting rho (W4, W5, W6 multiplied by rho).
PlantBlocks plant_blocks(const control::StateSpace& model, const UncertaintyModel& u, const DisturbanceModel& d,
                         const Weights& w, const DesignParameters& p, double rho);

/// Physical units: the plant's measurements y = physical shear (the design's y times
/// shear_scale); the controller takes physical shear. lft(physical plant, physical controller)
/// equals lft(design plant, design controller).
control::StateSpace to_physical_plant(const control::StateSpace& plant, int nmeas, double shear_scale);
control::StateSpace to_physical_controller(const control::StateSpace& controller, double shear_scale);
control::StateSpace to_design_controller(const control::StateSpace& physical, double shear_scale);

// ---- 7. performance level and synthesis ----------------------------------------------------------

struct LoopNorms {
  double total = 0;             ///< ||F_l(P, K)||_inf: the H-infinity performance index gamma
  double robust_stability = 0;  ///< ||T_{z <- w1}||_inf: < 1 guarantees robust stability (model set (22))
  double performance = 0;       ///< ||T_{z <- [w2, w3, w4]}||_inf
  bool stable = false;
};
/// Closed-loop norms of a (design-unit) controller on the design plant.
LoopNorms loop_norms(const control::StateSpace& plant, const control::StateSpace& controller, int k, int nmeas,
                     int ncon);

/// The rho bisection alone: the largest rho (to `tolerance`, relative) whose verified gamma <=
/// gamma_target, starting from the bracket guess `hint` (0: rho = 1).
struct RhoProbe {
  double rho = 0;
  bool feasible = false;
  std::string reason;  ///< why gamma_target was rejected (empty when feasible)
};
struct RhoSearch {
  double rho = 0;                  ///< 0 when no rho >= rho_min reaches the target
  control::HinfAttempt attempt;    ///< the verified controller at rho (gamma = gamma_target)
  std::vector<RhoProbe> probes;
  int probes_run = 0;
};
RhoSearch rho_search(const control::StateSpace& model, const UncertaintyModel& u, const DisturbanceModel& d,
                     const Weights& w, const DesignParameters& p, double tolerance, double hint);

struct PerformanceLevel {
  double rho = 0;                  ///< the performance weighting used
  control::HinfResult hinf;        ///< the controller (design units) and its verified closed loop
  control::StateSpace plant;       ///< design plant at rho
  LoopNorms norms;
  bool guaranteed = false;         ///< gamma < 1 and closed loop stable
  std::string status;              ///< "ok", or why no guarantee exists
  std::string rho_rule;            ///< how rho was chosen
  bool gamma_optimal = false;      ///< the gamma-optimal controller (else the central one at gamma_target)
  double gamma_target = 0;
  std::vector<RhoProbe> probes;    ///< the bisection's syntheses
  double seconds = 0;              ///< wall time of stages 6-7 (set by run_design)
};
/// Purpose  Stage 7: the largest rho whose verified gamma <= gamma_target (rho_search), and the
///          controller there: the verified central controller at gamma_target (default), or the
///          gamma-optimal one (p.gamma_optimal). With p.rho > 0 that rho is used, gamma-optimal.
/// Method   Bisection on log rho; each probe is one verified suboptimal synthesis at
///          gamma = gamma_target (hinf_controller). gamma_opt(rho) is non-decreasing in rho.
/// Errors   none for an unreachable target: status says why (RS alone needs gamma >= target).
PerformanceLevel performance_level(const control::StateSpace& model, const UncertaintyModel& u,
                                   const DisturbanceModel& d, const Weights& w, const DesignParameters& p,
                                   double hint = 0);

/// The control penalty of rule (b) and the uncertainty model that goes with it: the given c, or
/// the c maximising rho* (design.hpp). rho_hint: rho* at the chosen c (a bracket for stage 7).
struct PenaltyTrial {
  double c = 0, rho = 0;
  double gamma_at_rho_min = 0;  ///< where rho = 0: the gamma-optimal level at rho_min (+inf: none)
};
struct PenaltyChoice {
  std::vector<double> c;
  UncertaintyModel uncertainty;
  double rho_hint = 0;
  bool given = false;                 ///< design.weights.control_penalty given (no search)
  double rho_tolerance = 0;           ///< of the search's rho bisections
  std::vector<PenaltyTrial> trials;   ///< the search, by increasing c
};
PenaltyChoice choose_control_penalty(const std::vector<control::FrequencyResponse>& sets,
                                     const control::StateSpace& model, const Weights& w, const std::vector<double>& q2,
                                     const DisturbanceModel& d, const DesignParameters& p);

// ---- 8. reduction ---------------------------------------------------------------------------------

struct ReducedController {
  int order = 0;
  control::ReductionMethod method = control::ReductionMethod::Performance;
  bool refined = false;            ///< then refined by the fixed-order descent (design.reduction.refine)
  bool smallest = false;           ///< the smallest order with gamma < 1 by the primary method
  bool primary = false;            ///< by the first of DesignParameters::reduction_methods
  control::StateSpace controller;  ///< design units
  LoopNorms norms;                 ///< on the design plant
  std::string error;               ///< non-empty when the method failed
  /// method "performance": the level gamma_p of the parametrisation kept, and every level tried
  /// with the verified gamma it gave at this order (+inf: unstable loop; NaN: no parametrisation)
  double gamma_p = 0;
  std::vector<std::pair<double, double>> levels;
};
/// Purpose  Stage 8: reduced controllers of the requested orders by each method, every one
///          verified in the closed loop of the design plant; and the smallest order whose
///          closed-loop gamma < 1, by the primary method (the first of reduction_methods, if it
///          is performance or closed_loop), found by bisection on the order.
/// Rule     Method performance reduces the central controller of the parametrisation at
///          gamma_p = level x gamma (the full-order controller's verified gamma) for each level of
///          performance_levels and keeps, at each order, the one with the smallest verified gamma.
/// "performance", "closed_loop_refined", "performance_smallest": the method and how it was used.
std::string method_label(const ReducedController& r);
std::vector<ReducedController> reduce_controllers(const control::StateSpace& plant, const control::StateSpace& k,
                                                  int nz1, int nmeas, int ncon, const DesignParameters& p);

// ---- 9. closed-loop analysis ----------------------------------------------------------------------

/// The frequency of the paper's closed-loop figures (Figs. 10-11) and of design.json's
/// "reduction_factor_at_0.22": the analysis grid always contains it.
inline constexpr double kReferenceOmega = 0.22;

/// The reduction |Zu| / |Zc| at one probe of the closed-loop analysis, at every analysis omega.
/// The probes are the sensors ([upstream, 1..k], fed back) and the unmeasured points
/// DesignParameters::analysis_probes past the last sensor: the same points that `hinflow simulate`
/// records when they are listed in cfd.sensors.x (report: downstream.hpp).
struct ProbeReduction {
  std::string name;               ///< "upstream sensor", "sensor i", "last sensor + 10 pi", ...
  double x = 0;                   ///< relative to x0 of pair 1
  bool fed_back = false;          ///< a sensor of the controller
  std::vector<double> reduction;  ///< per omega of ClosedLoopAnalysis::omega
  double min_in_band = 0;         ///< worst over the growth band
  double omega_of_min = 0;
  /// rms ratio for a flat-spectrum input over the growth band: sqrt(int |Zu|^2 / int |Zc|^2)
  /// (trapezoidal rule on the analysis grid, the band's ends interpolated).
  double band_rms = 0;
};

/// int_lo^hi f(omega) d omega for f sampled at w (ascending), f linear between the samples (the
/// band's ends interpolated): the band rms of ProbeReduction and of the cascade (cascade.hpp).
double band_integral(const std::vector<double>& w, const std::vector<double>& f, double lo, double hi);
/// |Zu| / |Zc| at one point over the analysis frequencies: per omega, the worst over the growth band
/// and where (infinity when no frequency lies in it), and the rms ratio of a flat-spectrum input over
/// the band, sqrt(band_integral |Zu|^2 / band_integral |Zc|^2).
struct BandReduction {
  std::vector<double> per_omega;
  double worst = 0, worst_omega = 0, band_rms = 0;
};
BandReduction band_reduction(const std::vector<double>& omega, const Eigen::VectorXcd& zu, const Eigen::VectorXcd& zc,
                             const GrowthBand& band);

struct ClosedLoopAnalysis {
  std::vector<double> omega, x;   ///< x relative to x0 of pair 1
  Eigen::MatrixXcd Zu, Zc, U;     ///< uncontrolled / controlled shear (omega x x), pump inputs (omega x m)
  double reduction_022 = 0;       ///< |Zu| / |Zc| at omega = 0.22, analysis_downstream after the last sensor
  double reduction_peak = 0;      ///< the same at the peak of spatial growth
  double reduction_min = 0, reduction_max = 0;  ///< over the growth band
  double reduction_min_omega = 0;                ///< where reduction_min is
  double downstream_x = 0;
  double peak_effort = 0;         ///< max over omega of max_j |q_j| / |shear at the upstream sensor|
  std::vector<ProbeReduction> probes;
  /// The frequencies design.json lists the probes' reductions at: the growth band widened by half
  /// its width on each side (clipped to the analysis range), so that the band's edges and what
  /// lies just outside them (where a packet still carries energy) are seen.
  double listed_lo = 0, listed_hi = 0;
  GrowthBand band;                ///< the growth band the reductions are measured over
  double growth_peak_omega = 0;   ///< the analysis frequency nearest band.peak
  double disturbance_pair = 0;    ///< x0 of the disturbing pair (DesignParameters::disturbance_pair)
};
/// Purpose  Stage 9: shear along the channel for a panel-pair disturbance upstream, without and
///          with the (physical-unit) controller K, from the channel's exact responses (Figs. 9-11).
ClosedLoopAnalysis closed_loop_analysis(const PairResponse& pair, const Geometry& g, const DesignParameters& p,
                                        const control::StateSpace& K_physical, const GrowthBand& band,
                                        bool keep_fields = true);
/// The pair response on the analysis grid (frequencies of DesignParameters::analysis_*).
PairResponse analysis_response(const channel::ModelParameters& channel, const Geometry& g,
                               const DesignParameters& p, bool progress);

}  // namespace hinflow::design
