// design_numbers(): the one place where a study reads a design's report (design.json).
//
// When design.json changes, adjust the JSON pointers below and nothing else. Each entry lists the pointers tried in order;
// the first that holds a number wins, none gives NaN (so a renamed entry shows up as an empty
// column, never as a wrong number or a crash).
#include <cmath>

#include "hinflow/io/error.hpp"
#include "hinflow/study/study.hpp"

namespace hinflow::study {
namespace {

const io::Json* at(const io::Json& j, const char* pointer) {
  const io::Json::json_pointer p(pointer);
  return j.contains(p) ? &j.at(p) : nullptr;
}

double number(const io::Json& j, std::initializer_list<const char*> pointers) {
  for (const char* p : pointers)
    if (const auto* v = at(j, p); v && v->is_number()) return v->get<double>();
  return NAN;
}

std::string short_number(double x) { return number_text(x, 6); }

}  // namespace

DesignNumbers design_numbers(const io::Json& j) {
  DesignNumbers n;
  n.gamma = number(j, {"/synthesis/gamma"});
  // The performance level rho (the largest with a verified gamma <= gamma_target).
  n.rho = number(j, {"/synthesis/rho"});
  // The robust-stability channel alone: its norm (< 1: Theorem 1 holds with margin 1 / norm).
  n.rs_norm = number(j, {"/synthesis/robust_stability_norm"});
  n.closed_loop_abscissa = number(j, {"/synthesis/closed_loop_abscissa"});
  n.theorem1_ratio = number(j, {"/validation/final_worst_norm_ratio"});
  n.reduction_022 = number(j, {"/closed_loop_analysis/reduction_factor_at_0.22"});
  n.reduction_band_min = number(j, {"/closed_loop_analysis/reduction_factor_min_in_growth_band"});
  n.reduction_band_max = number(j, {"/closed_loop_analysis/reduction_factor_max_in_growth_band"});
  n.peak_control = number(j, {"/closed_loop_analysis/peak_control_effort", "/closed_loop_analysis/max_control"});
  if (const auto* pts = at(j, "/closed_loop_analysis/probes/points"); pts && pts->is_array() && !pts->empty()) {
    n.far_reduction_band_min = number(pts->back(), {"/reduction_min_in_growth_band"});
    n.far_reduction_band_rms = number(pts->back(), {"/reduction_band_rms_flat_spectrum"});
  }
  n.model_order = number(j, {"/fit/model_order"});
  n.plant_order = number(j, {"/plant/order"});
  n.controller_order = number(j, {"/synthesis/controller_order"});
  n.seconds = number(j, {"/seconds_total"});
  if (const auto* rows = at(j, "/fit/rows"); rows && rows->is_array()) {
    int c = 0;
    for (const auto& r : *rows) c += r.value("converged", false) ? 1 : 0;
    n.fits_converged = c;
  }
  if (const auto* s = at(j, "/synthesis/closed_loop_stable"); s && s->is_boolean()) n.closed_loop_stable = s->get<bool>();
  if (const auto* red = at(j, "/reduction"); red && red->is_array()) {
    for (const auto& e : *red) {
      if (!e.contains("order")) continue;
      if (!n.reduced_orders.empty()) n.reduced_orders += " ", n.reduced_gamma += " ";
      // "32" for the primary method's reduction (design.reduction.methods[0]), "32:hankel",
      // "32:performance_smallest" for the others: without the method the entries of two methods
      // at one order could not be told apart. A design.json without "primary" (before the
      // performance method) had closed_loop as its primary method.
      n.reduced_orders += std::to_string(e["order"].get<int>());
      if (const auto* m = at(e, "/method"); m && m->is_string()) {
        const auto* pr = at(e, "/primary");
        const bool primary = pr && pr->is_boolean() ? pr->get<bool>() && m->get<std::string>().find("_smallest") == std::string::npos
                                                    : m->get<std::string>() == "closed_loop";
        if (!primary) n.reduced_orders += ":" + m->get<std::string>();
      }
      const auto* g = at(e, "/gamma");
      n.reduced_gamma += g == nullptr ? "error" : g->is_number() ? short_number(g->get<double>()) : g->get<std::string>();
    }
  }
  if (const auto* w = at(j, "/warnings"); w && w->is_array())
    for (const auto& e : *w)
      if (e.is_string()) n.warnings += (n.warnings.empty() ? "" : "; ") + e.get<std::string>();
  // Status: the design's own verdict when it gives one, else gamma < 1 with a stable loop
  // (Theorem 1: robust stability for the model set (22)).
  bool guaranteed = n.closed_loop_stable && n.gamma < 1.0;
  if (const auto* g = at(j, "/robust_stability_guaranteed"); g && g->is_boolean()) guaranteed = g->get<bool>();
  if (const auto* s = at(j, "/status"); s && s->is_string()) guaranteed = s->get<std::string>() == "ok";
  n.status = guaranteed ? "ok" : "no_guarantee";
  if (!guaranteed) {
    // design.json "status" is "ok" or the reason there is no guarantee
    if (const auto* s = at(j, "/status"); s && s->is_string() && s->get<std::string>() != "ok") n.note = s->get<std::string>();
    else n.note = !n.closed_loop_stable ? "the closed loop is not stable"
                                        : "gamma = " + short_number(n.gamma) + " >= 1: no robust-stability guarantee";
  }
  return n;
}

}  // namespace hinflow::study
