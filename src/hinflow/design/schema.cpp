#include "hinflow/design/schema.hpp"

#include <cmath>

#include "hinflow/channel/model.hpp"
#include "hinflow/design/cascade.hpp"
#include "hinflow/design/design.hpp"

namespace hinflow::design {
namespace {

// The defaults are DesignParameters' own (each exists once); lengths as a user writes them (io::length_text).
std::vector<std::string> length_texts(const std::vector<double>& xs) {
  std::vector<std::string> out;
  for (double x : xs) out.push_back(io::length_text(x));
  return out;
}

std::vector<long> longs(const std::vector<int>& v) { return {v.begin(), v.end()}; }

std::vector<std::string> method_names(const std::vector<control::ReductionMethod>& ms) {
  std::vector<std::string> out;
  for (auto m : ms) out.push_back(control::reduction_method_name(m));
  return out;
}

}  // namespace

const io::Section& config_section() {
  static const io::Section section = [] {
    const DesignParameters d;
    io::Section s("design", "robust H-infinity design, Sections II-B to III-B (hinflow design)");
    s.integer("sensors", d.sensors, "k of eq. (21): shear sensors whose shear is penalised").at_least(1).at_most(16);
    s.integer("pairs", d.pairs, "m of eq. (21): panel pairs (controls)").at_least(1).at_most(16);
    s.length("sensor_spacing", d.sensor_spacing, "delta_s: distance between neighbouring sensors").above(0);
    s.length("pair_spacing", d.pair_spacing, "delta_p: distance between neighbouring panel pairs").above(0);
    s.length("first_sensor", d.first_sensor, "x of eq. (21): sensor 1 relative to x0 of pair 1 (multiples of 5 delta)");
    s.length("upstream_sensor", d.upstream_sensor, "the extra sensor, this far upstream of sensor 1 (Section II-C)").above(0);
    s.string("objective", objective_name(d.objective), {"sensors", "downstream"},
             "what z1 of Fig. 7 penalises: the shear at the sensors (the paper), or also at unmeasured points "
             "downstream of the last sensor (rule (e) of design.hpp)");
    s.strings("objective_points", length_texts(d.objective_points),
              "objective = \"downstream\": distances past the last sensor of the penalised unmeasured points, "
              "each a positive whole multiple of 2pi (whole F_2pi stages of eq. (26)) on the output grid (5 delta)");
    s.number("objective_weight", d.objective_weight,
             "objective = \"downstream\": the far rows' weight relative to rule (e)'s, q_f = objective_weight "
             "q2_k ||G_k(j w_c)|| / ||G_f(j w_c)|| (1: a unit of control moves each far row's weighted shear as much "
             "as the last sensor's)")
        .above(0);
    s.auto_per_channel_integers("row_orders", longs(d.row_orders), "design.sensors",
                                "orders of the row fits; \"auto\" (the default for design.sensors != 4): the "
                                "smallest that reaches fit.tolerance")
        .at_least(1);
    s.number("error_band_lo", d.error_band_lo, "fit errors are measured over [error_band_lo, error_band_hi]").at_least(0);
    s.number("error_band_hi", d.error_band_hi, "upper end of the error band (> error_band_lo)");
    s.number("gamma_target", d.gamma_target,
             "rule (c): the largest performance weighting rho with verified gamma <= this (gamma < 1: robust stability)")
        .above(0)
        .below(1);
    s.number("rho", d.rho, "> 0: use this rho (gamma-optimal), no search; 0: the largest rho with gamma <= gamma_target")
        .at_least(0);
    s.number("rho_tolerance", d.rho_tolerance, "relative bracket of the rho bisection").above(0).below(1);
    s.number("rho_min", d.rho_min, "smallest performance weighting rho the search tries (below it: no rho reaches gamma_target)")
        .above(0);
    s.number("rho_max", d.rho_max, "largest performance weighting rho the search tries (> rho_min)").above(0);
    s.boolean("gamma_optimal", d.gamma_optimal,
              "true: the gamma-optimal controller at rho*; false: the verified one at gamma_target");
    s.number("gamma_tolerance", d.gamma_tolerance, "relative gap of the gamma-optimal search").above(0).below(0.5);
    s.boolean("paper_weights_check", d.paper_weights_check,
              "design.json \"paper_weights\": the printed weights in several unit readings (4 sensors, 4 pairs only)");

    s.table("fit", "automatic row orders (row_orders = \"auto\")");
    s.integer("fit.order_min", d.order_min, "smallest even order tried").at_least(1);
    s.integer("fit.order_max", d.order_max, "largest order tried (>= order_min)").at_least(1);
    s.number("fit.tolerance", d.fit_tolerance, "relative error in the error band to reach").above(0).below(1);

    s.table("disturbance", "F_2pi of eq. (25) and F(s) of eq. (26)");
    s.length("disturbance.x", d.disturbance_x, "x - x0 where F_2pi(jw, x) = G(x + 2pi)/G(x) is taken (\"x ~ 100 pi\")");
    s.integer("disturbance.order", d.disturbance_order, "order of the fit of F_2pi").at_least(1);
    s.number("disturbance.omega_lo", d.disturbance_lo, "fitting range at Re = 1e4 (moved with the growth band, rule (d))").above(0);
    s.number("disturbance.omega_hi", d.disturbance_hi, "upper end of the fitting range (> omega_lo)");
    s.string("disturbance.residual", d.residual_file, {},
             "cascaded blocks: the closedloop.h5 (hinflow design) of the block upstream of this one; the disturbance "
             "is then shaped by that block's residual transmission T = Zc / Zu far behind it, normalised to 1 at its "
             "worst over the growth band (stages.hpp ResidualSpectrum); \"\": the inlet's wave");
    s.integer("disturbance.residual_order", d.residual_order, "order of the fit of T(s)").at_least(1);

    s.table("weights", "Section III-A: the printed shapes; their levels by the rules of design.hpp");
    s.boolean("weights.band_shift", d.band_shift,
              "rule (d): scale the weights' frequency axis to this configuration's growth band");
    s.number("weights.bandwidth", d.bandwidth,
             "rule (d2): the band of w2, w3, W4 stretched by this factor in log frequency about the growth band "
             "centre (root magnitudes w_c (w_n / w_c)^k, resonance dampings times k); 1: the printed shapes")
        .above(0);
    s.number("weights.shear_scale", d.shear_scale,
             "units of the design's shear; 0: the rule shear_scale = Re (wall stress (1/Re) du/dy)")
        .at_least(0);
    s.per_channel("weights.q2", d.q2, "design.sensors",
                  "W2 = diag(q2) w2(s) (w2 normalised to 1 at the growth band centre)")
        .above(0);
    s.auto_per_channel("weights.control_penalty", d.control_penalty, "design.pairs",
                       "rule (b): W3 = c ||diag(q2) G e_j|| w3(s); \"auto\": one c maximising rho*")
        .above(0);
    s.number("weights.penalty_start", d.penalty_start, "first c of the \"auto\" search").above(0);
    s.number("weights.penalty_rho_tolerance", d.penalty_rho_tolerance,
             "relative bracket of the rho bisections inside the \"auto\" search (coarser than rho_tolerance: the "
             "search compares c, stage 7 then finds rho* to rho_tolerance)")
        .above(0)
        .below(1);
    s.number("weights.w5", d.w5, "20 sqrt(2): noise on the upstream sensor (printed W5; D21 full row rank)")
        .above(0);
    s.number("weights.w6", d.w6, "noise on sensors 1..k (printed W6 = 20 I; D21 full row rank)").above(0);

    s.table("lmi", "rule (a): minimise trace S1 subject to Theorem 1, W2 and W3 fixed");
    s.number("lmi.prime", d.lmi_prime, "W1' = prime I (enlarged automatically if the data need more)").above(0);
    s.number("lmi.epsilon", d.lmi_epsilon,
             "0 < epsilon <= S1 (never active at the optimum: design.json scalings.active_bounds)")
        .above(0)
        .below(1);

    s.table("reduction", "reduced controllers, each verified in the closed loop");
    s.integers("reduction.orders", longs(d.reduced_orders), "orders of the reduced controllers").at_least(1);
    s.strings("reduction.methods", method_names(d.reduction_methods),
              "performance (weighted by the parametrisation of the suboptimal controllers), closed_loop "
              "(weighted by the loop, first order), sb16ad (SLICOT), hankel, balanced (unweighted); the first is "
              "the primary method: its controllers are controller_<order>.mat, the others controller_<method>_<order>.mat")
        .choices = {"performance", "closed_loop", "sb16ad", "hankel", "balanced"};
    s.numbers("reduction.performance_levels", d.performance_levels,
              "method performance: the levels gamma_p / gamma of the parametrisation tried; at each order the "
              "reduced controller with the smallest verified gamma is kept")
        .above(1);
    s.boolean("reduction.smallest_order", d.smallest_order,
              "also find the smallest order with gamma < 1 by the primary method (performance or closed_loop)");
    s.boolean("reduction.refine", d.refine_reduced,
              "refine each closed-loop or performance reduction by fixed-order H-infinity descent (slow: minutes per controller at the paper size)");
    s.integer("reduction.refine_rounds", d.refine_rounds, "rounds of the refinement (each restarts from the best verified controller)").at_least(1);
    s.integer("reduction.refine_iterations", d.refine_iterations, "descent iterations per round").at_least(1);

    s.table("analysis", "closed-loop frequency analysis (Figs. 9-11)");
    s.length("analysis.disturbance_pair", d.disturbance_pair, "x0 of the disturbing panel pair relative to x0 of pair 1");
    s.number("analysis.omega_lo", d.analysis_lo, "lowest frequency of the analysis").above(0);
    s.number("analysis.omega_hi", d.analysis_hi, "highest frequency of the analysis (> omega_lo)");
    s.integer("analysis.points", d.analysis_points, "frequencies of the analysis").at_least(2);
    s.length("analysis.downstream", d.analysis_downstream,
             "Fig. 11 and the reduction factor: this far downstream of the last sensor");
    s.strings("analysis.probes", length_texts(d.analysis_probes),
              "unmeasured probes, distances past the last sensor (lengths, e.g. \"10pi\"; multiples of 5 channel.delta, "
              "each at most analysis.downstream + 10 pi): design.json lists the reduction there and at every sensor per omega");
    s.string("analysis.amplification", d.amplification_fails ? "fail" : "warn", {"fail", "warn"},
             "a controller that amplifies the shear (reduction factor < 1) somewhere in the growth band downstream of "
             "the last sensor (at analysis.probes or analysis.downstream): \"fail\": the design fails (exit 5, every "
             "output written, design.json status says where and why); \"warn\": a warning on stderr and in design.json");

    s.table("robustness", "robustness to the Reynolds number (optional)");
    s.numbers("robustness.cover_re", d.cover_re,
              "further Reynolds numbers whose data the model set must also cover (Theorem 1 on all)")
        .above(0);
    s.numbers("robustness.disturbance_re", d.disturbance_re,
              "further Reynolds numbers whose disturbance model F(s) enters as an extra disturbance input")
        .above(0);
    s.numbers("robustness.analyse_re", d.analyse_re,
              "Reynolds numbers where the finished controller is analysed (nu-gap certificate, reduction)")
        .above(0);
    s.check([](io::Config& c) { read_design_parameters(c); });
    return s;
  }();
  return section;
}

const io::Section& cascade_section() {
  static const io::Section section = [] {
    const CascadeParameters d;
    io::Section s("cascade",
                  "N copies of the design's control block along the channel, each with its own controller: the "
                  "coupled linear closed loop of all blocks (hinflow cascade; docs/design.md \"Cascaded blocks\")");
    s.strings("shifts", length_texts(d.shifts),
              "one per block: its shift along x relative to the design geometry (lengths, e.g. \"40pi\"; strictly "
              "increasing, multiples of 5 channel.delta; the first may be any value, 0: the design's own place). "
              "Blocks must not overlap: a block spans its upstream sensor (or first panel) to its last sensor (or "
              "last panel), 10pi for the paper's geometry")
        .non_empty();
    s.strings("controllers", d.controllers,
              "physical-unit controllers (.mat or .h5, as hinflow design writes controller.mat): one for every "
              "block, or one per block; inputs [upstream, sensors 1..k], outputs the m pumps")
        .non_empty();
    s.computed("x_end", io::KeyType::Length, "the last block's last sensor + design.analysis.downstream",
               "end of the analysis along x (relative to x0 of the design's pair 1), past the last block: where "
               "the total attenuation and the coupling are measured");
    s.check([](io::Config& c) {
      if (!c.table().contains("cascade")) return;  // only a configuration that asks for a cascade
      const auto chan = channel::read_model_parameters(c);
      const auto p = read_design_parameters(c);
      read_cascade_parameters(c, chan, p);
    });
    return s;
  }();
  return section;
}

}  // namespace hinflow::design
