// Stage 8 of the design: reduced-order controllers, each verified in the closed loop of the
// design plant. See stages.hpp and control/controller_reduction.hpp.
#include <map>
#include <memory>
#include <string>
#include <tuple>

#include "hinflow/control/controller_reduction.hpp"
#include "hinflow/control/interconnect.hpp"
#include "hinflow/control/norms.hpp"
#include "hinflow/control/reduce.hpp"
#include "hinflow/design/design.hpp"

namespace hinflow::design {

using control::ReductionMethod;

std::string method_label(const ReducedController& r) {
  return control::reduction_method_name(r.method) + (r.refined ? "_refined" : "") + (r.smallest ? "_smallest" : "");
}

std::vector<ReducedController> reduce_controllers(const control::StateSpace& plant, const control::StateSpace& K,
                                                  int k, int nmeas, int ncon, const DesignParameters& p) {
  std::vector<ReducedController> out;
  const ReductionMethod primary = p.reduction_methods.front();
  const bool in_loop = primary == ReductionMethod::ClosedLoop || primary == ReductionMethod::Performance;
  // Built on first use, then shared by every order: the closed-loop weights and the
  // parametrisations (their Gramians do not depend on the order).
  control::ClosedLoopReduction cl;
  bool cl_built = false;
  std::string cl_error;
  auto closed_loop = [&]() -> const control::ClosedLoopReduction& {
    if (!cl_built) {
      cl_built = true;
      try {
        cl.compute(plant, nmeas, ncon, K);
      } catch (const std::exception& e) {
        cl_error = e.what();
      }
    }
    if (!cl_error.empty()) throw std::runtime_error(cl_error);
    return cl;
  };
  std::unique_ptr<control::PerformanceLadder> ladder;
  auto performance = [&]() -> const control::PerformanceLadder& {
    if (!ladder)
      ladder = std::make_unique<control::PerformanceLadder>(
          plant, nmeas, ncon, control::closed_loop_hinf_norm(plant, K, nmeas, ncon), p.performance_levels);
    return *ladder;
  };
  const control::StateSpace P22(plant.A, plant.B.rightCols(ncon), plant.C.bottomRows(nmeas),
                                plant.D.bottomRightCorner(nmeas, ncon));
  auto one = [&](int order, ReductionMethod method, bool refine) {
    ReducedController r;
    r.order = order;
    r.method = method;
    r.primary = method == primary;
    try {
      switch (method) {
        case ReductionMethod::ClosedLoop: r.controller = closed_loop().reduce(order).controller; break;
        case ReductionMethod::Performance: {
          // every level's reduction verified; the smallest closed-loop gamma is kept
          auto c = performance().best(order);
          r.controller = std::move(c.controller);
          r.gamma_p = c.gamma_p;
          r.levels = std::move(c.levels);
          break;
        }
        case ReductionMethod::Sb16ad: r.controller = control::sb16ad_reduction(P22, K, order, 'P').controller; break;
        case ReductionMethod::Hankel: r.controller = control::hankel_reduction(K, order).model; break;
        case ReductionMethod::Balanced: r.controller = control::balanced_truncation(K, order).model; break;
      }
      if (refine && (method == ReductionMethod::ClosedLoop || method == ReductionMethod::Performance) &&
          control::is_stable(control::lft(plant, r.controller, nmeas, ncon))) {
        control::RefineOptions ro;
        ro.rounds = p.refine_rounds;
        ro.iterations = p.refine_iterations;
        r.controller = control::refine_controller(plant, nmeas, ncon, r.controller, ro).controller;
        r.refined = true;
      }
      r.order = r.controller.states();
      r.norms = loop_norms(plant, r.controller, k, nmeas, ncon);
    } catch (const std::exception& e) {
      r.error = e.what();
    }
    return r;
  };
  // Each (order, method, refine) reduced and verified once: the smallest-order search below asks
  // again for orders the list above has (and bisection ends on an order it has just verified).
  std::map<std::tuple<int, ReductionMethod, bool>, ReducedController> done;
  auto reduced = [&](int order, ReductionMethod method, bool refine) -> const ReducedController& {
    const auto key = std::make_tuple(order, method, refine);
    auto it = done.find(key);
    if (it == done.end()) it = done.emplace(key, one(order, method, refine)).first;
    return it->second;
  };
  for (int order : p.reduced_orders) {
    if (order >= K.states()) continue;
    for (const ReductionMethod m : p.reduction_methods) out.push_back(reduced(order, m, p.refine_reduced));
  }
  if (p.smallest_order && in_loop) {
    // Smallest order with a verified gamma < 1 by the primary method: bisection on the order
    // between an order that fails and one that passes (the full order passes when gamma < 1).
    auto passes = [&](int order) {
      const auto& r = reduced(order, primary, false);
      return r.error.empty() && r.norms.stable && r.norms.total < 1.0;
    };
    int hi = K.states(), lo = 0;  // passes(hi) assumed (the full controller), lo fails by convention
    for (int order : p.reduced_orders)
      if (order < hi && passes(order)) hi = order;
    while (hi - lo > 1) {
      const int mid = (lo + hi) / 2;
      (passes(mid) ? hi : lo) = mid;
    }
    if (hi < K.states()) {
      ReducedController r = reduced(hi, primary, false);
      r.smallest = true;
      out.push_back(std::move(r));
    }
  }
  return out;
}

}  // namespace hinflow::design
