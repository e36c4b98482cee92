// design_report: design.json from the typed DesignResult, the one place that knows the file's
// layout (entries and their order). Every number here is a field of a stage's result or a direct
// function of one (a fit's error in its band, a norm's inverse); nothing is computed that a stage
// could need.
#include <cmath>

#include "hinflow/design/design.hpp"

namespace hinflow::design {
namespace {

io::Json finite_or(double x, const char* otherwise) { return std::isfinite(x) ? io::Json(x) : io::Json(otherwise); }

io::Json vec_json(const Eigen::VectorXd& v) {
  io::Json a = io::Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

io::Json loop_json(const LoopNorms& n) {
  return {{"gamma", finite_or(n.total, "inf")},
          {"closed_loop_stable", n.stable},
          {"robust_stability_norm", finite_or(n.robust_stability, "inf")},
          {"performance_norm", finite_or(n.performance, "inf")},
          {"robust_stability_guaranteed", n.stable && n.total < 1.0}};
}

io::Json disturbance_json(const DisturbanceModel& d) {
  io::Json stages = io::Json::array();  // F_r where a distance is not whole F_2pi stages (stages.hpp)
  for (const auto& st : d.other_stages)
    stages.push_back({{"distance", st.distance},
                      {"order", st.fit.model.states()},
                      {"fit_relative_error", st.fit.relative_error_in(d.fit_lo, d.fit_hi)},
                      {"fit_converged", st.fit.converged}});
  return {{"x", d.x},
          {"other_stages", stages},
          {"order_F2pi", d.fit.model.states()},
          {"order_F", d.F.states()},
          {"fit_band", {d.fit_lo, d.fit_hi}},
          {"fit_relative_error", d.fit.relative_error_in(d.fit_lo, d.fit_hi)},
          {"fit_converged", d.fit.converged},
          {"peak_gain", d.fit_peak_gain},
          {"peak_omega", d.fit_peak_omega},
          {"growth_band", {d.band_lo, d.band_hi}},
          {"peak_growth_per_2pi", d.peak_growth},
          {"peak_growth_omega", d.peak_omega},
          {"growth_band_centre", d.band_centre},
          {"weight_shift", d.weight_shift}};
}

io::Json fits_json(const RowFits& r) {
  io::Json rows = io::Json::array();
  for (std::size_t i = 0; i < r.fit.rows.size(); ++i) {
    const auto& f = r.fit.rows[i];
    double mx = -1e300;
    for (const auto& z : f.poles) mx = std::max(mx, z.real());
    rows.push_back({{"row", i + 1},
                    {"order", r.orders[i]},
                    {"relative_error_in_band", f.relative_error_in(r.error_band_lo, r.error_band_hi)},
                    {"weighted_relative_error", f.relative_error},
                    {"converged", f.converged},
                    {"convergence", f.convergence},
                    {"iterations", f.iterations},
                    {"last_pole_change", f.last_pole_change},
                    {"max_pole_real_part", mx}});
  }
  return {{"orders", r.orders},
          {"automatic_orders", r.automatic_orders},
          {"model_order", r.fit.model.states()},
          {"weighted_relative_error", r.fit.relative_error},
          {"rows", rows},
          {"error_band", {r.error_band_lo, r.error_band_hi}},
          {"warm_started", r.warm_started}};
}

io::Json unconverged_json(const UnconvergedFits& u) {
  if (u.rows.empty()) return io::Json::object();
  const std::string which = "the unconverged rows (largest relative error in the band " + number_text(u.worst_error, 3) + ")";
  return {{"unconverged_rows", u.rows},
          {"unconverged_covered_by_theorem_1", u.covered},
          {"unconverged_note",
           u.covered ? which + " are harmless for the guarantee: Theorem 1 holds on the data at every one of the " +
                           std::to_string(u.frequencies) + " validation frequencies (worst norm ratio " +
                           number_text(u.worst_norm_ratio, 4) +
                           " <= 1), so the data lie in the model set (22) whatever the fit error; its cost is a larger "
                           "uncertainty weight W1, i.e. less performance"
                     : which + " are not covered: Theorem 1 fails on the data"}};
}

io::Json penalty_json(const PenaltyChoice& pen) {
  if (pen.given) return {{"rule", "given (design.weights.control_penalty)"}, {"c", pen.c}};
  io::Json tr = io::Json::array();
  for (const auto& t : pen.trials) {
    io::Json e = {{"c", t.c}, {"rho", t.rho}};
    if (t.rho == 0) e["gamma_at_rho_min"] = finite_or(t.gamma_at_rho_min, "none");
    tr.push_back(e);
  }
  return {{"rule", "c maximising rho* (largest performance weighting with verified gamma <= gamma_target)"},
          {"c", pen.c.front()},
          {"rho_at_c", pen.rho_hint},
          {"rho_tolerance", pen.rho_tolerance},
          {"trials", tr}};
}

io::Json scalings_json(const UncertaintyModel& u) {
  return {{"problem", "minimise trace S1 s.t. Lambda_i(S1) >= 0 (W2, W3 fixed), eps <= S1 <= 1"},
          {"W1_prime", u.w1_prime},
          {"S1", vec_json(u.scalings.S1)},
          {"cost", u.scalings.cost},
          {"converged", u.scalings.converged},
          {"solver_status", u.scalings.solver_status},
          {"active_bounds", u.scalings.active_bounds},
          {"binding_frequencies", u.binding_omega},
          {"epsilon", u.lmi_epsilon}};
}

io::Json validation_json(const UncertaintyModel& u) {
  return {{"data_sets", u.data_sets},
          {"frequencies", u.frequencies},
          {"primed_worst_norm_ratio", u.primed_worst_ratio},
          {"primed_enlargement", u.enlargement},
          {"lmi_correction", u.lmi_correction},
          {"final_consistent", u.validation.all_consistent},
          {"final_worst_norm_ratio", u.validation.worst_norm_ratio},
          {"riccati_residual", u.lcf.riccati_residual}};
}

io::Json weights_json(const DesignResult& r) {
  const auto& u = r.penalty.uncertainty;
  const auto& w = r.weights;
  return {{"q1", u.q1},
          {"q2", u.q2},
          {"q3", u.q3},
          {"control_penalty", r.penalty.c},
          {"w5", r.parameters.w5},
          {"w6", r.parameters.w6},
          {"band_shift", w.shift},
          {"bandwidth", w.bandwidth},
          {"growth_band_centre", r.disturbance.band_centre},
          {"w2_order", w.w2.states()},
          {"w3_order", w.w3.states()},
          {"W4_order", w.W4.states()}};
}

io::Json synthesis_json(const PerformanceLevel& r) {
  io::Json probes = io::Json::array();
  for (const auto& pr : r.probes) probes.push_back({{"rho", pr.rho}, {"feasible", pr.feasible}, {"reason", pr.reason}});
  return {{"rho", r.rho},
          {"rho_rule", r.rho_rule},
          {"gamma_target", r.gamma_target},
          {"controller", r.gamma_optimal ? "gamma-optimal" : "central controller at gamma_target (verified)"},
          {"probes", probes},
          {"gamma", r.hinf.gamma},
          {"gamma_lower", r.hinf.gamma_lower},
          {"closed_loop_norm", r.hinf.closed_loop_norm},
          {"closed_loop_stable", r.hinf.closed_loop_stable},
          {"closed_loop_abscissa", r.hinf.closed_loop_abscissa},
          {"robust_stability_norm", r.norms.robust_stability},
          {"robust_stability_margin", 1.0 / r.norms.robust_stability},
          {"performance_norm", r.norms.performance},
          {"controller_order", r.hinf.controller.states()},
          {"robust_stability_guaranteed", r.guaranteed},
          {"status", r.status},
          {"iterations", r.hinf.iterations},
          {"seconds", r.seconds}};
}

int disturbance_order(const DisturbanceModel& d) { return (d.far.empty() ? d.F : d.far.F).states(); }

io::Json plant_json(const DesignResult& r) {
  const auto& perf = r.performance;
  const int k = r.parameters.sensors, nf = static_cast<int>(r.disturbance.far.distance.size());
  const int order_model = r.fits.fit.model.states(), order_F = disturbance_order(r.disturbance);
  return {{"order", perf.plant.states()},
          {"order_model", order_model},
          {"order_disturbance", order_F},
          {"order_weights", perf.plant.states() - order_model - order_F - r.disturbance.far.G.states()},
          {"inputs", perf.plant.inputs()},
          {"outputs", perf.plant.outputs()},
          {"z1_rows", k + nf},
          {"nmeas", r.nmeas},
          {"ncon", r.ncon}};
}

io::Json objective_json(const DesignResult& r) {
  const auto& p = r.parameters;
  const auto& far = r.disturbance.far;
  const int nf = static_cast<int>(far.distance.size());
  io::Json J = {{"kind", objective_name(p.objective)}, {"z1_rows", p.sensors + nf}, {"plant_order", r.performance.plant.states()}};
  if (far.empty()) return J;
  io::Json pts = io::Json::array();
  const double last = r.geometry.sensors.back();
  for (std::size_t f = 0; f < far.distance.size(); ++f) {
    const auto& row = r.far_fits.fit.rows[f];
    pts.push_back({{"distance_past_last_sensor", far.distance[f]},
                   {"distance_past_last_sensor_over_pi", far.distance[f] / M_PI},
                   {"x", last + far.distance[f]},
                   {"F2pi_stages_past_upstream_sensor", far.stages[f]},
                   {"q", far.q[f]},
                   {"q_rule", far.q[f] / p.objective_weight},
                   {"fit_order", r.far_fits.orders[f]},
                   {"fit_relative_error_in_band", row.relative_error_in(p.error_band_lo, p.error_band_hi)},
                   {"fit_converged", row.converged}});
  }
  J.update({{"rule", "rule (e) of design.hpp: q_f = objective_weight * q2_k ||G_k(j w_c)|| / "
                     "||G_f(j w_c)|| (fitted row norms at the growth band centre w_c)"},
            {"objective_weight", p.objective_weight},
            {"growth_band_centre", r.disturbance.band_centre},
            {"points", pts},
            {"order_far_rows", far.G.states()},
            {"order_disturbance", disturbance_order(r.disturbance)},
            {"far_fit", fits_json(r.far_fits)}});
  return J;
}

io::Json reduced_json(const DesignResult& r) {
  io::Json out = io::Json::array();
  for (std::size_t i = 0; i < r.reduced.size(); ++i) {
    const auto& red = r.reduced[i];
    io::Json e = {{"order", red.order}, {"method", method_label(red)}, {"primary", red.primary}};
    if (red.gamma_p > 0) {
      e["gamma_p"] = red.gamma_p;
      io::Json lv = io::Json::array();
      for (const auto& [gp, g] : red.levels)
        lv.push_back({{"gamma_p", gp}, {"gamma", std::isnan(g) ? io::Json("no parametrisation") : finite_or(g, "inf")}});
      e["levels"] = lv;
    }
    if (!red.error.empty()) {
      e["error"] = red.error;
    } else {
      e.update(loop_json(red.norms));
      e["gamma_ratio_to_full"] = red.norms.total / r.gamma();
      if (const auto& a = r.reduced_analysis[i]; a.analysed) {
        e["reduction_factor_at_0.22"] = a.analysis.reduction_022;
        e["reduction_factor_at_growth_peak"] = a.analysis.reduction_peak;
        e["peak_control_effort"] = a.analysis.peak_effort;
        e["file"] = controller_file_name(red) + ".mat";
        e["probes"] = probes_json(a.analysis);
      }
    }
    out.push_back(e);
  }
  return out;
}

}  // namespace

io::Json robustness_json(const ReynoldsRobustness& rr) {
  io::Json rows = io::Json::array();
  for (const auto& pt : rr.points) {
    io::Json row = {{"re", pt.re},
                    {"model_set_worst_ratio", pt.model_set_worst_ratio},
                    {"in_model_set", pt.in_model_set},
                    {"nu_gap", pt.gap.gap},
                    {"chordal_max", pt.gap.chordal_max},
                    {"chordal_peak_omega", pt.gap.peak_omega},
                    {"winding", pt.gap.winding},
                    {"certified_stable", pt.certified_stable}};
    if (pt.analysis_error.empty()) {
      row["reduction_factor_at_0.22"] = pt.analysis.reduction_022;
      row["probes"] = probes_json(pt.analysis);
      row["reduction_factor_at_growth_peak"] = pt.analysis.reduction_peak;
      row["growth_peak_omega"] = pt.growth_peak_omega;
      row["reduction_factor_min_in_growth_band"] = pt.analysis.reduction_min;
    } else {
      row["analysis_error"] = pt.analysis_error;
    }
    rows.push_back(row);
  }
  return {{"stability_margin_b", rr.stability_margin_b},
          {"rule", "stable at Re (on the data) if the model set (22) covers the data at Re (Theorem 1 ratio <= 1 + 1e-6, "
                   "with gamma < 1) or nu-gap(nominal model, data at Re) < b(P, K)"},
          {"reynolds", rows},
          {"certified_interval", rr.has_interval ? io::Json({rr.certified_lo, rr.certified_hi}) : io::Json(nullptr)},
          {"nominal_certified", rr.nominal_certified}};
}

io::Json probes_json(const ClosedLoopAnalysis& r) {
  io::Json list = io::Json::array();
  for (const auto& pr : r.probes) {
    io::Json w = io::Json::array(), f = io::Json::array();
    for (std::size_t q = 0; q < r.omega.size(); ++q)
      if (r.omega[q] >= r.listed_lo - 1e-12 && r.omega[q] <= r.listed_hi + 1e-12) {
        w.push_back(r.omega[q]);
        f.push_back(pr.reduction[q]);
      }
    list.push_back({{"name", pr.name},
                    {"x", pr.x},
                    {"fed_back", pr.fed_back},
                    {"reduction_min_in_growth_band", pr.min_in_band},
                    {"omega_of_min", pr.omega_of_min},
                    {"reduction_band_rms_flat_spectrum", pr.band_rms},
                    {"omega", w},
                    {"reduction", f}});
  }
  return {{"quantity", "|shear uncontrolled| / |shear controlled| for a TS wave from far upstream (the disturbing "
                       "pair at analysis.disturbance_pair), per omega; x relative to x0 of pair 1"},
          {"growth_band", {r.band.lo, r.band.hi}},
          {"listed_band", {r.listed_lo, r.listed_hi}},
          {"listed_band_rule", "the growth band widened by half its width on each side, within the analysis range"},
          {"points", list}};
}

io::Json analysis_json(const ClosedLoopAnalysis& r) {
  return {{"reduction_factor_at_0.22", r.reduction_022},
          {"reduction_factor_at_growth_peak", r.reduction_peak},
          {"growth_peak_omega", r.growth_peak_omega},
          {"growth_band", {r.band.lo, r.band.hi}},
          {"reduction_factor_min_in_growth_band", r.reduction_min},
          {"reduction_factor_max_in_growth_band", r.reduction_max},
          {"peak_control_effort", r.peak_effort},
          {"disturbance_pair", r.disturbance_pair},
          {"downstream_x", r.downstream_x},
          {"probes", probes_json(r)}};
}

io::Json paper_weights_json(const PaperWeightsCheck& c) {
  io::Json out;
  if (!c.applicable) {
    out["note"] = "the printed weights are for 4 sensors and 4 pairs: not applicable";
    return out;
  }
  io::Json rows = io::Json::array();
  for (const auto& r : c.readings) {
    io::Json e = {{"input", r.input},
                  {"shear", r.shear},
                  {"w2_gain", r.w2_gain},
                  {"worst_norm_ratio", r.worst_norm_ratio},
                  {"worst_omega", r.worst_omega},
                  {"passes_theorem_1", r.passes_theorem_1}};
    if (r.synthesised) {
      if (r.synthesis_error.empty()) e["gamma"] = r.gamma;
      else e["synthesis_error"] = r.synthesis_error;
    }
    rows.push_back(e);
  }
  out["readings"] = rows;
  out["closest_reading"] = c.closest >= 0 ? rows[static_cast<std::size_t>(c.closest)] : io::Json();
  out["any_passes"] = c.any_passes;
  return out;
}

UnconvergedFits unconverged_fits(const RowFits& fits, const UncertaintyModel& u) {
  UnconvergedFits out;
  for (std::size_t i = 0; i < fits.fit.rows.size(); ++i)
    if (const auto& f = fits.fit.rows[i]; !f.converged) {
      out.rows.push_back(static_cast<int>(i + 1));
      out.worst_error = std::max(out.worst_error, f.relative_error_in(fits.error_band_lo, fits.error_band_hi));
    }
  out.covered = u.validation.all_consistent;
  out.frequencies = u.frequencies;
  out.worst_norm_ratio = u.validation.worst_norm_ratio;
  return out;
}

io::Json design_report(const DesignResult& r) {
  const auto& p = r.parameters;
  const auto& unc = r.penalty.uncertainty;
  io::Json J;
  J["units"] = {{"shear", "du/dy at the lower wall (nondimensional: U0/h), physical"},
                {"design_shear_scale", r.shear_scale},
                {"design_shear_rule", p.shear_scale > 0 ? "given (design.weights.shear_scale)" : "shear_scale = Re"},
                {"controls", "pump inputs u of eqs. (18)-(19), one per pair"}};
  J["disturbance"] = disturbance_json(r.disturbance);
  io::Json extra = io::Json::array();
  for (const auto& [re, d] : r.disturbance_extra) extra.push_back({{"re", re}, {"report", disturbance_json(d)}});
  J["disturbance"]["extra_models"] = extra;
  if (!r.residual.empty()) {
    const auto& q = r.residual;
    J["disturbance"]["residual"] = {{"file", q.file},
                                    {"x", q.x},
                                    {"x_variation_in_growth_band", q.x_variation},
                                    {"peak_in_growth_band", q.peak},
                                    {"peak_omega", q.peak_omega},
                                    {"fit_order", static_cast<int>(q.fit.poles.size())},
                                    {"fit_range", {q.fit_lo, q.fit_hi}},
                                    {"fit_relative_error", q.relative_error},
                                    {"rule", "W4 <- W4 T(s) / peak: the wave that reaches this block is the upstream "
                                             "block's residual, T = Zc / Zu at the last point of its analysis"}};
  }
  J["fit"] = fits_json(r.fits);
  J["control_penalty_search"] = penalty_json(r.penalty);
  J["scalings"] = scalings_json(unc);
  J["validation"] = validation_json(unc);
  J["validation"]["cover_re"] = p.cover_re;
  J["fit"].update(unconverged_json(unconverged_fits(r.fits, unc)));
  J["weights"] = weights_json(r);
  J["synthesis"] = synthesis_json(r.performance);
  J["plant"] = plant_json(r);
  J["objective"] = objective_json(r);
  J["closed_loop_analysis"] = analysis_json(r.analysis);
  J["warnings"] = r.warnings;
  J["reduction"] = reduced_json(r);
  if (!p.analyse_re.empty()) J["reynolds_robustness"] = robustness_json(r.robustness);
  if (r.has_paper_weights) {
    J["paper_weights"] = paper_weights_json(r.paper_weights);
    J["paper_weights"]["seconds"] = r.paper_weights.seconds;
  }
  J["status"] = r.status;
  J["robust_stability_guaranteed"] = r.guaranteed;
  // every point past the last sensor reduced over the growth band (design.hpp, downstream_check)
  J["reduced_downstream"] = !r.amplifies;
  J["succeeded"] = r.succeeded();
  io::Json secs = io::Json::object();
  for (const auto& [stage, t] : r.stage_seconds) secs[stage] = t;
  J["seconds"] = secs;
  J["seconds_total"] = r.seconds_total;
  return J;
}

}  // namespace hinflow::design
