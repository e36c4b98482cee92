// run_design: the stages of stages.hpp in order, and design.json. See design.hpp.
#include "hinflow/design/design.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <future>
#include <limits>
#include <map>

#include "hinflow/control/hinf.hpp"
#include "hinflow/control/interconnect.hpp"
#include "hinflow/io/error.hpp"
#include "hinflow/io/interrupt.hpp"

namespace hinflow::design {
namespace {

using control::StateSpace;
using Eigen::MatrixXcd;

control::FrequencyResponse scaled(const control::FrequencyResponse& g, double s) {
  control::FrequencyResponse r = g;
  for (auto& m : r.data) m /= s;
  return r;
}

// The far points' rows of the downstream objective (rule (e)): pairs -> shear at x_k + d_f, in
// design units like the sensor rows (eq. (21) at the far points).
control::FrequencyResponse far_point_data(const ChannelData& d, const DisturbanceModel::FarPoints& far, double s) {
  const auto& g = d.geometry;
  const int m = static_cast<int>(g.pairs.size()), nf = static_cast<int>(far.distance.size());
  for (double dist : far.distance) {
    const double pos = dist / d.pair.step;
    if (std::abs(pos - std::round(pos)) > 1e-6)
      throw InputError("design.objective_points: " + number_text(dist / M_PI, 6) +
                       " pi is not on the output grid of the data (multiples of 5 channel.delta = " +
                       number_text(d.pair.step / M_PI, 6) + " pi)");
  }
  control::FrequencyResponse r;
  r.omega = d.G.omega;
  for (std::size_t q = 0; q < r.omega.size(); ++q) {
    MatrixXcd y(nf, m);
    for (int f = 0; f < nf; ++f)
      for (int j = 0; j < m; ++j)
        y(f, j) = d.pair.at(static_cast<int>(q), g.sensors.back() + far.distance[static_cast<std::size_t>(f)] -
                                                     g.pairs[static_cast<std::size_t>(j)]) / s;
    r.data.push_back(y);
  }
  return r;
}

io::Json loop_json(const LoopNorms& n) {
  auto num = [](double x) { return std::isfinite(x) ? io::Json(x) : io::Json("inf"); };
  return {{"gamma", num(n.total)},
          {"closed_loop_stable", n.stable},
          {"robust_stability_norm", num(n.robust_stability)},
          {"performance_norm", num(n.performance)},
          {"robust_stability_guaranteed", n.stable && n.total < 1.0}};
}

}  // namespace

std::vector<std::string> downstream_warnings(const ClosedLoopAnalysis& a, const Geometry& g, const DesignParameters& p,
                                             double reach) {
  std::vector<std::string> out;
  const auto fmt = [](double x) { return number_text(x, 3); };
  const auto pi = [](double x) { return number_text(x / M_PI, 3) + " pi"; };
  const double last_sensor = g.sensors.back();
  // The cause named in the message: the objective (Fig. 7) weighs the shear at the sensors only,
  // so a pair whose panels reach past the last sensor acts where nothing in the objective sees
  // its effect.
  int past = 0;
  for (double x0 : g.pairs) past += x0 + reach > last_sensor ? 1 : 0;
  const std::string why =
      p.objective == Objective::Downstream
          ? std::string("the downstream objective penalises the shear at design.objective_points past the last sensor, "
                        "but not enough here: a larger design.objective_weight, more sensors or fewer pairs")
      : past > 0 ? std::to_string(past) + " of the " + std::to_string(g.pairs.size()) + " pairs reach" +
                     (past == 1 ? "es" : "") + " past the last sensor (x - x0 = " + pi(last_sensor) +
                     "; a pair's panels end " + pi(reach) +
                     " after its x0), where the objective, which weighs the shear at the sensors only, does not see "
                     "what they do downstream: penalise the shear there (design.objective = \"downstream\"), add "
                     "sensors past the last pair (design.sensors, design.sensor_spacing) or use fewer pairs"
               : "the objective weighs the shear at the sensors only (Fig. 7): design.objective = \"downstream\" "
                 "penalises it past the last sensor too; more sensors, a smaller design.sensor_spacing or a sensor "
                 "nearer the last pair bring it into the measured rows";
  if (a.reduction_022 < 1.0)
    out.push_back("the controller amplifies the shear downstream (x - x0 = " + pi(a.downstream_x) + ", " +
                  pi(p.analysis_downstream) + " past the last sensor) " + fmt(1.0 / a.reduction_022) +
                  "-fold at omega = 0.22 (reduction factor " + fmt(a.reduction_022) + " < 1); " + why);
  else if (a.reduction_min < 1.0)
    out.push_back("the controller amplifies the shear downstream (x - x0 = " + pi(a.downstream_x) +
                  ") in part of the growth band (smallest reduction factor " + fmt(a.reduction_min) +
                  " < 1, at omega = 0.22 " + fmt(a.reduction_022) + "); " + why);
  return out;
}

io::Json unconverged_fits(const io::Json& fit, const io::Json& validation) {
  io::Json rows = io::Json::array();
  double worst = 0;
  for (const auto& r : fit.value("rows", io::Json::array()))
    if (!r.value("converged", true)) {
      rows.push_back(r.value("row", 0));
      worst = std::max(worst, r.value("relative_error_in_band", 0.0));
    }
  if (rows.empty()) return io::Json::object();
  const bool covered = validation.value("final_consistent", false);
  const std::string which = "the unconverged rows (largest relative error in the band " + number_text(worst, 3) + ")";
  return {{"unconverged_rows", rows},
          {"unconverged_covered_by_theorem_1", covered},
          {"unconverged_note",
           covered ? which + " are harmless for the guarantee: Theorem 1 holds on the data at every one of the " +
                         std::to_string(validation.value("frequencies", 0)) + " validation frequencies (worst norm ratio " +
                         number_text(validation.value("final_worst_norm_ratio", NAN), 4) +
                         " <= 1), so the data lie in the model set (22) whatever the fit error; its cost is a larger "
                         "uncertainty weight W1, i.e. less performance"
                   : which + " are not covered: Theorem 1 fails on the data"}};
}

std::vector<double> per_channel(const std::vector<double>& v, int n, const char* what) {
  if (v.size() == 1) return std::vector<double>(static_cast<std::size_t>(n), v.front());
  if (static_cast<int>(v.size()) != n)
    throw InputError(std::string("design: ") + what + " has " + std::to_string(v.size()) + " entries for " +
                     std::to_string(n) + " channels (give one number or one per channel)");
  return v;
}

std::vector<double> control_penalty_scalings(const StateSpace& model, const Weights& w, const std::vector<double>& c_in,
                                             const std::vector<double>& q2_in) {
  // Rule (b) of design.hpp: |W3_jj(j w_c)| = c_j ||diag(q2) G(j w_c) e_j|| with |w3(j w_c)| = 1.
  const MatrixXcd G = model.eval({0.0, w.centre});
  const auto q2 = per_channel(q2_in, model.outputs(), "q2");
  const auto c = per_channel(c_in, model.inputs(), "control_penalty");
  std::vector<double> q3;
  for (int j = 0; j < model.inputs(); ++j) {
    double s2 = 0;
    for (int i = 0; i < model.outputs(); ++i) s2 += std::norm(q2[static_cast<std::size_t>(i)] * G(i, j));
    q3.push_back(c[static_cast<std::size_t>(j)] * std::sqrt(s2));
  }
  return q3;
}

PenaltyChoice choose_control_penalty(const std::vector<control::FrequencyResponse>& sets, const StateSpace& model,
                                     const Weights& w, const std::vector<double>& q2, const DisturbanceModel& d,
                                     const DesignParameters& p) {
  PenaltyChoice out;
  const int m = model.inputs();
  if (!p.control_penalty.empty()) {
    out.c = per_channel(p.control_penalty, m, "control_penalty");
    out.uncertainty = uncertainty_model(sets, model, w, q2, control_penalty_scalings(model, w, out.c, q2), p);
    out.report = {{"rule", "given (design.weights.control_penalty)"}, {"c", out.c}};
    return out;
  }
  // Rule (b): maximise rho*(c) over one c for all pairs, c = 10^l. Where no c of the walk reaches
  // gamma_target (rho* = 0), the secondary score is the gamma-optimal level at rho_min (the
  // robust-stability channel alone): lower is better, so the walk moves towards feasibility.
  struct Trial {
    double rho = 0;
    double gamma_min = std::numeric_limits<double>::infinity();  // only when rho = 0
    bool has_model = false;
    UncertaintyModel unc;
  };
  std::map<double, Trial> trials;  // by l = log10 c
  double hint = 0;
  auto better = [](const Trial& a, const Trial& b) {
    if (a.rho > 0 || b.rho > 0) return a.rho > b.rho;
    return a.gamma_min < b.gamma_min;
  };
  auto eval = [&](double l) -> const Trial& {
    l = std::round(l * 1e6) / 1e6;
    if (auto it = trials.find(l); it != trials.end()) return it->second;
    io::throw_if_stop_requested("design");
    const std::vector<double> c(static_cast<std::size_t>(m), std::pow(10.0, l));
    Trial t;
    try {
      t.unc = uncertainty_model(sets, model, w, q2, control_penalty_scalings(model, w, c, q2), p);
      t.has_model = true;
    } catch (const InputError&) {  // W3 too small to cover the data at all (e.g. more pairs than sensors)
    }
    if (t.has_model) {
      t.rho = rho_search(model, t.unc, d, w, p, p.penalty_rho_tolerance, hint).rho;
      if (t.rho > 0) {
        hint = t.rho;
      } else {
        control::HinfOptions ho;
        ho.gamma_tolerance = 1e-2;
        try {
          t.gamma_min = control::hinf_synthesis(generalized_plant(plant_blocks(model, t.unc, d, w, p, p.rho_min)),
                                                model.outputs() + 1, m, ho)
                            .gamma;
        } catch (const InputError&) {
        }
      }
    }
    return trials.emplace(l, std::move(t)).first->second;
  };
  const double l0 = std::log10(p.penalty_start), lmin = -10, lmax = 2;
  double best = l0;
  eval(l0);
  for (double dir : {-1.0, 1.0}) {  // walk by decades while the score improves
    bool moved = false;
    for (double l = best + dir; l >= lmin && l <= lmax; l += dir) {
      if (better(eval(l), trials.at(best))) {
        best = l;
        moved = true;
      } else {
        break;
      }
    }
    if (moved) break;
  }
  for (double h : {0.5, 0.25})  // refine: the better of best +- h
    for (double l : {best - h, best + h})
      if (l >= lmin && l <= lmax && better(eval(l), trials.at(best))) best = l;
  if (!trials.at(best).has_model)
    throw InputError("design: no control penalty in [1e-10, 100] gives a model set (22) that covers the data: W3 "
                     "must carry the input-direction mismatch (more pairs than sensors?); give design.weights.control_penalty");
  io::Json tr = io::Json::array();
  for (const auto& [l, t] : trials) {
    io::Json e = {{"c", std::pow(10.0, l)}, {"rho", t.rho}};
    if (t.rho == 0) e["gamma_at_rho_min"] = std::isfinite(t.gamma_min) ? io::Json(t.gamma_min) : io::Json("none");
    tr.push_back(e);
  }
  out.c.assign(static_cast<std::size_t>(m), std::pow(10.0, best));
  out.rho_hint = trials.at(best).rho;
  out.uncertainty = std::move(trials.at(best).unc);
  out.report = {{"rule", "c maximising rho* (largest performance weighting with verified gamma <= gamma_target)"},
                {"c", out.c.front()},
                {"rho_at_c", out.rho_hint},
                {"rho_tolerance", p.penalty_rho_tolerance},
                {"trials", tr}};
  return out;
}

DesignResult run_design(const channel::ModelParameters& chan, const DesignParameters& p,
                        const std::vector<double>& omega, bool progress) {
  using clock = std::chrono::steady_clock;
  const auto t_start = clock::now();
  io::Json stage_seconds = io::Json::object();
  std::string stage;
  auto t_stage = clock::now();
  auto say = [&](const char* what) {
    io::throw_if_stop_requested("design");
    if (!stage.empty()) stage_seconds[stage] = std::chrono::duration<double>(clock::now() - t_stage).count();
    stage = std::string(what).substr(0, std::string(what).find(' ', 4));
    t_stage = clock::now();
    if (progress) std::fprintf(stderr, "design: %s\n", what);
  };
  const int k = p.sensors, m = p.pairs, nmeas = 1 + k, ncon = m;
  DesignResult res;
  io::Json& J = res.report;
  const double s = p.shear_scale_for(chan.re);
  res.shear_scale = s;
  J["units"] = {{"shear", "du/dy at the lower wall (nondimensional: U0/h), physical"},
                {"design_shear_scale", s},
                {"design_shear_rule", p.shear_scale > 0 ? "given (design.weights.shear_scale)" : "shear_scale = Re"},
                {"controls", "pump inputs u of eqs. (18)-(19), one per pair"}};

  say("1/9 frequency responses of the channel");
  ChannelData data = channel_data(chan, p, omega, progress);
  std::vector<control::FrequencyResponse> sets = {scaled(data.G, s)};
  std::map<double, ChannelData> other;  // data at further Reynolds numbers, by Re
  auto data_at = [&](double re) -> const ChannelData& {
    if (auto it = other.find(re); it != other.end()) return it->second;
    channel::ModelParameters c = chan;
    c.re = re;
    return other.emplace(re, channel_data(c, p, omega, progress)).first->second;
  };
  for (double re : p.cover_re) sets.push_back(scaled(data_at(re).G, s));

  say("2/9 disturbance model (F_2pi, growth band)");
  DisturbanceModel dist = disturbance_model(data.pair, p, omega);
  for (double re : p.disturbance_re) {
    const DisturbanceModel e = disturbance_model(data_at(re).pair, p, omega);
    dist.F_extra.push_back(e.far.empty() ? e.F : e.far.F);
    dist.extra_report.push_back({{"re", re}, {"report", e.report}});
  }
  J["disturbance"] = dist.report;
  J["disturbance"]["extra_models"] = dist.extra_report;

  say("3/9 rational fits of the rows");
  const RowFits fits = fit_rows(sets.front(), p);
  J["fit"] = fits.report;
  // Rule (e): the far points' rows, fitted like the sensor rows (automatic orders), and their weights.
  RowFits far_fits;
  if (!dist.far.empty()) {
    DesignParameters pf = p;
    pf.row_orders.clear();
    pf.warm_start_poles.clear();
    far_fits = fit_rows(far_point_data(data, dist.far, s), pf);
    dist.far.G = far_fits.fit.model;
    const auto q2k = per_channel(p.q2, k, "q2");
    const MatrixXcd Gc = fits.fit.model.eval({0.0, dist.band_centre});
    const MatrixXcd Fc = far_fits.fit.model.eval({0.0, dist.band_centre});
    const double ref = q2k[static_cast<std::size_t>(k - 1)] * Gc.row(k - 1).norm();
    dist.far.q.clear();
    for (int f = 0; f < Fc.rows(); ++f) dist.far.q.push_back(p.objective_weight * ref / Fc.row(f).norm());
  }
  // The printed weights are checked on the paper's objective, the shear at the sensors.
  DisturbanceModel dist_sensors = dist;
  dist_sensors.far = {};

  // The printed-weights diagnostic needs only the data, the fits and the disturbance model and
  // takes about as long as the stages below on one core (its 12 readings and up to 12 syntheses):
  // it runs beside them on a second thread, whose result is joined at the end (it reads the
  // objects above, which are not changed after this point; the fits, SLICOT and LAPACK keep no
  // state between calls, and the check never calls DSDP, whose globals (options, event counters)
  // would make the LMI of stage 5 unsafe to run beside it). The report is the same as run in turn
  // (DesignPipeline.PrintedWeightsInEveryReading compares it with a direct call).
  std::future<io::Json> printed;
  if (p.check_paper_weights) {
    if (progress) std::fprintf(stderr, "design: the printed weights in several readings of their units (Theorem 1), beside the stages below\n");
    printed = std::async(std::launch::async, [&data, &fits, &dist_sensors, &p, re = chan.re] {
      const auto t0 = clock::now();
      io::Json j = paper_weights_check(data, fits, dist_sensors, p, re, true);
      j["seconds"] = std::chrono::duration<double>(clock::now() - t0).count();
      return j;
    });
  }

  say("4/9 weights");
  const double shift = p.band_shift ? dist.band_centre / p.band_reference : 1.0;
  const Weights w = design_weights(shift, dist.band_centre);
  const std::vector<double> q2 = per_channel(p.q2, k, "q2");

  say("5/9 coprime factors, Theorem 1, the uncertainty LMI and the control penalty (rule b)");
  PenaltyChoice pen = choose_control_penalty(sets, fits.fit.model, w, q2, dist, p);
  const UncertaintyModel& unc = pen.uncertainty;
  J["control_penalty_search"] = pen.report;
  J["scalings"] = unc.report["scalings"];
  J["validation"] = unc.report["validation"];
  J["validation"]["cover_re"] = p.cover_re;
  J["fit"].update(unconverged_fits(J["fit"], J["validation"]));
  J["weights"] = {{"q1", unc.q1},
                  {"q2", unc.q2},
                  {"q3", unc.q3},
                  {"control_penalty", pen.c},
                  {"w5", p.w5},
                  {"w6", p.w6},
                  {"band_shift", shift},
                  {"growth_band_centre", dist.band_centre},
                  {"w2_order", w.w2.states()},
                  {"w3_order", w.w3.states()},
                  {"W4_order", w.W4.states()}};

  say("6/9 generalised plant (Fig. 7) and 7/9 performance level rho (bisection, verified syntheses)");
  const auto t_syn = clock::now();
  PerformanceLevel perf = performance_level(fits.fit.model, unc, dist, w, p, pen.rho_hint);
  J["synthesis"] = perf.report;
  J["synthesis"]["seconds"] = std::chrono::duration<double>(clock::now() - t_syn).count();
  res.guaranteed = perf.guaranteed;
  res.status = perf.status;
  res.nmeas = nmeas;
  res.ncon = ncon;
  const int order_F = (dist.far.empty() ? dist.F : dist.far.F).states(), order_far = dist.far.G.states();
  const int nf = static_cast<int>(dist.far.distance.size());
  J["plant"] = {{"order", perf.plant.states()},
                {"order_model", fits.fit.model.states()},
                {"order_disturbance", order_F},
                {"order_weights", perf.plant.states() - fits.fit.model.states() - order_F - order_far},
                {"inputs", perf.plant.inputs()},
                {"outputs", perf.plant.outputs()},
                {"z1_rows", k + nf},
                {"nmeas", nmeas},
                {"ncon", ncon}};
  J["objective"] = {{"kind", objective_name(p.objective)}, {"z1_rows", k + nf}, {"plant_order", perf.plant.states()}};
  if (!dist.far.empty()) {
    io::Json pts = io::Json::array();
    const double last = data.geometry.sensors.back();
    for (int f = 0; f < nf; ++f) {
      const auto fz = static_cast<std::size_t>(f);
      const auto& row = far_fits.fit.rows[fz];
      pts.push_back({{"distance_past_last_sensor", dist.far.distance[fz]},
                     {"distance_past_last_sensor_over_pi", dist.far.distance[fz] / M_PI},
                     {"x", last + dist.far.distance[fz]},
                     {"F2pi_stages_past_upstream_sensor", dist.far.stages[fz]},
                     {"q", dist.far.q[fz]},
                     {"q_rule", dist.far.q[fz] / p.objective_weight},
                     {"fit_order", far_fits.orders[fz]},
                     {"fit_relative_error_in_band", row.relative_error_in(p.error_band_lo, p.error_band_hi)},
                     {"fit_converged", row.converged}});
    }
    J["objective"].update({{"rule", "rule (e) of design.hpp: q_f = objective_weight * q2_k ||G_k(j w_c)|| / "
                                    "||G_f(j w_c)|| (fitted row norms at the growth band centre w_c)"},
                           {"objective_weight", p.objective_weight},
                           {"growth_band_centre", dist.band_centre},
                           {"points", pts},
                           {"order_far_rows", order_far},
                           {"order_disturbance", order_F},
                           {"far_fit", far_fits.report}});
  }
  res.plant = to_physical_plant(perf.plant, nmeas, s);
  res.controller = to_physical_controller(perf.hinf.controller, s);

  say(("8/9 controller reduction (" + p.reduction_methods.front() + " first), each verified").c_str());
  res.reduced = reduce_controllers(perf.plant, perf.hinf.controller, k, nmeas, ncon, p);

  say("9/9 closed-loop frequency analysis (Figs. 9-11)");
  const PairResponse pa = analysis_response(chan, data.geometry, p, progress);
  res.analysis = closed_loop_analysis(pa, data.geometry, p, res.controller, dist.band());
  J["closed_loop_analysis"] = res.analysis.report;
  res.warnings = downstream_warnings(res.analysis, data.geometry, p,
                                     chan.actuator == "pair" ? chan.panel_gap + chan.panel_length : 0.0);
  J["warnings"] = res.warnings;
  io::Json jred = io::Json::array();
  for (const auto& r : res.reduced) {
    io::Json e = {{"order", r.order}, {"method", r.method}, {"primary", r.primary}};
    if (r.gamma_p > 0) {
      e["gamma_p"] = r.gamma_p;
      io::Json lv = io::Json::array();
      for (const auto& [gp, g] : r.levels)
        lv.push_back({{"gamma_p", gp},
                      {"gamma", std::isnan(g)      ? io::Json("no parametrisation")
                                : std::isfinite(g) ? io::Json(g)
                                                   : io::Json("inf")}});
      e["levels"] = lv;
    }
    if (!r.error.empty()) {
      e["error"] = r.error;
    } else {
      e.update(loop_json(r.norms));
      e["gamma_ratio_to_full"] = r.norms.total / perf.hinf.gamma;
      if (r.norms.stable) {
        const auto a = closed_loop_analysis(pa, data.geometry, p, to_physical_controller(r.controller, s), dist.band(), false);
        e["reduction_factor_at_0.22"] = a.reduction_022;
        e["reduction_factor_at_growth_peak"] = a.reduction_peak;
        e["peak_control_effort"] = a.peak_effort;
        e["file"] = controller_file_name(r) + ".mat";
        e["probes"] = a.report["probes"];
      }
    }
    jred.push_back(e);
  }
  J["reduction"] = jred;
  if (!p.robustness_re.empty()) {
    say("robustness to the Reynolds number (nu-gap certificate, downstream reduction)");
    J["reynolds_robustness"] =
        reynolds_robustness(chan, p, perf.plant, perf.hinf.controller, nmeas, ncon, s, omega, false, unc, w,
                            perf.guaranteed);
  }
  if (printed.valid()) {
    say("the printed weights (waiting for the check beside the stages)");
    J["paper_weights"] = printed.get();
  }
  J["status"] = res.status;
  J["robust_stability_guaranteed"] = res.guaranteed;
  res.weights = w;
  res.sensors = data.geometry.measured();
  res.panel_centres = data.geometry.pairs;
  res.f2pi_omega = omega;
  res.f2pi_data = dist.f2pi;
  res.f2pi_fit = dist.fit.model;
  res.fit = fits.fit.model;
  for (const auto& r : fits.fit.rows) res.row_poles.push_back(r.poles);
  res.mimo_data = sets.front();
  say("done");
  J["seconds"] = stage_seconds;
  J["seconds_total"] = std::chrono::duration<double>(clock::now() - t_start).count();
  return res;
}

}  // namespace hinflow::design
