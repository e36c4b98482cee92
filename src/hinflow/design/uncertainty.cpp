// Stage 5 of the design: the coprime-factor model set (22), Theorem 1 (24) and the LMI for the
// uncertainty weight W1 (design.hpp, problem (a)). See stages.hpp.
#include <cmath>

#include "hinflow/design/design.hpp"
#include "hinflow/io/error.hpp"

namespace hinflow::design {
namespace {

using control::StateSpace;
using Eigen::MatrixXd;

std::vector<StateSpace> gains(const std::vector<double>& q) {
  std::vector<StateSpace> v;
  for (double x : q) v.push_back(StateSpace::gain(MatrixXd::Constant(1, 1, x)));
  return v;
}

// One UncertaintyData over all data sets: Theorem 1 is one constraint per (data set, frequency).
control::UncertaintyData evaluate(const std::vector<control::FrequencyResponse>& data, const control::CoprimeFactors& f,
                                  const std::vector<double>& q1, const StateSpace& w2, const std::vector<double>& q2,
                                  const StateSpace& w3, const std::vector<double>& q3) {
  control::UncertaintyData all;
  for (const auto& d : data) {
    auto u = control::evaluate_uncertainty_data(d, f, gains(q1), diagonal_weight(w2, q2), diagonal_weight(w3, q3));
    auto app = [](auto& a, const auto& b) { a.insert(a.end(), b.begin(), b.end()); };
    app(all.omega, u.omega);
    app(all.G, u.G);
    app(all.M, u.M);
    app(all.N, u.N);
    app(all.W1, u.W1);
    app(all.W2, u.W2);
    app(all.W3, u.W3);
  }
  return all;
}

}  // namespace

UncertaintyModel uncertainty_model(const std::vector<control::FrequencyResponse>& data, const StateSpace& model,
                                   const Weights& w, const std::vector<double>& q2, const std::vector<double>& q3,
                                   const DesignParameters& p) {
  UncertaintyModel r;
  const int k = model.outputs();
  r.lcf = control::normalized_lcf(model);
  r.q2 = q2;
  r.q3 = q3;
  // Primed W1' = lmi_prime I; enlarged uniformly if the data need more (the LMI then shrinks it).
  std::vector<double> q1p(static_cast<std::size_t>(k), p.lmi_prime);
  auto ud = evaluate(data, r.lcf, q1p, w.w2, q2, w.w3, q3);
  const auto v0 = control::validate_consistency(ud);
  double enlarge = 1.0;
  if (!std::isfinite(v0.worst_norm_ratio))
    throw NumericalError("design: the data cannot be covered by the model set (22): at omega = " +
                     std::to_string(v0.omega[v0.worst_index]) +
                     " W3*W3 + G*W2*W2 G is singular (raise design.control_penalty or the shear weight q2)");
  if (v0.worst_norm_ratio > 0.5) enlarge = 2 * v0.worst_norm_ratio;  // S1 = 1/4 is feasible inside the box
  for (double& q : q1p) q *= enlarge;
  if (enlarge != 1.0) ud = evaluate(data, r.lcf, q1p, w.w2, q2, w.w3, q3);

  control::ScalingOptions so;
  so.epsilon = p.lmi_epsilon;
  so.free = {true, false, false};  // W2, W3 fixed: the well-posed problem (a) of design.hpp
  r.scalings = control::minimize_scalings(ud, {1.0, 0.0, 0.0}, so);
  r.q1.resize(static_cast<std::size_t>(k));
  for (int i = 0; i < k; ++i) r.q1[static_cast<std::size_t>(i)] = q1p[static_cast<std::size_t>(i)] * r.scalings.Q1(i);
  r.validation = control::validate_consistency(evaluate(data, r.lcf, r.q1, w.w2, q2, w.w3, q3), {1e-7});
  // DSDP's answer is checked, never trusted: if it violates Theorem 1 somewhere (an inaccurate
  // solve of a badly scaled problem), W1 is enlarged uniformly until the data are consistent.
  double correction = 1.0;
  if (r.validation.worst_norm_ratio > 1 + kModelSetRatioTolerance) {
    if (!std::isfinite(r.validation.worst_norm_ratio))
      throw NumericalError("design: the model set (22) cannot cover the data with these W2, W3 (singular at omega = " +
                       std::to_string(r.validation.omega[r.validation.worst_index]) + ")");
    correction = r.validation.worst_norm_ratio * (1 + 1e-9);
    for (double& q : r.q1) q *= correction;
    r.validation = control::validate_consistency(evaluate(data, r.lcf, r.q1, w.w2, q2, w.w3, q3), {1e-7});
  }
  for (int i : r.scalings.binding_frequencies) r.binding_omega.push_back(ud.omega[static_cast<std::size_t>(i)]);
  r.w1_prime = q1p.front();
  r.primed_worst_ratio = v0.worst_norm_ratio;
  r.enlargement = enlarge;
  r.lmi_correction = correction;
  r.lmi_epsilon = p.lmi_epsilon;
  r.data_sets = data.size();
  r.frequencies = ud.omega.size();
  return r;
}

std::vector<StateSpace> diagonal_weight(const StateSpace& w, const std::vector<double>& q) {
  std::vector<StateSpace> v;
  for (double x : q) {
    StateSpace s = w;
    s.C *= x;
    s.D *= x;
    v.push_back(s);
  }
  return v;
}

double model_set_worst_ratio(const control::FrequencyResponse& data, const UncertaintyModel& u, const Weights& w) {
  return control::validate_consistency(evaluate({data}, u.lcf, u.q1, w.w2, u.q2, w.w3, u.q3), {1e-7}).worst_norm_ratio;
}

}  // namespace hinflow::design
