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

}  // namespace

DownstreamCheck downstream_check(const ClosedLoopAnalysis& a, const Geometry& g, const DesignParameters& p,
                                 double reach) {
  const auto fmt = [](double x) { return number_text(x, 3); };
  const auto pi = [](double x) { return number_text(x / M_PI, 3) + " pi"; };
  const double last_sensor = g.sensors.back();
  // The points whose worst reduction over the growth band is below 1: the unmeasured probes and
  // the point analysis_downstream past the last sensor (reduction_min, unless a probe sits
  // there); separately the fed-back sensors 1..k.
  struct Amplified {
    std::string name;
    double x, factor, omega;
  };
  std::vector<Amplified> far, fed;
  bool far_listed = false;
  for (const auto& pr : a.probes) {
    if (!pr.fed_back) far_listed = far_listed || std::abs(pr.x - a.downstream_x) < 1e-6;
    if (pr.x > 0 && pr.min_in_band < 1.0) (pr.fed_back ? fed : far).push_back({pr.name, pr.x, pr.min_in_band, pr.omega_of_min});
  }
  if (!far_listed && a.reduction_min < 1.0)
    far.push_back({"last sensor + " + pi(p.analysis_downstream), a.downstream_x, a.reduction_min, a.reduction_min_omega});
  const auto where = [&](const std::vector<Amplified>& v) {
    std::string s;
    for (const auto& x : v)
      s += (s.empty() ? "" : ", ") + x.name + " (x - x0 = " + pi(x.x) + ") " + fmt(1.0 / x.factor) +
           "-fold at omega = " + number_text(x.omega, 3) + " (reduction factor " + fmt(x.factor) + ")";
    return s;
  };
  const std::string band = "in the growth band [" + number_text(a.band.lo, 3) + ", " + number_text(a.band.hi, 3) + "]";
  DownstreamCheck out;
  if (!far.empty()) {
    // The cause named in the message. The sensor objective (Fig. 7) weighs the shear at the
    // sensors only, so a pair whose panels reach past the last sensor acts where nothing in the
    // objective sees its effect.
    int past = 0;
    for (double x0 : g.pairs) past += x0 + reach > last_sensor ? 1 : 0;
    std::string why;
    if (p.objective == Objective::Downstream)
      why = "the downstream objective penalises the shear at design.objective_points past the last sensor, but not "
            "enough here: a larger design.objective_weight, more sensors or fewer pairs";
    else if (past > 0)
      why = std::to_string(past) + " of the " + std::to_string(g.pairs.size()) + " pairs reach" +
            (past == 1 ? "es" : "") + " past the last sensor (x - x0 = " + pi(last_sensor) + "; a pair's panels end " +
            pi(reach) + " after its x0), where the objective, which weighs the shear at the sensors only, does not "
            "see what they do downstream: penalise the shear there (design.objective = \"downstream\"), add sensors "
            "past the last pair (design.sensors, design.sensor_spacing) or use fewer pairs";
    else
      why = "the objective weighs the shear at the sensors only (Fig. 7): design.objective = \"downstream\" "
            "penalises it past the last sensor too; more sensors, a smaller design.sensor_spacing or a sensor nearer "
            "the last pair bring it into the measured rows";
    out.amplifies = true;
    out.messages.push_back("the controller amplifies the shear downstream of the last sensor " + band + ": at " +
                           where(far) + "; " + why);
  }
  if (!fed.empty())
    out.messages.push_back(
        "the controller amplifies the shear at a fed-back sensor " + band + ": at " + where(fed) +
        "; z1 of Fig. 7 bounds the weighted shear of all the sensors in one norm, so it may let one sensor's shear "
        "grow where the others' falls (a sensor above a pair's panels also sees that pair's near field)" +
        (far.empty() ? "; downstream of the last sensor the shear is reduced throughout the band" : ""));
  return out;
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
    out.given = true;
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
    } catch (const NumericalError&) {  // W3 too small to cover the data at all (e.g. more pairs than sensors)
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
        } catch (const NumericalError&) {  // no controller at rho_min: the trial keeps gamma_min = +inf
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
  for (const auto& [l, t] : trials) out.trials.push_back({std::pow(10.0, l), t.rho, t.gamma_min});
  out.c.assign(static_cast<std::size_t>(m), std::pow(10.0, best));
  out.rho_hint = trials.at(best).rho;
  out.uncertainty = std::move(trials.at(best).unc);
  out.rho_tolerance = p.penalty_rho_tolerance;
  return out;
}

namespace {

using clock = std::chrono::steady_clock;

double seconds_since(clock::time_point t0) { return std::chrono::duration<double>(clock::now() - t0).count(); }

// The stage line on stderr and each stage's wall time (design.json "seconds", keyed by the stage's
// number and first word); a stop request (SIGINT, SIGTERM) ends the design between stages.
class StageClock {
 public:
  explicit StageClock(bool progress) : progress_(progress) {}
  void operator()(const std::string& what) {
    io::throw_if_stop_requested("design");
    if (!stage_.empty()) seconds_.emplace_back(stage_, seconds_since(t_stage_));
    stage_ = what.substr(0, what.find(' ', 4));
    t_stage_ = clock::now();
    if (progress_) std::fprintf(stderr, "design: %s\n", what.c_str());
  }
  std::vector<std::pair<std::string, double>> seconds() const { return seconds_; }
  double total() const { return seconds_since(t_start_); }

 private:
  bool progress_;
  std::string stage_;
  clock::time_point t_start_ = clock::now(), t_stage_ = clock::now();
  std::vector<std::pair<std::string, double>> seconds_;
};

// The channel's data at the design's Reynolds number and at further ones (cover_re,
// disturbance_re), each computed once.
class DataByRe {
 public:
  DataByRe(const channel::ModelParameters& chan, const DesignParameters& p, const std::vector<double>& omega, bool progress)
      : chan_(chan), p_(p), omega_(omega), progress_(progress) {}
  const ChannelData& at(double re) {
    if (auto it = data_.find(re); it != data_.end()) return it->second;
    channel::ModelParameters c = chan_;
    c.re = re;
    return data_.emplace(re, channel_data(c, p_, omega_, progress_)).first->second;
  }

 private:
  const channel::ModelParameters& chan_;
  const DesignParameters& p_;
  const std::vector<double>& omega_;
  bool progress_;
  std::map<double, ChannelData> data_;
};

// Rule (e): the far points' rows, fitted like the sensor rows (automatic orders), and their
// weights q_f; sets d.far.G and d.far.q.
RowFits fit_far_rows(const ChannelData& data, const RowFits& fits, DisturbanceModel& d, const DesignParameters& p,
                     double s) {
  DesignParameters pf = p;
  pf.row_orders.clear();
  pf.warm_start_poles.clear();
  RowFits far = fit_rows(far_point_data(data, d.far, s), pf);
  d.far.G = far.fit.model;
  const int k = p.sensors;
  const auto q2k = per_channel(p.q2, k, "q2");
  const MatrixXcd Gc = fits.fit.model.eval({0.0, d.band_centre});
  const MatrixXcd Fc = far.fit.model.eval({0.0, d.band_centre});
  const double ref = q2k[static_cast<std::size_t>(k - 1)] * Gc.row(k - 1).norm();
  d.far.q.clear();
  for (int f = 0; f < Fc.rows(); ++f) d.far.q.push_back(p.objective_weight * ref / Fc.row(f).norm());
  return far;
}

// The printed-weights diagnostic needs only the data, the fits and the disturbance model and
// takes about as long as the stages after it on one core (its 12 readings and up to 12
// syntheses): it runs beside them on a second thread, joined at the end. It reads objects that are
// not changed after it starts; the fits, SLICOT and LAPACK keep no state between calls, and the
// check never calls DSDP, whose globals (options, event counters) would make the LMI of stage 5
// unsafe to run beside it. The result is the same as run in turn
// (DesignPipeline.PrintedWeightsInEveryReading compares it with a direct call).
std::future<PaperWeightsCheck> start_paper_weights(const ChannelData& data, const RowFits& fits,
                                                   const DisturbanceModel& sensors_objective, const DesignParameters& p,
                                                   double re, bool progress) {
  if (!p.paper_weights_check) return {};
  if (progress)
    std::fprintf(stderr, "design: the printed weights in several readings of their units (Theorem 1), beside the stages below\n");
  return std::async(std::launch::async, [&data, &fits, &sensors_objective, &p, re] {
    const auto t0 = clock::now();
    PaperWeightsCheck c = paper_weights_check(data, fits, sensors_objective, p, re, true);
    c.seconds = seconds_since(t0);
    return c;
  });
}

// Stage 9 for the reduced controllers: each stable one analysed like the full-order controller.
std::vector<ReducedAnalysis> analyse_reduced(const DesignResult& r, const PairResponse& pa, const DesignParameters& p) {
  std::vector<ReducedAnalysis> out;
  for (const auto& red : r.reduced) {
    ReducedAnalysis a;
    if (red.error.empty() && red.norms.stable) {
      a.analysed = true;
      a.analysis = closed_loop_analysis(pa, r.geometry, p, to_physical_controller(red.controller, r.shear_scale),
                                        r.disturbance.band(), false);
    }
    out.push_back(std::move(a));
  }
  return out;
}

}  // namespace

std::vector<std::vector<std::complex<double>>> DesignResult::row_poles() const {
  std::vector<std::vector<std::complex<double>>> out;
  for (const auto& row : fits.fit.rows) out.push_back(row.poles);
  return out;
}

DesignResult run_design(const channel::ModelParameters& chan, const DesignParameters& p,
                        const std::vector<double>& omega, bool progress) {
  StageClock stage(progress);
  const int k = p.sensors, nmeas = 1 + k, ncon = p.pairs;
  DesignResult res;
  res.parameters = p;
  res.nmeas = nmeas;
  res.ncon = ncon;
  const double s = res.shear_scale = p.shear_scale_for(chan.re);

  stage("1/9 frequency responses of the channel");
  const ChannelData data = channel_data(chan, p, omega, progress);
  res.geometry = data.geometry;
  DataByRe other(chan, p, omega, progress);
  std::vector<control::FrequencyResponse> sets = {scaled(data.G, s)};
  for (double re : p.cover_re) sets.push_back(scaled(other.at(re).G, s));

  stage("2/9 disturbance model (F_2pi, growth band)");
  res.disturbance = disturbance_model(data.pair, p, omega);
  for (double re : p.disturbance_re) {
    DisturbanceModel e = disturbance_model(other.at(re).pair, p, omega);
    res.disturbance.F_extra.push_back(e.far.empty() ? e.F : e.far.F);
    res.disturbance_extra.emplace_back(re, std::move(e));
  }

  stage("3/9 rational fits of the rows");
  res.fits = fit_rows(sets.front(), p);
  if (!res.disturbance.far.empty()) res.far_fits = fit_far_rows(data, res.fits, res.disturbance, p, s);
  DisturbanceModel sensors_objective = res.disturbance;  // the printed weights are checked on the paper's objective
  sensors_objective.far = {};
  auto printed = start_paper_weights(data, res.fits, sensors_objective, p, chan.re, progress);

  stage("4/9 weights");
  res.weights = design_weights(p.band_shift ? res.disturbance.band_centre / p.band_reference : 1.0,
                               res.disturbance.band_centre, p.bandwidth, p.band_reference);
  if (!p.residual_file.empty()) {  // a block behind another: the wave it meets is that block's residual
    res.residual = residual_spectrum(p.residual_file, res.disturbance.band(), p.residual_order);
    res.weights.W4 = control::series(res.weights.W4, res.residual.weight);
  }

  stage("5/9 coprime factors, Theorem 1, the uncertainty LMI and the control penalty (rule b)");
  const StateSpace& model = res.fits.fit.model;
  res.penalty = choose_control_penalty(sets, model, res.weights, per_channel(p.q2, k, "q2"), res.disturbance, p);

  stage("6/9 generalised plant (Fig. 7) and 7/9 performance level rho (bisection, verified syntheses)");
  const auto t_syn = clock::now();
  res.performance = performance_level(model, res.penalty.uncertainty, res.disturbance, res.weights, p, res.penalty.rho_hint);
  res.performance.seconds = seconds_since(t_syn);
  const PerformanceLevel& perf = res.performance;
  res.guaranteed = perf.guaranteed;
  res.status = perf.status;
  res.plant = to_physical_plant(perf.plant, nmeas, s);
  res.controller = to_physical_controller(perf.hinf.controller, s);

  stage("8/9 controller reduction (" + control::reduction_method_name(p.reduction_methods.front()) + " first), each verified");
  res.reduced = reduce_controllers(perf.plant, perf.hinf.controller, k, nmeas, ncon, p);

  stage("9/9 closed-loop frequency analysis (Figs. 9-11)");
  const PairResponse pa = analysis_response(chan, data.geometry, p, progress);
  res.analysis = closed_loop_analysis(pa, data.geometry, p, res.controller, res.disturbance.band());
  const auto check = downstream_check(res.analysis, data.geometry, p,
                                      chan.actuator == "pair" ? chan.panel_gap + chan.panel_length : 0.0);
  res.warnings = check.messages;
  res.amplifies = check.amplifies;
  if (res.guaranteed && res.amplifies && p.amplification_fails)
    res.status = "the design fails downstream (design.analysis.amplification = \"fail\"): " + res.warnings.front();
  res.reduced_analysis = analyse_reduced(res, pa, p);
  if (!p.analyse_re.empty()) {
    stage("robustness to the Reynolds number (nu-gap certificate, downstream reduction)");
    res.robustness = reynolds_robustness(chan, p, perf.plant, perf.hinf.controller, nmeas, ncon, s, omega, false,
                                         res.penalty.uncertainty, res.weights, perf.guaranteed);
  }
  if (printed.valid()) {
    stage("the printed weights (waiting for the check beside the stages)");
    res.paper_weights = printed.get();
    res.has_paper_weights = true;
  }
  res.mimo_data = sets.front();
  stage("done");
  res.stage_seconds = stage.seconds();
  res.seconds_total = stage.total();
  return res;
}

}  // namespace hinflow::design
