// design_numbers(): the one place where a study takes its numbers from a design (the typed
// design::DesignResult; design.json is written from the same result by design::design_report).
#include <cmath>

#include "hinflow/io/error.hpp"
#include "hinflow/study/study.hpp"

namespace hinflow::study {

DesignNumbers design_numbers(const design::DesignResult& r) {
  DesignNumbers n;
  const auto& perf = r.performance;
  n.gamma = perf.hinf.gamma;
  n.rho = perf.rho;  // the performance level (the largest with a verified gamma <= gamma_target)
  n.rs_norm = perf.norms.robust_stability;  // < 1: Theorem 1 holds with margin 1 / norm
  n.closed_loop_abscissa = perf.hinf.closed_loop_abscissa;
  n.closed_loop_stable = perf.hinf.closed_loop_stable;
  n.theorem1_ratio = r.penalty.uncertainty.validation.worst_norm_ratio;
  n.reduction_022 = r.analysis.reduction_022;
  n.reduction_band_min = r.analysis.reduction_min;
  n.reduction_band_max = r.analysis.reduction_max;
  n.reduction_peak = r.analysis.reduction_peak;
  n.growth_peak_omega = r.analysis.growth_peak_omega;
  n.peak_control = r.analysis.peak_effort;
  if (!r.analysis.probes.empty()) {  // the most downstream probe
    n.far_reduction_band_min = r.analysis.probes.back().min_in_band;
    n.far_reduction_band_rms = r.analysis.probes.back().band_rms;
  }
  n.model_order = r.fits.fit.model.states();
  n.plant_order = perf.plant.states();
  n.controller_order = perf.hinf.controller.states();
  n.seconds = r.seconds_total;
  int converged = 0;
  for (const auto& row : r.fits.fit.rows) converged += row.converged ? 1 : 0;
  n.fits_converged = converged;
  for (const auto& red : r.reduced) {
    if (!n.reduced_orders.empty()) n.reduced_orders += " ", n.reduced_gamma += " ";
    // "32" for the primary method's reduction (design.reduction.methods[0]), "32:hankel",
    // "32:performance_smallest" for the others: without the method the entries of two methods at
    // one order could not be told apart.
    n.reduced_orders += std::to_string(red.order);
    if (!red.primary || red.smallest) n.reduced_orders.append(":").append(design::method_label(red));
    n.reduced_gamma += !red.error.empty()               ? std::string("error")
                       : std::isfinite(red.norms.total) ? number_text(red.norms.total, 6)
                                                        : std::string("inf");
  }
  for (const auto& w : r.warnings) n.warnings += (n.warnings.empty() ? "" : "; ") + w;
  n.status = !r.guaranteed ? "no_guarantee" : r.succeeded() ? "ok" : "amplifies";
  if (!r.succeeded()) n.note = r.status;  // why there is no guarantee, or where the shear grows
  return n;
}

}  // namespace hinflow::study
