// [design] of the configuration: read_design_parameters. The keys, their types, defaults and
// ranges are declared in schema.cpp; the checks between keys are here.
#include "hinflow/design/design.hpp"
#include "hinflow/design/schema.hpp"
#include "hinflow/io/error.hpp"

#include <cmath>
#include <filesystem>

namespace hinflow::design {

Objective parse_objective(const std::string& name) {
  if (name == "sensors") return Objective::Sensors;
  if (name == "downstream") return Objective::Downstream;
  throw InputError("design.objective: unknown objective '" + name + "' (expected sensors or downstream)");
}

std::string objective_name(Objective o) {
  switch (o) {
    case Objective::Sensors: return "sensors";
    case Objective::Downstream: return "downstream";
  }
  return "?";
}

std::vector<double> read_lengths(io::SectionReader& r, const char* key) {
  std::vector<double> out;
  for (const auto& t : r.strings(key)) {
    const auto d = io::parse_pi_expression(t);
    if (!d) r.invalid(key, "not a length: \"" + t + "\" (write e.g. \"10pi\")");
    out.push_back(*d);
  }
  return out;
}

DesignParameters read_design_parameters(io::Config& cfg) {
  io::SectionReader r(cfg, config_section());  // types, defaults and ranges: schema.cpp
  DesignParameters p;
  p.sensors = r.integer("sensors");
  p.pairs = r.integer("pairs");
  const auto k = static_cast<std::size_t>(p.sensors), m = static_cast<std::size_t>(p.pairs);
  p.sensor_spacing = r.number("sensor_spacing");
  p.pair_spacing = r.number("pair_spacing");
  p.first_sensor = r.number("first_sensor");
  p.upstream_sensor = r.number("upstream_sensor");
  p.objective = parse_objective(r.string("objective"));
  p.objective_points.clear();
  for (double d : read_lengths(r, "objective_points")) {
    const double n = d / (2 * M_PI);
    if (!(n > 0.5) || std::abs(n - std::round(n)) > 1e-9 * n)
      r.invalid("objective_points", "each point must be a positive whole multiple of 2 pi (a whole number of F_2pi "
                                    "stages of eq. (26)), got " + number_text(d / M_PI, 6) + " pi");
    p.objective_points.push_back(std::round(n) * 2 * M_PI);
  }
  if (p.objective == Objective::Downstream && p.objective_points.empty())
    r.invalid("objective_points", "the downstream objective needs at least one point");
  p.objective_weight = r.number("objective_weight");
  // Row orders: one per sensor, one for every row, or "auto"; the paper's list is the default
  // for k = 4 only, "auto" for any other k.
  {
    const auto orders = p.sensors == 4 ? r.auto_per_channel_integers("row_orders", k)
                                       : r.auto_per_channel_integers("row_orders", k, std::nullopt);
    p.row_orders = orders ? *orders : std::vector<int>{};
  }
  p.order_min = r.integer("fit.order_min");
  p.order_max = r.integer("fit.order_max");
  if (p.order_max < p.order_min) r.invalid("fit.order_max", "need 1 <= order_min <= order_max");
  p.fit_tolerance = r.number("fit.tolerance");
  p.error_band_lo = r.number("error_band_lo");
  p.error_band_hi = r.number("error_band_hi");
  if (!(p.error_band_hi > p.error_band_lo)) r.invalid("error_band_hi", "need 0 <= error_band_lo < error_band_hi");
  p.disturbance_x = r.number("disturbance.x");
  p.disturbance_order = r.integer("disturbance.order");
  p.disturbance_lo = r.number("disturbance.omega_lo");
  p.disturbance_hi = r.number("disturbance.omega_hi");
  if (!(p.disturbance_hi > p.disturbance_lo)) r.invalid("disturbance.omega_hi", "need 0 < omega_lo < omega_hi");
  p.residual_file = r.string("disturbance.residual");
  p.residual_order = r.integer("disturbance.residual_order");
  if (!p.residual_file.empty() && !std::filesystem::exists(p.residual_file))
    r.invalid("disturbance.residual", "'" + p.residual_file + "' not found (the closedloop.h5 of the block upstream)");
  p.band_shift = r.flag("weights.band_shift");
  p.bandwidth = r.number("weights.bandwidth");
  p.shear_scale = r.number("weights.shear_scale");
  p.q2 = r.per_channel("weights.q2", k);
  if (auto c = r.auto_per_channel("weights.control_penalty", m)) p.control_penalty = *c;  // else "auto": empty
  p.penalty_start = r.number("weights.penalty_start");
  p.penalty_rho_tolerance = r.number("weights.penalty_rho_tolerance");
  p.w5 = r.number("weights.w5");
  p.w6 = r.number("weights.w6");
  p.lmi_prime = r.number("lmi.prime");
  p.lmi_epsilon = r.number("lmi.epsilon");
  p.gamma_target = r.number("gamma_target");
  p.rho = r.number("rho");
  p.rho_tolerance = r.number("rho_tolerance");
  p.rho_min = r.number("rho_min");
  p.rho_max = r.number("rho_max");
  if (!(p.rho_max > p.rho_min)) r.invalid("rho_max", "must be larger than design.rho_min");
  p.gamma_optimal = r.flag("gamma_optimal");
  p.gamma_tolerance = r.number("gamma_tolerance");
  p.reduced_orders = r.integers("reduction.orders");
  p.reduction_methods.clear();
  for (const auto& name : r.strings("reduction.methods")) p.reduction_methods.push_back(control::parse_reduction_method(name));
  if (p.reduction_methods.empty()) r.invalid("reduction.methods", "name at least one method");
  p.performance_levels = r.numbers("reduction.performance_levels");
  if (p.performance_levels.empty()) r.invalid("reduction.performance_levels", "give at least one level > 1");
  p.smallest_order = r.flag("reduction.smallest_order");
  p.refine_reduced = r.flag("reduction.refine");
  p.refine_rounds = r.integer("reduction.refine_rounds");
  p.refine_iterations = r.integer("reduction.refine_iterations");
  p.paper_weights_check = r.flag("paper_weights_check");
  p.disturbance_pair = r.number("analysis.disturbance_pair");
  p.analysis_lo = r.number("analysis.omega_lo");
  p.analysis_hi = r.number("analysis.omega_hi");
  if (!(p.analysis_hi > p.analysis_lo)) r.invalid("analysis.omega_hi", "need 0 < omega_lo < omega_hi");
  p.analysis_points = r.integer("analysis.points");
  p.analysis_downstream = r.number("analysis.downstream");
  p.analysis_probes = read_lengths(r, "analysis.probes");
  p.amplification_fails = r.string("analysis.amplification") == "fail";  // "warn": the schema allows no other
  for (double d : p.analysis_probes)
    if (!(d > 0) || d > p.analysis_downstream + 10 * M_PI + 1e-9)
      r.invalid("analysis.probes", "each probe in (0, analysis.downstream + 10 pi] past the last sensor (the analysis range)");
  p.cover_re = r.numbers("robustness.cover_re");
  p.disturbance_re = r.numbers("robustness.disturbance_re");
  p.analyse_re = r.numbers("robustness.analyse_re");
  return p;
}

}  // namespace hinflow::design
