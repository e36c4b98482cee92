#pragma once
// hinflow::design — the paper's robust H-infinity design from the channel's frequency data.
//
// Purpose
//   run_design() carries out Sections II-B, II-C, III-A and III-B of the paper on top of the
//   generic control stage, for any configuration (Reynolds number, numbers of sensors and
//   pairs, spacings): the stages are in stages.hpp, each with its own result and test.
//
// The optimisation problems that are solved (and why they are well posed)
//   Model set (22): G = M^{-1} N (normalised LCF of the fitted model, design units), W1 = diag(q1)
//   constant, W2 = diag(q2) w2(s) (band-pass), W3 = diag(q3) w3(s) (band-stop).
//   a) Uncertainty weight (Section II-B, "LMI"): with W2 and W3 fixed,
//        minimise trace S1   over diagonal S1 > 0,  W1 = W1' S1^{1/2},
//        subject to Lambda_i(S1) >= 0 at every frequency of every data set (Theorem 1, eq. (24)).
//      The paper also lets S2, S3 vary with the box eps <= S <= I; that problem is invariant under
//      (c S1, S2/c, S3/c) (lmi.hpp), so its optimum always lies on the box or the floor eps and is
//      decided by the cost weights and eps, not by the data (CHANGELOG.md, "Robust design": gamma 1.36,
//      0.945, 0.77 for eps = 1e-8, 1e-10, 1e-12). W2 is also the performance weight (z1 = W2 y) and
//      W3 the control penalty (z2 = W3 u), so they are fixed by the rules below, and the smallest W1
//      that keeps the data consistent is unique and interior: neither eps nor the box is active
//      (design.json "scalings.active_bounds" lists any that are).
//   b) Control penalty W3 (rule): see DesignParameters::control_penalty.
//   c) Performance level (rule): rho multiplies the performance inputs W4, W5, W6 of Fig. 7;
//        rho* = max { rho : the verified gamma_opt(rho) <= gamma_target }  (bisection, stages.hpp),
//      then the gamma-optimal controller at rho*. gamma < 1 guarantees robust stability for the
//      model set (22), which passes Theorem 1 at every frequency.
//   d) Weight placement (rule): the printed shapes w2, w3, W4 and the disturbance-fit band are for
//      the growth band [0.17, 0.27] of Re = 1e4; for another configuration their frequency axis is
//      scaled by band_centre / band_reference, the growth band found from the data (|F_2pi| > 1).
//   d2) Band width (a free choice, default the printed one): bandwidth = k stretches the shapes'
//      band in log frequency about band_reference before the shift of (d): every root magnitude
//      w_n of their quadratics moves to w_c (w_n / w_c)^k and a complex pair's damping is k times
//      as large (each resonance k times as wide in log frequency); W4 keeps its level at w_c, w2 and
//      w3 are normalised there as always. k > 1 asks the controller to act over a wider band; the
//      disturbance model F (the physics) is not touched. k = 1 is the paper's weights, bit for bit.
//   e) Downstream objective (rule, DesignParameters::objective = downstream): z1 also penalises the
//      shear at unmeasured points x_f = x_k + d_f past the last sensor x_k (objective_points, whole
//      multiples of 2 pi): z1_f = q_f w2(s) y_f, y_f = G_f u + F_f W4 w2, with G_f the rational fit of
//      the pairs -> shear at x_f (fit_rows, automatic order; design units like the sensor rows) and
//      F_f eq. (26) continued by d_f / 2pi further F_2pi stages (a point between two stages would need
//      a fractional power of F_2pi, which has no rational realisation: such points are rejected).
//      Weight: q_f = objective_weight * q2_k ||G_k(j w_c)|| / ||G_f(j w_c)|| (row norms of the fitted
//      models at the growth band centre w_c, where w2 = 1): at objective_weight = 1 one unit of control
//      moves the weighted shear of every far row as much as that of the last sensor's row, so a far row
//      neither dominates z1 by the spatial growth of the wave between x_k and x_f nor vanishes beside
//      it; objective_weight scales every far row relative to the sensor rows. The far rows are not
//      measured and carry no uncertainty input: the model set (22) and W1 stay those of the sensor
//      rows, and since the channel w1 -> [z1 sensors; z2] is a sub-block of the channel w1 -> z that
//      gamma bounds, gamma < 1 still guarantees robust stability. The control penalty (rule b) keeps
//      its reference, the weighted shear at the sensors.
// Readings of the printed text (garbled in extraction)
//   - (24): the off-diagonal blocks are (M G - N) and its conjugate transpose (validation.hpp).
//   - w3(s) = 5.12e5 W4(s)^{-3}: a 12th-order band-stop, as the text says W3 must be.
//   - z1 = W2 y_shear and z2 = W3 u: the "filtered shear measurements and controls" are the
//     coprime-factor uncertainty outputs, so that gamma < 1 guarantees robust stability; this is also
//     the only reading that gives the stated plant order 142.
//   - The printed gains (w2: 2.8e4, Q1, Q2, Q3) are levels, which rule (c) and the LMI (a) absorb:
//     only the shapes enter the design. paper_weights_check() tests the printed weights themselves in
//     several readings of their units (design.json "paper_weights").
// References
//   Baramov, Tutty & Rogers, IEEE TCST 12(1), 2004, eqs. (21)–(26), Theorem 1, Figs. 6–11.
#include <string>
#include <vector>

#include "hinflow/channel/freqresp.hpp"
#include "hinflow/control/statespace.hpp"
#include "hinflow/control/robustness.hpp"
#include "hinflow/design/stages.hpp"
#include "hinflow/io/config.hpp"
#include "hinflow/io/json.hpp"

namespace hinflow::design {

/// What z1 of Fig. 7 penalises: the shear at the k sensors (the paper), or also at unmeasured
/// points downstream of the last sensor (rule (e)).
enum class Objective { Sensors, Downstream };
Objective parse_objective(const std::string& name);  ///< "sensors" | "downstream"; InputError naming design.objective
std::string objective_name(Objective o);

struct DesignParameters {
  // ---- geometry, eq. (21) and Section II-C
  int sensors = 4;                       ///< k: shear sensors whose shear is penalised
  int pairs = 4;                         ///< m: panel pairs (controls)
  double sensor_spacing = 2 * M_PI;      ///< delta_s
  double pair_spacing = 2 * M_PI;        ///< delta_p
  double first_sensor = 2.3 * M_PI;      ///< x of eq. (21): sensor 1 relative to x0 of pair 1
  double upstream_sensor = 4 * M_PI;     ///< the extra sensor, this far upstream of sensor 1
  // ---- objective (z1 of Fig. 7, rule (e))
  Objective objective = Objective::Sensors;
  /// Objective::Downstream: distances past the last sensor of the penalised unmeasured points
  /// (positive whole multiples of 2 pi, on the data's output grid).
  std::vector<double> objective_points = {10 * M_PI, 20 * M_PI};
  /// The far rows' weight relative to rule (e)'s: q_f = objective_weight * q2_k ||G_k|| / ||G_f|| at w_c.
  double objective_weight = 1.0;
  // ---- row fits (Section II-B)
  /// One order per row, or empty: automatic (smallest even order in [order_min, order_max] with a
  /// relative error in the error band <= fit_tolerance). Default: the paper's 8, 10, 12, 16 for
  /// k = 4 (read_design_parameters uses automatic orders for other k unless given).
  std::vector<int> row_orders = {8, 10, 12, 16};
  int order_min = 6, order_max = 24;
  double fit_tolerance = 0.03;
  double error_band_lo = 0.03, error_band_hi = 0.4;   ///< where fit errors are measured
  /// Starting poles of the row fits (one list per row; a row whose list does not have its
  /// order's length starts from the default). Set by a design study from the neighbouring
  /// point's DesignResult::row_poles; empty for a single design.
  std::vector<std::vector<std::complex<double>>> warm_start_poles;
  // ---- disturbance model (Section II-C)
  double disturbance_x = 86 * M_PI;      ///< x - x0 where F_2pi(jw, x) is evaluated
  int disturbance_order = 4;
  double disturbance_lo = 0.15, disturbance_hi = 0.3;  ///< fitting band at Re = 1e4 (shifted, rule d)
  /// A cascade's downstream block: the closedloop.h5 of the block upstream of this one; its
  /// residual spectrum shapes the disturbance (stages.hpp ResidualSpectrum). "": the inlet's wave.
  std::string residual_file;
  int residual_order = 8;  ///< order of the fit of the residual transmission T(s)
  // ---- weights (Section III-A)
  /// Frequency placement (rule d): band_reference = sqrt(0.17 * 0.27), the centre of the growth
  /// band the printed weights were made for; band_shift = false keeps the printed axis.
  bool band_shift = true;
  double band_reference = 0.21424285285628;
  double bandwidth = 1.0;  ///< rule (d2): the weights' band stretched by this factor in log frequency
  /// Units of the shear in the design: the design sees G / shear_scale. The normalised coprime
  /// factorisation (22) is not scale invariant, so this is a modelling choice. 0 (default): the
  /// rule shear_scale = Re, i.e. the design works with the wall shear STRESS tau_w / (rho U0^2) =
  /// (1/Re) du/dy rather than the velocity gradient du/dy (at Re = 1e4 the plant gains are then
  /// O(1) in the growth band: singular values ~0.03 .. 4.3). Exports are in physical du/dy.
  double shear_scale = 0;
  std::vector<double> q2 = {1.0};        ///< W2 = diag(q2) w2: one value for all sensors, or k values
  /// Control penalty (rule b): W3 = diag(q3) w3 with q3_j = c_j ||diag(q2) G(j w_c) e_j||: |W3_jj|
  /// is c_j times the weighted shear that pair j produces at the sensors, at the growth band centre
  /// w_c (w3 normalised to 1 there): the relative price of control in the band. W3 is also the
  /// input-uncertainty weight of (22): a smaller penalty frees the controller but forces a larger W1
  /// (Theorem 1), until the robust-stability channel alone exhausts gamma_target. Empty (default,
  /// "auto"): one c for all pairs, chosen to MAXIMISE rho* (the performance weighting reachable with
  /// gamma <= gamma_target): decade steps from penalty_start while rho* grows, then the better of
  /// best +- 1/2 and then +- 1/4 decade (design.json "control_penalty_search"). One value for all
  /// pairs, or m values.
  std::vector<double> control_penalty;
  double penalty_start = 1e-4;           ///< first c of the search (a study passes its neighbour's)
  double penalty_rho_tolerance = 0.05;   ///< rho bisection tolerance inside the search
  double w5 = 20 * std::sqrt(2.0);       ///< noise on the upstream sensor (printed W5)
  double w6 = 20.0;                      ///< noise on sensors 1..k (printed W6 = 20 I)
  // ---- uncertainty LMI (rule a)
  double lmi_prime = 1e3;                ///< W1' = lmi_prime (the LMI returns S1 <= 1 inside it)
  double lmi_epsilon = 1e-10;            ///< 0 < eps <= S1 (never active at a well-posed optimum)
  // ---- performance level (rule c) and synthesis
  double gamma_target = 0.95;
  double rho = 0;                        ///< > 0: use this performance weighting, no bisection
  double rho_tolerance = 0.01;           ///< relative bracket of the bisection
  double rho_min = 1e-4, rho_max = 1e4;
  double gamma_tolerance = 1e-4;         ///< relative gap of the gamma-optimal search
  /// false (default): the controller is the verified central controller at gamma_target and rho*
  /// (the last feasible probe); true: the gamma-optimal controller at rho*.
  bool gamma_optimal = false;
  // ---- reduction (Section III-A: closed-loop-aware reduction)
  std::vector<int> reduced_orders = {32, 24};
  std::vector<control::ReductionMethod> reduction_methods = {
      control::ReductionMethod::Performance, control::ReductionMethod::ClosedLoop,
      control::ReductionMethod::Hankel};  ///< the first is primary
  /// Method "performance": gamma_p / gamma of the parametrisations tried (the best verified is kept).
  std::vector<double> performance_levels = {1.005, 1.01, 1.02, 1.05, 1.1};
  bool smallest_order = true;            ///< also search the smallest order with gamma < 1
  /// Refine each closed-loop reduction by fixed-order H-infinity descent (refine_controller in
  /// control/controller_reduction.hpp); costly (minutes per order at the paper size), off by default.
  bool refine_reduced = false;
  int refine_rounds = 6, refine_iterations = 80;
  bool paper_weights_check = true;       ///< design.json "paper_weights" (4 sensors, 4 pairs only)
  // ---- closed-loop analysis (Section III-B)
  double disturbance_pair = -80 * M_PI;  ///< x0 of the disturbing pair relative to x0 of pair 1
  double analysis_lo = 0.1, analysis_hi = 0.35;
  int analysis_points = 101;
  double analysis_downstream = 20 * M_PI;  ///< Fig. 11 and the reduction factor: this far after the last sensor
  /// Unmeasured probes of the analysis, this far past the last sensor (design.json
  /// "closed_loop_analysis.probes", beside the sensors); each at most analysis_downstream + 10 pi.
  std::vector<double> analysis_probes = {10 * M_PI, 20 * M_PI};
  /// A controller that amplifies the shear downstream of the last sensor (downstream_check) fails
  /// the design (exit 5, design.json status) when true, or only warns (design.analysis.amplification).
  bool amplification_fails = true;
  // ---- robustness to the Reynolds number (optional)
  /// Further Reynolds numbers whose data the model set must also cover (Theorem 1 on all).
  std::vector<double> cover_re;
  /// Further Reynolds numbers whose disturbance model F(s) (eq. (26)) enters the plant as an
  /// extra disturbance input (robust performance: the feedforward must suit every one).
  std::vector<double> disturbance_re;
  /// Reynolds numbers at which the finished controller is analysed: nu-gap certificate of
  /// stability and the linear downstream reduction (design.json "reynolds_robustness").
  std::vector<double> analyse_re;

  /// The shear scale actually used (rule when shear_scale = 0).
  double shear_scale_for(double re) const { return shear_scale > 0 ? shear_scale : re; }
};

/// Reads [design] (defaults as above); InputError naming the key for bad values.
DesignParameters read_design_parameters(io::Config& cfg);

// ---- weights of Section III-A, printed (unshifted) ------------------------------------------------
/// The weights' band stretched in log frequency about `centre` (printed axis) by `factor`: every
/// root magnitude omega_n of the shapes' quadratics moves to centre (omega_n / centre)^factor and
/// every complex pair's damping is multiplied by factor (rule (d2)); factor 1: the printed shapes.
struct BandStretch {
  double factor = 1.0;
  double centre = 0;  ///< in the printed axis (design_weights: DesignParameters::band_reference); unused at factor 1
};
control::StateSpace weight_w2(double gain, const BandStretch& stretch = {});  ///< 6th order band-pass, printed gain 2.8e4
control::StateSpace weight_W4(const BandStretch& stretch = {});  ///< 4th order; its level at the centre kept
control::StateSpace weight_w3(const BandStretch& stretch = {});  ///< 5.12e5 W4^{-3}, 12th order (band-stop)
control::StateSpace fit_weight();            ///< (30 s + 1)/(2.5 s + 1)^2
/// g(s / a): the frequency axis of g scaled by a (a > 1 moves features to higher frequency).
control::StateSpace frequency_scaled(const control::StateSpace& g, double a);

/// One Reynolds number of the robustness analysis (design.robustness.analyse_re).
struct ReynoldsPoint {
  double re = 0;
  double model_set_worst_ratio = 0;  ///< Theorem 1 on the data at re with the design's model set
  bool in_model_set = false;         ///< ratio <= 1 + kModelSetRatioTolerance
  control::NuGap gap;                ///< nominal measured model against the data at re
  bool certified_stable = false;     ///< (guaranteed and in the model set) or gap < b(P22, K)
  ClosedLoopAnalysis analysis;       ///< the downstream reduction at re (no fields kept)
  double growth_peak_omega = 0;      ///< of the disturbance model at re
  std::string analysis_error;        ///< non-empty: no analysis at re (e.g. no growth there)
};
struct ReynoldsRobustness {
  double stability_margin_b = 0;     ///< b(P22, K) of the nominal loop
  std::vector<ReynoldsPoint> points;  ///< in the order of design.robustness.analyse_re
  bool has_interval = false;         ///< some Re around the design's is certified
  double certified_lo = 0, certified_hi = 0;
  bool nominal_certified = false;
};

/// One reading of the printed weights' units (paper_weights_check).
struct PaperReading {
  std::string input, shear;
  double w2_gain = 0, worst_norm_ratio = 0, worst_omega = 0;
  bool passes_theorem_1 = false;
  bool synthesised = false;  ///< the printed design was synthesised (readings that pass)
  double gamma = 0;          ///< its gamma (when synthesised without error)
  std::string synthesis_error;
};
struct PaperWeightsCheck {
  bool applicable = false;   ///< 4 sensors and 4 pairs
  std::vector<PaperReading> readings;
  int closest = -1;          ///< the reading with the smallest Theorem 1 ratio
  bool any_passes = false;
  double seconds = 0;
};

/// The numbers of a reduced controller's closed loop beside its norms (stage 8's controllers
/// analysed like the full-order one, stage 9).
struct ReducedAnalysis {
  bool analysed = false;     ///< the loop is stable and was analysed
  ClosedLoopAnalysis analysis;
};

/// Everything a design computes, typed; design.json is written from it by design_report()
/// (design_json.cpp), the one place that knows the file's layout.
struct DesignResult {
  DesignParameters parameters;          ///< as used
  bool guaranteed = false;              ///< gamma < 1, closed loop stable: robust stability for (22)
  std::string status;                   ///< "ok", or why there is no guarantee or why the design fails downstream
  /// The controller amplifies the shear downstream of the last sensor somewhere in the growth band
  /// (downstream_check; warnings says where and why); with parameters.amplification_fails the
  /// design has failed.
  bool amplifies = false;
  double shear_scale = 1;
  control::StateSpace plant;            ///< PHYSICAL units (measurements in du/dy), see stages.hpp
  control::StateSpace controller;       ///< physical units
  std::vector<ReducedController> reduced;  ///< design units inside; written out physical
  std::vector<ReducedAnalysis> reduced_analysis;  ///< one per reduced
  int nmeas = 0, ncon = 0;
  // the stages' results
  Geometry geometry;
  DisturbanceModel disturbance;
  ResidualSpectrum residual;            ///< design.disturbance.residual (empty: none)
  std::vector<std::pair<double, DisturbanceModel>> disturbance_extra;  ///< by design.robustness.disturbance_re
  RowFits fits, far_fits;               ///< far_fits: the downstream objective's rows (empty otherwise)
  PenaltyChoice penalty;                ///< the control penalty and the uncertainty model (stage 5)
  PerformanceLevel performance;         ///< stages 6-7 (design plant and controller, design units)
  ClosedLoopAnalysis analysis;          ///< stage 9, the full-order controller
  ReynoldsRobustness robustness;        ///< empty points when design.robustness.analyse_re is empty
  bool has_paper_weights = false;
  PaperWeightsCheck paper_weights;
  std::vector<std::pair<std::string, double>> stage_seconds;
  double seconds_total = 0;
  control::FrequencyResponse mimo_data;  ///< the fitted data, design units (design_data.h5)
  Weights weights;
  std::vector<std::string> warnings;    ///< design.json "warnings": see downstream_check
  /// The design meets its purpose: the guarantee, and no amplification downstream unless allowed.
  bool succeeded() const { return guaranteed && !(amplifies && parameters.amplification_fails); }
  /// The verified gamma of the full-order controller.
  double gamma() const { return performance.hinf.gamma; }
  /// Poles of each row fit (the warm start of a neighbouring design).
  std::vector<std::vector<std::complex<double>>> row_poles() const;
};

/// design.json: every entry, in its order, from the typed result.
io::Json design_report(const DesignResult& r);
/// design.json's pieces that other files repeat: the closed-loop analysis ("closed_loop_analysis"),
/// its probes ("probes", also per reduced controller and per Reynolds number), the printed weights.
io::Json analysis_json(const ClosedLoopAnalysis& a);
io::Json probes_json(const ClosedLoopAnalysis& a);
io::Json paper_weights_json(const PaperWeightsCheck& c);
io::Json robustness_json(const ReynoldsRobustness& r);

/// Row fits that stopped before converging, and whether the remaining mismatch is harmless for
/// the guarantee, which it is when Theorem 1 holds on the data at every validation frequency.
struct UnconvergedFits {
  std::vector<int> rows;        ///< 1-based; empty when every row converged
  double worst_error = 0;       ///< largest relative error in the error band among them
  bool covered = false;         ///< Theorem 1 holds on the data (validation all consistent)
  std::size_t frequencies = 0;  ///< of the validation
  double worst_norm_ratio = 0;  ///< of the validation
};
UnconvergedFits unconverged_fits(const RowFits& fits, const UncertaintyModel& u);

/// Whether a design keeps its purpose downstream, from the closed-loop analysis (stage 9): the
/// worst reduction factor over the growth band at the unmeasured probes past the last sensor
/// (design.analysis.probes) and at the point design.analysis.downstream past it. Below 1 at any
/// of them, the controller amplifies the shear downstream of the block: `amplifies`, and a
/// message giving every such point (factor, where, at which omega) and the likely cause with what
/// to change (pairs whose panels reach past the last sensor, where the sensor objective cannot see
/// them, reach being how far a pair's panels extend downstream of its x0; or the downstream
/// objective's weight). The fed-back sensors 1..k are checked too, but only warned about: they
/// lie inside the block, where the one norm of z1 may trade one against the others and a sensor
/// above a pair's panels sees that pair's near field. The upstream sensor, upstream of every
/// pair, is not checked. The growth band is the frequencies at which the uncontrolled wave grows;
/// outside it the wave decays and design.json lists the margin without requiring it.
struct DownstreamCheck {
  bool amplifies = false;             ///< downstream of the last sensor (fails the design unless "warn")
  std::vector<std::string> messages;  ///< design.json "warnings"; empty when reduced everywhere
};
DownstreamCheck downstream_check(const ClosedLoopAnalysis& analysis, const Geometry& g, const DesignParameters& p,
                                 double reach);

/// Runs the stages; writes nothing. progress: print stage names to stderr.
DesignResult run_design(const channel::ModelParameters& channel, const DesignParameters& p,
                        const std::vector<double>& omega, bool progress = true);

/// The file name (without extension) write_design gives a reduced controller: the primary
/// method's by order alone (controller_32), the others by method and order.
std::string controller_file_name(const ReducedController& r);

/// Writes plant/controller(.mat, .h5), design.json, closedloop.h5, design_data.h5 to dir.
void write_design(const std::string& dir, const DesignResult& r, const std::string& resolved_toml);

/// [upstream; sensors] <- pairs from a channel's data, in design units (the measured plant P22).
control::FrequencyResponse measured_data(const ChannelData& d, double shear_scale);
/// The controller (design units) at other Reynolds numbers (p.analyse_re), two certificates of
/// closed-loop stability there and the downstream reduction:
///   - the model set (22) covers the data at Re (Theorem 1, worst ratio <= 1: unc and w as designed);
///     with gamma < 1 the loop is then robustly stable there (the design's own guarantee);
///   - the nu-gap between the nominal measured model and the data there below b(P22, K).
ReynoldsRobustness reynolds_robustness(const channel::ModelParameters& channel, const DesignParameters& p,
                                       const control::StateSpace& plant, const control::StateSpace& controller,
                                       int nmeas, int ncon, double shear_scale, const std::vector<double>& omega,
                                       bool progress, const UncertaintyModel& unc, const Weights& w, bool guaranteed);

/// The printed weights of Section III-A tested on the data in several readings of their units
/// (shear as du/dy or as (1/Re) du/dy, w2 gain 2.8e4 as printed, 2.8 or 2.8e-4, input u or q):
/// Theorem 1 worst ratio for each, and gamma of the printed design in the readings that pass.
PaperWeightsCheck paper_weights_check(const ChannelData& data, const RowFits& fits, const DisturbanceModel& d,
                                      const DesignParameters& p, double re, bool synthesise);

}  // namespace hinflow::design
