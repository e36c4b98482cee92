#include "hinflow/control/reduce_model.hpp"

#include <cmath>

#include "hinflow/control/controller_reduction.hpp"
#include "hinflow/control/norms.hpp"
#include "hinflow/io/error.hpp"

namespace hinflow::control {
namespace {

constexpr std::pair<ReductionMethod, const char*> kMethods[] = {{ReductionMethod::Hankel, "hankel"},
                                                              {ReductionMethod::Balanced, "balanced"},
                                                              {ReductionMethod::Performance, "performance"},
                                                              {ReductionMethod::ClosedLoop, "closed_loop"},
                                                              {ReductionMethod::Sb16ad, "sb16ad"}};

ReductionResult from_controller_reduction(const ControllerReduction& c) {
  ReductionResult r;
  r.model = c.controller;
  r.hankel_singular_values = c.weighted_hsv;
  r.unstable_order = c.unstable_order;
  return r;
}

}  // namespace

ReductionMethod parse_reduction_method(const std::string& name) {
  for (const auto& [m, n] : kMethods)
    if (name == n) return m;
  throw InputError("--method: expected 'hankel', 'balanced', 'performance', 'closed_loop' or 'sb16ad', got '" + name +
                   "'");
}

std::string reduction_method_name(ReductionMethod m) {
  for (const auto& [mm, n] : kMethods)
    if (mm == m) return n;
  return "?";
}

bool needs_loop(ReductionMethod m) {
  return m == ReductionMethod::Performance || m == ReductionMethod::ClosedLoop || m == ReductionMethod::Sb16ad;
}

ReduceOutcome reduce_model(const StateSpace& g, const ReduceRequest& q) {
  const std::string method = reduction_method_name(q.method);
  require(!needs_loop(q.method) || q.has_plant, "method " + method + " needs the plant the controller sits in");
  require(q.refine >= 0, "refine: expected a number of rounds >= 0, got " + std::to_string(q.refine));
  require(q.refine == 0 || q.has_plant, "refine needs the plant the controller sits in");
  const StateSpace& p = q.plant;
  if (q.has_plant) {
    require(q.nmeas >= 1 && q.ncon >= 1 && q.nmeas < p.outputs() && q.ncon < p.inputs(),
            q.plant_name + ": nmeas = " + std::to_string(q.nmeas) + ", ncon = " + std::to_string(q.ncon) +
                " do not fit a " + std::to_string(p.outputs()) + " x " + std::to_string(p.inputs()) + " plant");
    require(g.inputs() == q.nmeas && g.outputs() == q.ncon,
            q.model_name + ": the controller is " + std::to_string(g.outputs()) + " x " + std::to_string(g.inputs()) +
                ", the plant needs " + std::to_string(q.ncon) + " x " + std::to_string(q.nmeas));
  }
  ReduceOutcome out;
  out.gamma_full = q.has_plant ? closed_loop_hinf_norm(p, g, q.nmeas, q.ncon) : 0.0;
  switch (q.method) {
    case ReductionMethod::Performance:
      if (q.gamma_p > 0) {
        out.reduced = from_controller_reduction(PerformanceReduction(p, q.nmeas, q.ncon, q.gamma_p).reduce(q.order));
        out.gamma_p = q.gamma_p;
      } else {
        require(std::isfinite(out.gamma_full), q.model_name + ": the controller does not stabilise " + q.plant_name);
        const auto c = PerformanceLadder(p, q.nmeas, q.ncon, out.gamma_full, q.levels).best(q.order);
        out.reduced.model = c.controller;
        out.gamma_p = c.gamma_p;
      }
      break;
    case ReductionMethod::Hankel: out.reduced = hankel_reduction(g, q.order); break;
    case ReductionMethod::Balanced: out.reduced = balanced_truncation(g, q.order); break;
    case ReductionMethod::ClosedLoop:
      out.reduced = from_controller_reduction(closed_loop_reduction(p, q.nmeas, q.ncon, g, q.order));
      break;
    case ReductionMethod::Sb16ad: {
      const StateSpace p22(p.A, p.B.rightCols(q.ncon), p.C.bottomRows(q.nmeas), p.D.bottomRightCorner(q.nmeas, q.ncon));
      out.reduced = from_controller_reduction(sb16ad_reduction(p22, g, q.order, 'P'));
      break;
    }
  }
  out.gamma = q.has_plant ? closed_loop_hinf_norm(p, out.reduced.model, q.nmeas, q.ncon) : 0.0;
  out.gamma_unrefined = out.gamma;
  if (q.refine > 0) {
    require(std::isfinite(out.gamma), "refine: the reduced controller does not stabilise " + q.plant_name +
                                          " (the descent needs a stabilising start)");
    RefineOptions ro;
    ro.rounds = q.refine;
    ro.progress = q.progress;
    const auto res = refine_controller(p, q.nmeas, q.ncon, out.reduced.model, ro);
    out.reduced.model = res.controller;
    out.gamma = res.gamma;
  }
  return out;
}

}  // namespace hinflow::control
