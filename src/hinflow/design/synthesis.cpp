// Stage 7 of the design: the performance level rho (design.hpp, rule (c)) and the verified
// gamma-optimal synthesis at that level. See stages.hpp.
#include <cmath>
#include <cstdio>

#include "hinflow/control/interconnect.hpp"
#include "hinflow/control/norms.hpp"
#include "hinflow/design/design.hpp"

namespace hinflow::design {
namespace {

using control::StateSpace;

StateSpace columns(const StateSpace& g, int first, int count) {
  return {g.A, g.B.middleCols(first, count), g.C, g.D.middleCols(first, count)};
}

std::string fmt(double x) { return number_text(x, 4); }

}  // namespace

LoopNorms loop_norms(const StateSpace& plant, const StateSpace& controller, int k, int nmeas, int ncon) {
  LoopNorms n;
  const StateSpace cl = control::lft(plant, controller, nmeas, ncon);
  n.stable = control::is_stable(cl);
  if (!n.stable) {
    n.total = n.robust_stability = n.performance = std::numeric_limits<double>::infinity();
    return n;
  }
  n.total = control::hinf_norm(cl).norm;
  n.robust_stability = control::hinf_norm(columns(cl, 0, k)).norm;                // z <- w1
  n.performance = control::hinf_norm(columns(cl, k, cl.inputs() - k)).norm;       // z <- [w2 w3 w4]
  return n;
}

RhoSearch rho_search(const StateSpace& model, const UncertaintyModel& u, const DisturbanceModel& d, const Weights& w,
                     const DesignParameters& p, double tolerance, double hint) {
  const int k = model.outputs(), m = model.inputs(), nmeas = 1 + k, ncon = m;
  control::HinfOptions ho;
  ho.gamma_tolerance = p.gamma_tolerance;
  RhoSearch r;
  auto feasible = [&](double rho) {
    auto a = control::hinf_controller(generalized_plant(plant_blocks(model, u, d, w, p, rho)), nmeas, ncon,
                                      p.gamma_target, ho);
    ++r.probes_run;
    r.probes.push_back({rho, a.feasible, a.reason});
    if (a.feasible && rho > r.rho) {
      r.rho = rho;
      r.attempt = std::move(a);
      return true;
    }
    return a.feasible;
  };
  // bracket [lo feasible, hi infeasible] by factors of `step` from the hint, then bisect in log rho
  const double start = hint > 0 ? hint : 1.0, step = hint > 0 ? 1.5 : 4.0;
  double lo = 0, hi = 0;
  if (feasible(start)) {
    lo = start;
    for (double x = start * step; x <= p.rho_max; x *= step) {
      if (!feasible(x)) {
        hi = x;
        break;
      }
      lo = x;
    }
  } else {
    hi = start;
    for (double x = start / step; x >= p.rho_min; x /= step) {
      if (feasible(x)) {
        lo = x;
        break;
      }
      hi = x;
    }
  }
  if (lo > 0 && hi > 0)
    while (hi / lo - 1 > tolerance) {
      const double mid = std::sqrt(lo * hi);
      (feasible(mid) ? lo : hi) = mid;
    }
  return r;
}

PerformanceLevel performance_level(const StateSpace& model, const UncertaintyModel& u, const DisturbanceModel& d,
                                   const Weights& w, const DesignParameters& p, double hint) {
  const int k = model.outputs(), m = model.inputs(), nmeas = 1 + k, ncon = m;
  auto plant_at = [&](double rho) { return generalized_plant(plant_blocks(model, u, d, w, p, rho)); };
  control::HinfOptions ho;
  ho.gamma_tolerance = p.gamma_tolerance;
  PerformanceLevel r;
  std::string note;
  std::vector<RhoProbe> probes;
  bool optimal = p.gamma_optimal;
  if (p.rho > 0) {
    r.rho = p.rho;
    optimal = true;
    note = "rho given (design.rho)";
  } else {
    RhoSearch s = rho_search(model, u, d, w, p, p.rho_tolerance, hint);
    probes = s.probes;
    if (s.rho > 0) {
      r.rho = s.rho;
      note = "largest rho with verified gamma <= gamma_target, to " + fmt(p.rho_tolerance) + " (relative)";
      if (!optimal) {
        r.hinf.controller = s.attempt.controller;
        r.hinf.gamma = s.attempt.closed_loop_norm;
        r.hinf.closed_loop = s.attempt.closed_loop;
        r.hinf.closed_loop_norm = s.attempt.closed_loop_norm;
        r.hinf.peak_frequency = s.attempt.peak_frequency;
        r.hinf.closed_loop_stable = true;
        r.hinf.closed_loop_abscissa = s.attempt.closed_loop_abscissa;
        r.hinf.iterations = s.probes_run;
      }
    } else {
      r.rho = p.rho_min;
      optimal = true;
      note = "gamma_target is not reached even at rho_min: gamma-optimal design there";
    }
  }
  r.plant = plant_at(r.rho);
  if (optimal) r.hinf = control::hinf_synthesis(r.plant, nmeas, ncon, ho);
  r.norms = loop_norms(r.plant, r.hinf.controller, k, nmeas, ncon);
  r.guaranteed = r.hinf.closed_loop_stable && r.hinf.gamma < 1.0;
  if (r.guaranteed) {
    r.status = "ok";
  } else {
    if (p.rho > 0)
      r.status = "no robust-stability guarantee: gamma = " + fmt(r.hinf.gamma) + " >= 1 at the given performance weighting "
                 "design.rho = " + fmt(r.rho) + " (robust-stability channel alone " + fmt(r.norms.robust_stability) +
                 "): lower design.rho, or set it to 0 for the largest rho with gamma <= gamma_target";
    else
      r.status = "no robust-stability guarantee: gamma = " + fmt(r.hinf.gamma) + " >= 1 at the smallest performance weighting rho = " +
                 fmt(r.rho) + "; the robust-stability channel alone needs " + fmt(r.norms.robust_stability) +
                 ", so the model set (22) is too large for this configuration: raise the fit orders (design.row_orders) "
                 "to shrink the uncertainty W1, give a larger design.weights.control_penalty, or place the sensors "
                 "closer to the pairs";
  }
  r.rho_rule = note;
  r.gamma_optimal = optimal;
  r.gamma_target = p.gamma_target;
  r.probes = std::move(probes);
  return r;
}

}  // namespace hinflow::design
