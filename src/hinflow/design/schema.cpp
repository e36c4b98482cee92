#include "hinflow/design/schema.hpp"

#include <cmath>

#include "hinflow/design/design.hpp"

namespace hinflow::design {

const io::Section& config_section() {
  static const io::Section section = [] {
    io::Section s("design", "robust H-infinity design, Sections II-B to III-B (hinflow design)");
    s.integer("sensors", 4, "k of eq. (21): shear sensors whose shear is penalised").at_least(1).at_most(16);
    s.integer("pairs", 4, "m of eq. (21): panel pairs (controls)").at_least(1).at_most(16);
    s.length("sensor_spacing", "2pi", "delta_s: distance between neighbouring sensors").above(0);
    s.length("pair_spacing", "2pi", "delta_p: distance between neighbouring panel pairs").above(0);
    s.length("first_sensor", "2.3pi", "x of eq. (21): sensor 1 relative to x0 of pair 1 (multiples of 5 delta)");
    s.length("upstream_sensor", "4pi", "the extra sensor, this far upstream of sensor 1 (Section II-C)").above(0);
    s.string("objective", "sensors", {"sensors", "downstream"},
             "what z1 of Fig. 7 penalises: the shear at the sensors (the paper), or also at unmeasured points "
             "downstream of the last sensor (rule (e) of design.hpp)");
    s.strings("objective_points", {"10pi", "20pi"},
              "objective = \"downstream\": distances past the last sensor of the penalised unmeasured points, "
              "each a positive whole multiple of 2pi (whole F_2pi stages of eq. (26)) on the output grid (5 delta)");
    s.number("objective_weight", 1.0,
             "objective = \"downstream\": the far rows' weight relative to rule (e)'s, q_f = objective_weight "
             "q2_k ||G_k(j w_c)|| / ||G_f(j w_c)|| (1: a unit of control moves each far row's weighted shear as much "
             "as the last sensor's)")
        .above(0);
    s.auto_per_channel_integers("row_orders", {8, 10, 12, 16}, "design.sensors",
                                "orders of the row fits; \"auto\" (the default for design.sensors != 4): the "
                                "smallest that reaches fit.tolerance")
        .at_least(1);
    s.number("error_band_lo", 0.03, "fit errors are measured over [error_band_lo, error_band_hi]").at_least(0);
    s.number("error_band_hi", 0.4, "upper end of the error band (> error_band_lo)");
    s.number("gamma_target", 0.95,
             "rule (c): the largest performance weighting rho with verified gamma <= this (gamma < 1: robust stability)")
        .above(0)
        .below(1);
    s.number("rho", 0.0, "> 0: use this rho (gamma-optimal), no search; 0: the largest rho with gamma <= gamma_target")
        .at_least(0);
    s.number("rho_tolerance", 0.01, "relative bracket of the rho bisection").above(0).below(1);
    s.boolean("gamma_optimal", false,
              "true: the gamma-optimal controller at rho*; false: the verified one at gamma_target");
    s.number("gamma_tolerance", 1e-4, "relative gap of the gamma-optimal search").above(0).below(0.5);
    s.boolean("paper_weights_check", true,
              "design.json \"paper_weights\": the printed weights in several unit readings (4 sensors, 4 pairs only)");

    s.table("fit", "automatic row orders (row_orders = \"auto\")");
    s.integer("fit.order_min", 6, "smallest even order tried").at_least(1);
    s.integer("fit.order_max", 24, "largest order tried (>= order_min)").at_least(1);
    s.number("fit.tolerance", 0.03, "relative error in the error band to reach").above(0).below(1);

    s.table("disturbance", "F_2pi of eq. (25) and F(s) of eq. (26)");
    s.length("disturbance.x", "86pi", "x - x0 where F_2pi(jw, x) = G(x + 2pi)/G(x) is taken (\"x ~ 100 pi\")");
    s.integer("disturbance.order", 4, "order of the fit of F_2pi").at_least(1);
    s.number("disturbance.omega_lo", 0.15, "fitting range at Re = 1e4 (moved with the growth band, rule (d))").above(0);
    s.number("disturbance.omega_hi", 0.3, "upper end of the fitting range (> omega_lo)");

    s.table("weights", "Section III-A: the printed shapes; their levels by the rules of design.hpp");
    s.boolean("weights.band_shift", true,
              "rule (d): scale the weights' frequency axis to this configuration's growth band");
    s.number("weights.shear_scale", 0.0,
             "units of the design's shear; 0: the rule shear_scale = Re (wall stress (1/Re) du/dy)")
        .at_least(0);
    s.per_channel("weights.q2", {1.0}, "design.sensors",
                  "W2 = diag(q2) w2(s) (w2 normalised to 1 at the growth band centre)")
        .above(0);
    s.auto_per_channel("weights.control_penalty", {}, "design.pairs",
                       "rule (b): W3 = c ||diag(q2) G e_j|| w3(s); \"auto\": one c maximising rho*")
        .above(0);
    s.number("weights.penalty_start", 1e-4, "first c of the \"auto\" search").above(0);
    s.number("weights.w5", 20 * std::sqrt(2.0), "20 sqrt(2): noise on the upstream sensor (printed W5; D21 full row rank)")
        .above(0);
    s.number("weights.w6", 20.0, "noise on sensors 1..k (printed W6 = 20 I; D21 full row rank)").above(0);

    s.table("lmi", "rule (a): minimise trace S1 subject to Theorem 1, W2 and W3 fixed");
    s.number("lmi.prime", 1e3, "W1' = prime I (enlarged automatically if the data need more)").above(0);
    s.number("lmi.epsilon", 1e-10,
             "0 < epsilon <= S1 (never active at the optimum: design.json scalings.active_bounds)")
        .above(0)
        .below(1);

    s.table("reduction", "reduced controllers, each verified in the closed loop");
    s.integers("reduction.orders", {32, 24}, "orders of the reduced controllers").at_least(1);
    s.strings("reduction.methods", {"performance", "closed_loop", "hankel"},
              "performance (weighted by the parametrisation of the suboptimal controllers), closed_loop "
              "(weighted by the loop, first order), sb16ad (SLICOT), hankel, balanced (unweighted); the first is "
              "the primary method: its controllers are controller_<order>.mat, the others controller_<method>_<order>.mat")
        .choices = {"performance", "closed_loop", "sb16ad", "hankel", "balanced"};
    s.numbers("reduction.performance_levels", {1.005, 1.01, 1.02, 1.05, 1.1},
              "method performance: the levels gamma_p / gamma of the parametrisation tried; at each order the "
              "reduced controller with the smallest verified gamma is kept")
        .above(1);
    s.boolean("reduction.smallest_order", true,
              "also find the smallest order with gamma < 1 by the primary method (performance or closed_loop)");
    s.boolean("reduction.refine", false,
              "refine each closed-loop or performance reduction by fixed-order H-infinity descent (slow: minutes per controller at the paper size)");
    s.integer("reduction.refine_rounds", 6, "rounds of the refinement (each restarts from the best verified controller)").at_least(1);
    s.integer("reduction.refine_iterations", 80, "descent iterations per round").at_least(1);

    s.table("analysis", "closed-loop frequency analysis (Figs. 9-11)");
    s.length("analysis.disturbance_pair", "-80pi", "x0 of the disturbing panel pair relative to x0 of pair 1");
    s.number("analysis.omega_lo", 0.1, "lowest frequency of the analysis").above(0);
    s.number("analysis.omega_hi", 0.35, "highest frequency of the analysis (> omega_lo)");
    s.integer("analysis.points", 101, "frequencies of the analysis").at_least(2);
    s.length("analysis.downstream", "20pi",
             "Fig. 11 and the reduction factor: this far downstream of the last sensor");
    s.strings("analysis.probes", {"10pi", "20pi"},
              "unmeasured probes, distances past the last sensor (lengths, e.g. \"10pi\"; multiples of 5 channel.delta, "
              "each at most analysis.downstream + 10 pi): design.json lists the reduction there and at every sensor per omega");

    s.table("robustness", "robustness to the Reynolds number (optional)");
    s.numbers("robustness.cover_re", {},
              "further Reynolds numbers whose data the model set must also cover (Theorem 1 on all)")
        .above(0);
    s.numbers("robustness.disturbance_re", {},
              "further Reynolds numbers whose disturbance model F(s) enters as an extra disturbance input")
        .above(0);
    s.numbers("robustness.analyse_re", {},
              "Reynolds numbers where the finished controller is analysed (nu-gap certificate, reduction)")
        .above(0);
    s.check([](io::Config& c) { read_design_parameters(c); });
    return s;
  }();
  return section;
}

}  // namespace hinflow::design
