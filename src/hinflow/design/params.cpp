// [design] of the configuration: read_design_parameters (keys documented in examples/paper.toml).
#include <cmath>

#include "hinflow/design/design.hpp"
#include "hinflow/io/error.hpp"

namespace hinflow::design {
namespace {

// One number (the same for every channel) or a list of 1 or n positive numbers.
std::vector<double> per_channel(io::Config& cfg, const char* key, const std::vector<double>& def, std::size_t n,
                                const char* count_key) {
  std::vector<double> v = def;
  bool scalar = false;
  if (cfg.has(key)) {
    try {
      v = {cfg.get(key, 0.0)};
      scalar = true;
    } catch (const InputError&) {
    }
  }
  if (!scalar) v = cfg.get(key, def);
  if (v.size() == 1) v.assign(n, v.front());
  if (v.size() != n)
    io::Config::invalid(key, "expected one number or " + std::to_string(n) + " (" + count_key + ") entries, got " +
                                 std::to_string(v.size()));
  for (double x : v)
    if (!(x > 0) || !std::isfinite(x)) io::Config::invalid(key, "entries must be positive and finite");
  return v;
}

}  // namespace

DesignParameters read_design_parameters(io::Config& cfg) {
  DesignParameters p;
  p.sensors = cfg.get("design.sensors", p.sensors);
  p.pairs = cfg.get("design.pairs", p.pairs);
  if (p.sensors < 1 || p.sensors > 16) io::Config::invalid("design.sensors", "must be in 1..16");
  if (p.pairs < 1 || p.pairs > 16) io::Config::invalid("design.pairs", "must be in 1..16");
  p.sensor_spacing = cfg.get_pi("design.sensor_spacing", p.sensor_spacing);
  p.pair_spacing = cfg.get_pi("design.pair_spacing", p.pair_spacing);
  if (!(p.sensor_spacing > 0)) io::Config::invalid("design.sensor_spacing", "must be positive");
  if (!(p.pair_spacing > 0)) io::Config::invalid("design.pair_spacing", "must be positive");
  p.first_sensor = cfg.get_pi("design.first_sensor", p.first_sensor);
  p.upstream_sensor = cfg.get_pi("design.upstream_sensor", p.upstream_sensor);
  if (!(p.upstream_sensor > 0)) io::Config::invalid("design.upstream_sensor", "must be positive (distance upstream of sensor 1)");
  // Row orders: a list of k orders, one order for every row, or "auto".
  {
    const char* key = "design.row_orders";
    std::vector<int> def = p.sensors == 4 ? p.row_orders : std::vector<int>{};
    bool automatic = false;
    if (cfg.has(key)) {
      try {
        const std::string s = cfg.get(key, std::string("auto"));
        if (s != "auto") io::Config::invalid(key, "expected \"auto\", one order or " + std::to_string(p.sensors) + " orders, got \"" + s + "\"");
        automatic = true;
      } catch (const InputError& e) {
        if (std::string(e.what()).find("expected \"auto\"") != std::string::npos) throw;
      }
      if (!automatic) {
        try {
          const int n = cfg.get(key, 0);
          if (n < 1) io::Config::invalid(key, "orders must be >= 1");
          def.assign(static_cast<std::size_t>(p.sensors), n);
          automatic = false;
        } catch (const InputError& e) {
          if (std::string(e.what()).find("orders must be") != std::string::npos) throw;
          def = cfg.get_ints(key, def, 1);
        }
      }
    } else if (def.empty()) {
      cfg.get(key, std::string("auto"));  // record the resolved choice
    } else {
      def = cfg.get_ints(key, def, 1);
    }
    p.row_orders = automatic ? std::vector<int>{} : def;
    if (!p.row_orders.empty() && static_cast<int>(p.row_orders.size()) != p.sensors)
      io::Config::invalid(key, "needs one order per sensor (" + std::to_string(p.sensors) + "), one order for all rows, or \"auto\"");
  }
  p.order_min = cfg.get("design.fit.order_min", p.order_min);
  p.order_max = cfg.get("design.fit.order_max", p.order_max);
  if (p.order_min < 1 || p.order_max < p.order_min) io::Config::invalid("design.fit.order_max", "need 1 <= order_min <= order_max");
  p.fit_tolerance = cfg.get("design.fit.tolerance", p.fit_tolerance);
  if (!(p.fit_tolerance > 0 && p.fit_tolerance < 1)) io::Config::invalid("design.fit.tolerance", "must be in (0, 1)");
  p.error_band_lo = cfg.get("design.error_band_lo", p.error_band_lo);
  p.error_band_hi = cfg.get("design.error_band_hi", p.error_band_hi);
  if (!(p.error_band_hi > p.error_band_lo && p.error_band_lo >= 0)) io::Config::invalid("design.error_band_hi", "need 0 <= error_band_lo < error_band_hi");
  p.disturbance_x = cfg.get_pi("design.disturbance.x", p.disturbance_x);
  p.disturbance_order = cfg.get("design.disturbance.order", p.disturbance_order);
  if (p.disturbance_order < 1) io::Config::invalid("design.disturbance.order", "must be >= 1");
  p.disturbance_lo = cfg.get("design.disturbance.omega_lo", p.disturbance_lo);
  p.disturbance_hi = cfg.get("design.disturbance.omega_hi", p.disturbance_hi);
  if (!(p.disturbance_hi > p.disturbance_lo && p.disturbance_lo > 0))
    io::Config::invalid("design.disturbance.omega_hi", "need 0 < omega_lo < omega_hi");
  p.band_shift = cfg.get("design.weights.band_shift", p.band_shift);
  p.shear_scale = cfg.get("design.weights.shear_scale", p.shear_scale);
  if (!(p.shear_scale >= 0)) io::Config::invalid("design.weights.shear_scale", "must be >= 0 (0: the rule shear_scale = Re)");
  p.q2 = per_channel(cfg, "design.weights.q2", p.q2, static_cast<std::size_t>(p.sensors), "design.sensors");
  {
    const char* key = "design.weights.control_penalty";
    bool automatic = !cfg.has(key);
    if (!automatic) {
      try {
        automatic = cfg.get(key, std::string("auto")) == "auto";
        if (!automatic) io::Config::invalid(key, "expected \"auto\", one number or one per pair");
      } catch (const InputError& e) {
        if (std::string(e.what()).find("expected \"auto\"") != std::string::npos) throw;
      }
    } else {
      cfg.get(key, std::string("auto"));
    }
    if (!automatic) p.control_penalty = per_channel(cfg, key, {1.0}, static_cast<std::size_t>(p.pairs), "design.pairs");
  }
  p.penalty_start = cfg.get("design.weights.penalty_start", p.penalty_start);
  if (!(p.penalty_start > 0)) io::Config::invalid("design.weights.penalty_start", "must be positive");
  p.w5 = cfg.get("design.weights.w5", p.w5);
  p.w6 = cfg.get("design.weights.w6", p.w6);
  if (!(p.w5 > 0)) io::Config::invalid("design.weights.w5", "must be positive (D21 full row rank)");
  if (!(p.w6 > 0)) io::Config::invalid("design.weights.w6", "must be positive (D21 full row rank)");
  p.lmi_prime = cfg.get("design.lmi.prime", p.lmi_prime);
  if (!(p.lmi_prime > 0)) io::Config::invalid("design.lmi.prime", "must be positive");
  p.lmi_epsilon = cfg.get("design.lmi.epsilon", p.lmi_epsilon);
  if (!(p.lmi_epsilon > 0 && p.lmi_epsilon < 1)) io::Config::invalid("design.lmi.epsilon", "must be in (0, 1)");
  p.gamma_target = cfg.get("design.gamma_target", p.gamma_target);
  if (!(p.gamma_target > 0 && p.gamma_target < 1))
    io::Config::invalid("design.gamma_target", "must be in (0, 1): gamma < 1 is the robust-stability guarantee");
  p.rho = cfg.get("design.rho", p.rho);
  if (!(p.rho >= 0)) io::Config::invalid("design.rho", "must be >= 0 (0: the largest rho with gamma <= gamma_target)");
  p.rho_tolerance = cfg.get("design.rho_tolerance", p.rho_tolerance);
  if (!(p.rho_tolerance > 0 && p.rho_tolerance < 1)) io::Config::invalid("design.rho_tolerance", "must be in (0, 1)");
  p.gamma_optimal = cfg.get("design.gamma_optimal", p.gamma_optimal);
  p.gamma_tolerance = cfg.get("design.gamma_tolerance", p.gamma_tolerance);
  if (!(p.gamma_tolerance > 0 && p.gamma_tolerance < 0.5)) io::Config::invalid("design.gamma_tolerance", "must be in (0, 0.5)");
  p.reduced_orders = cfg.get_ints("design.reduction.orders", p.reduced_orders, 1);
  p.reduction_methods = cfg.get("design.reduction.methods", p.reduction_methods);
  for (const auto& m : p.reduction_methods)
    if (m != "closed_loop" && m != "sb16ad" && m != "hankel" && m != "balanced")
      io::Config::invalid("design.reduction.methods", "unknown method \"" + m + "\" (closed_loop, sb16ad, hankel, balanced)");
  p.smallest_order = cfg.get("design.reduction.smallest_order", p.smallest_order);
  p.refine_reduced = cfg.get("design.reduction.refine", p.refine_reduced);
  p.refine_rounds = cfg.get("design.reduction.refine_rounds", p.refine_rounds);
  p.refine_iterations = cfg.get("design.reduction.refine_iterations", p.refine_iterations);
  if (p.refine_rounds < 1 || p.refine_iterations < 1) io::Config::invalid("design.reduction.refine_rounds", "rounds and iterations must be >= 1");
  p.check_paper_weights = cfg.get("design.paper_weights_check", p.check_paper_weights);
  p.disturbance_pair = cfg.get_pi("design.analysis.disturbance_pair", p.disturbance_pair);
  p.analysis_lo = cfg.get("design.analysis.omega_lo", p.analysis_lo);
  p.analysis_hi = cfg.get("design.analysis.omega_hi", p.analysis_hi);
  if (!(p.analysis_hi > p.analysis_lo && p.analysis_lo > 0)) io::Config::invalid("design.analysis.omega_hi", "need 0 < omega_lo < omega_hi");
  p.analysis_points = cfg.get("design.analysis.points", p.analysis_points);
  p.analysis_downstream = cfg.get_pi("design.analysis.downstream", p.analysis_downstream);
  if (p.analysis_points < 2) io::Config::invalid("design.analysis.points", "must be >= 2");
  p.cover_re = cfg.get("design.robustness.cover_re", p.cover_re);
  for (double re : p.cover_re)
    if (!(re > 0)) io::Config::invalid("design.robustness.cover_re", "Reynolds numbers must be positive");
  p.disturbance_re = cfg.get("design.robustness.disturbance_re", p.disturbance_re);
  for (double re : p.disturbance_re)
    if (!(re > 0)) io::Config::invalid("design.robustness.disturbance_re", "Reynolds numbers must be positive");
  p.robustness_re = cfg.get("design.robustness.analyse_re", p.robustness_re);
  for (double re : p.robustness_re)
    if (!(re > 0)) io::Config::invalid("design.robustness.analyse_re", "Reynolds numbers must be positive");
  return p;
}

}  // namespace hinflow::design
