#pragma once
// hinflow::control::reduce_model — one entry point for every reduction method.
//
// Purpose
//   The methods of reduce.hpp (open loop: Hankel, balanced truncation) and of
//   controller_reduction.hpp (a controller u = K y in its loop lft(P, K): performance-preserving,
//   closed-loop, SB16AD), named by ReductionMethod, each followed by the verification of the
//   closed loop (AB13DD) and, when asked, the fixed-order descent (refine_controller). Used by
//   `hinflow reduce` and by the Python module (hinflow.reduce).
// Errors
//   InputError: a method that needs the loop without a plant, a plant whose nmeas/ncon do not fit
//   the model, a controller that does not stabilise the plant where the method needs it to.
#include <functional>
#include <string>
#include <vector>

#include "hinflow/control/reduce.hpp"
#include "hinflow/control/statespace.hpp"

namespace hinflow::control {

enum class ReductionMethod { Hankel, Balanced, Performance, ClosedLoop, Sb16ad };
/// "hankel", "balanced", "performance", "closed_loop", "sb16ad"; InputError naming the choices.
ReductionMethod parse_reduction_method(const std::string& name);
std::string reduction_method_name(ReductionMethod m);
/// True for the methods that reduce a controller in its loop (they need the plant).
bool needs_loop(ReductionMethod m);

struct ReduceRequest {
  ReductionMethod method = ReductionMethod::Hankel;
  int order = 0;
  /// The loop the model (a controller u = K y) sits in, when has_plant.
  StateSpace plant;
  bool has_plant = false;
  int nmeas = 0, ncon = 0;
  double gamma_p = 0;               ///< performance: the parametrisation's level (0: the ladder)
  std::vector<double> levels = {1.005, 1.01, 1.02, 1.05, 1.1};  ///< performance without gamma_p
  int refine = 0;                   ///< rounds of the fixed-order descent (needs the plant)
  std::function<void(long, long)> progress;  ///< descent iterations done / total
  std::string model_name = "the model", plant_name = "the plant";  ///< for messages
};

struct ReduceOutcome {
  ReductionResult reduced;          ///< the reduced model, Hankel singular values, bounds
  double gamma_full = 0;            ///< closed-loop gamma of the full model (with a plant; +inf: unstable)
  double gamma = 0;                 ///< closed-loop gamma of the reduced one (after the descent)
  double gamma_unrefined = 0;       ///< before the descent
  double gamma_p = 0;               ///< performance: the level used
};

ReduceOutcome reduce_model(const StateSpace& model, const ReduceRequest& request);

}  // namespace hinflow::control
