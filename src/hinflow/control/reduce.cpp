#include "hinflow/control/reduce.hpp"

#include <string>

#include "hinflow/control/slicot.hpp"
#include "hinflow/io/error.hpp"

namespace hinflow::control {
namespace {

ReductionResult finish(const slicot::ReductionCall& c, const StateSpace& g, const char* who, const char* routine) {
  switch (c.info) {
    case 0:
      break;
    case 3:
      throw InputError(std::string(who) + ": the model has poles on (or too near) the imaginary axis (" + routine +
                       " INFO=3)");
    default:
      throw InputError(std::string(who) + ": SLICOT " + routine + " failed, INFO = " + std::to_string(c.info));
  }
  ReductionResult r;
  r.model = c.model;
  r.hankel_singular_values = c.hsv;
  r.unstable_order = g.states() - c.ns;
  const int rs = r.model.states() - r.unstable_order;
  r.error_bound = rs < c.ns ? 2.0 * c.hsv.tail(c.ns - rs).sum() : 0.0;
  r.error_lower_bound = rs < c.ns ? c.hsv(rs) : 0.0;
  return r;
}

void check_order(const StateSpace& g, int order, const char* who) {
  require(order >= 0 && order <= g.states(), std::string(who) + ": order " + std::to_string(order) +
                                                 " must lie in [0, " + std::to_string(g.states()) + "]");
}

}  // namespace

ReductionResult hankel_reduction(const StateSpace& g, int order) {
  check_order(g, order, "hankel_reduction");
  if (g.states() == 0) return ReductionResult{g, Eigen::VectorXd(0), 0, 0.0, 0.0};
  const auto c = slicot::ab09ed(g, order, 0.0);
  if (c.info == 0 && c.iwarn == 2)
    throw InputError("hankel_reduction: order " + std::to_string(order) + " is below the number of unstable poles " +
                     std::to_string(g.states() - c.ns));
  return finish(c, g, "hankel_reduction", "AB09ED");
}

ReductionResult balanced_truncation(const StateSpace& g, int order) {
  check_order(g, order, "balanced_truncation");
  if (g.states() == 0) return ReductionResult{g, Eigen::VectorXd(0), 0, 0.0, 0.0};
  const auto c = slicot::ab09md(g, order, 0.0);
  if (c.info == 0 && c.iwarn == 2)
    throw InputError("balanced_truncation: order " + std::to_string(order) +
                     " is below the number of unstable poles " + std::to_string(g.states() - c.ns));
  return finish(c, g, "balanced_truncation", "AB09MD");
}

}  // namespace hinflow::control
