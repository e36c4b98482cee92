#include "hinflow/design/design.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "hinflow/control/coprime.hpp"
#include "hinflow/control/fit.hpp"
#include "hinflow/control/hinf.hpp"
#include "hinflow/control/interconnect.hpp"
#include "hinflow/control/lmi.hpp"
#include "hinflow/control/norms.hpp"
#include "hinflow/control/reduce.hpp"
#include "hinflow/control/validation.hpp"
#include "hinflow/io/error.hpp"

namespace hinflow::design {
namespace {

using control::StateSpace;
using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using cd = std::complex<double>;

std::vector<double> vec_or(io::Config& cfg, const char* key, const std::vector<double>& def, std::size_t n) {
  auto v = cfg.get(key, def);
  if (v.size() != n) io::Config::invalid(key, "expected " + std::to_string(n) + " entries, got " + std::to_string(v.size()));
  for (double x : v)
    if (!(x > 0)) io::Config::invalid(key, "entries must be positive");
  return v;
}

// Response of the single pair at offsets xi (relative to the pair's x0) for all omega.
struct PairResponse {
  channel::FrequencyResponseData data;
  double step = 0;
  cd at(int k, double xi) const {
    const double p = (xi - data.x.front()) / step;
    const long i = std::lround(p);
    if (i < 0 || i >= static_cast<long>(data.x.size()) || std::abs(p - static_cast<double>(i)) > 1e-6)
      throw InputError("design: offset " + std::to_string(xi / M_PI) +
                       " pi is not on the output grid (positions must be multiples of 5 channel.delta)");
    return data.G(k, i);
  }
};

PairResponse pair_response(const channel::ModelParameters& base, double xi_lo, double xi_hi,
                           const std::vector<double>& omega, bool progress) {
  channel::ModelParameters p = base;
  const double step = p.delta * p.sample_every;
  const double lo = std::floor(xi_lo / step - 1e-9) - 1, hi = std::ceil(xi_hi / step + 1e-9) + 1;
  p.data_begin = p.x0 + lo * step;
  p.data_end = p.x0 + hi * step;
  channel::ChannelModel model(p);
  channel::FreqRespOptions o;
  o.progress = progress;
  PairResponse r;
  r.data = channel::frequency_response(model, omega, o);
  r.step = step;
  return r;
}

StateSpace gain(const MatrixXd& d) { return StateSpace::gain(d); }

io::Json vec_json(const Eigen::VectorXd& v) {
  io::Json a = io::Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

// The disturbance model F(s) of eq. (26): a cascade of five copies of F_2pi with taps after
// the 2nd..5th stage (sensors 1..k are 2, 3, ... steps of 2 pi downstream of the upstream sensor).
StateSpace cascade(const StateSpace& f, int first_tap, int taps) {
  const int n = f.states(), stages = first_tap + taps - 1;
  MatrixXd A = MatrixXd::Zero(n * stages, n * stages), B = MatrixXd::Zero(n * stages, 1);
  MatrixXd C = MatrixXd::Zero(taps, n * stages), D = MatrixXd::Zero(taps, 1);
  MatrixXd Cs = MatrixXd::Zero(1, n * stages);  // s_{i-1} = Cs x + Ds z, s_0 = z
  double Ds = 1.0;
  const double d = f.D(0, 0);
  for (int i = 0; i < stages; ++i) {
    A.block(i * n, i * n, n, n) += f.A;
    A.middleRows(i * n, n) += f.B * Cs;
    B.middleRows(i * n, n) += f.B * Ds;
    MatrixXd Cn = d * Cs;
    Cn.block(0, i * n, 1, n) += f.C;
    Cs = Cn;
    Ds *= d;
    if (i + 1 >= first_tap) {
      C.row(i + 1 - first_tap) = Cs;
      D(i + 1 - first_tap, 0) = Ds;
    }
  }
  return {A, B, C, D};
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
  p.first_sensor = cfg.get_pi("design.first_sensor", p.first_sensor);
  p.upstream_sensor = cfg.get_pi("design.upstream_sensor", p.upstream_sensor);
  if (!(p.upstream_sensor > 0)) io::Config::invalid("design.upstream_sensor", "must be positive (distance upstream of sensor 1)");
  p.row_orders = cfg.get_ints("design.row_orders", p.row_orders, 1);
  if (static_cast<int>(p.row_orders.size()) != p.sensors)
    io::Config::invalid("design.row_orders", "needs one order per sensor (" + std::to_string(p.sensors) + ")");
  p.error_band_lo = cfg.get("design.error_band_lo", p.error_band_lo);
  p.error_band_hi = cfg.get("design.error_band_hi", p.error_band_hi);
  p.disturbance_x = cfg.get_pi("design.disturbance.x", p.disturbance_x);
  p.disturbance_order = cfg.get("design.disturbance.order", p.disturbance_order);
  p.disturbance_lo = cfg.get("design.disturbance.omega_lo", p.disturbance_lo);
  p.disturbance_hi = cfg.get("design.disturbance.omega_hi", p.disturbance_hi);
  if (!(p.disturbance_hi > p.disturbance_lo && p.disturbance_lo > 0))
    io::Config::invalid("design.disturbance.omega_hi", "need 0 < omega_lo < omega_hi");
  p.q1 = vec_or(cfg, "design.weights.q1", p.q1, static_cast<std::size_t>(p.sensors));
  p.q2 = vec_or(cfg, "design.weights.q2", p.q2, static_cast<std::size_t>(p.sensors));
  p.q3 = vec_or(cfg, "design.weights.q3", p.q3, static_cast<std::size_t>(p.pairs));
  p.shear_scale = cfg.get("design.weights.shear_scale", p.shear_scale);
  if (!(p.shear_scale > 0)) io::Config::invalid("design.weights.shear_scale", "must be positive");
  p.performance_scale = cfg.get("design.weights.performance_scale", p.performance_scale);
  if (!(p.performance_scale > 0)) io::Config::invalid("design.weights.performance_scale", "must be positive");
  p.w2_gain = cfg.get("design.weights.w2_gain", p.w2_gain);
  if (!(p.w2_gain > 0)) io::Config::invalid("design.weights.w2_gain", "must be positive");
  p.w5 = cfg.get("design.weights.w5", p.w5);
  p.w6 = cfg.get("design.weights.w6", p.w6);
  if (!(p.w5 > 0)) io::Config::invalid("design.weights.w5", "must be positive (D21 full row rank)");
  if (!(p.w6 > 0)) io::Config::invalid("design.weights.w6", "must be positive (D21 full row rank)");
  p.prime_factors = vec_or(cfg, "design.weights.prime_factors", p.prime_factors, 3);
  p.lmi_scalings = cfg.get("design.lmi_scalings", p.lmi_scalings);
  p.lmi_alpha = vec_or(cfg, "design.lmi_alpha", p.lmi_alpha, 3);
  p.lmi_epsilon = cfg.get("design.lmi_epsilon", p.lmi_epsilon);
  if (!(p.lmi_epsilon > 0 && p.lmi_epsilon < 1)) io::Config::invalid("design.lmi_epsilon", "must be in (0, 1)");
  p.gamma_tolerance = cfg.get("design.gamma_tolerance", p.gamma_tolerance);
  if (!(p.gamma_tolerance > 0 && p.gamma_tolerance < 0.5)) io::Config::invalid("design.gamma_tolerance", "must be in (0, 0.5)");
  p.reduced_orders = cfg.get_ints("design.reduced_orders", p.reduced_orders, 1);
  p.disturbance_pair = cfg.get_pi("design.analysis.disturbance_pair", p.disturbance_pair);
  p.analysis_lo = cfg.get("design.analysis.omega_lo", p.analysis_lo);
  p.analysis_hi = cfg.get("design.analysis.omega_hi", p.analysis_hi);
  p.analysis_points = cfg.get("design.analysis.points", p.analysis_points);
  p.analysis_downstream = cfg.get_pi("design.analysis.downstream", p.analysis_downstream);
  if (p.analysis_points < 2) io::Config::invalid("design.analysis.points", "must be >= 2");
  return p;
}

StateSpace generalized_plant(const PlantBlocks& b) {
  const int k = b.G.outputs(), m = b.G.inputs();
  // Signals e = [w1 (k); w2; w3; w4 (k); u (m)].
  const int ne = k + 1 + 1 + k + m;
  // Stage 1: [G  M^{-1}W1] on [u; w1] -> yg;  W4 then [F; 1] on w2 -> [f (k); d];  pass w3, w4, u.
  // G and M^{-1} W1 share A and C (M^{-1} = (I - C (sI - A)^{-1} L) R^{1/2}): [G  M^{-1}W1] on one state.
  if ((b.Minv_W1.A - b.G.A).norm() > 1e-12 * (1 + b.G.A.norm()) || (b.Minv_W1.C - b.G.C).norm() > 1e-12 * (1 + b.G.C.norm()))
    throw std::invalid_argument("generalized_plant: M^{-1}W1 must share A and C with G");
  MatrixXd Bx(b.G.states(), m + k), Dx(k, m + k);
  Bx << b.G.B, b.Minv_W1.B;
  Dx << b.G.D, b.Minv_W1.D;
  const StateSpace gext(b.G.A, Bx, b.G.C, Dx);
  StateSpace faug(b.F.A, b.F.B, MatrixXd(k + 1, b.F.states()), MatrixXd(k + 1, 1));
  faug.C << b.F.C, MatrixXd::Zero(1, b.F.states());
  faug.D << b.F.D, MatrixXd::Ones(1, 1);
  StateSpace dchain = control::series(b.W4, faug);  // w2 -> [f; d]
  const int npass = 1 + k + m;                      // w3, w4, u
  StateSpace stage1 = control::append({gext, dchain, gain(MatrixXd::Identity(npass, npass))});
  // input selection: stage1 inputs [u; w1; w2; w3; w4; u] from e
  MatrixXd Pin = MatrixXd::Zero(m + k + 1 + npass, ne);
  const int iw1 = 0, iw2 = k, iw3 = k + 1, iw4 = k + 2, iu = 2 * k + 2;
  Pin.block(0, iu, m, m).setIdentity();
  Pin.block(m, iw1, k, k).setIdentity();
  Pin(m + k, iw2) = 1;
  Pin(m + k + 1, iw3) = 1;
  Pin.block(m + k + 2, iw4, k, k).setIdentity();
  Pin.block(m + k + 2 + k, iu, m, m).setIdentity();
  StateSpace s1 = control::series(gain(Pin), stage1);
  // stage-1 outputs: [yg (k); f (k); d; w3; w4 (k); u (m)]
  // Stage 2 (static): [ys = yg + f (k); u (m); y1 = d + W5 w3; y2 = ys + W6 w4 (k)]
  const int n1 = k + k + 1 + 1 + k + m;
  MatrixXd T = MatrixXd::Zero(k + m + 1 + k, n1);
  T.block(0, 0, k, k).setIdentity();
  T.block(0, k, k, k).setIdentity();
  T.block(k, 3 * k + 2, m, m).setIdentity();
  T(k + m, 2 * k) = 1;
  T(k + m, 2 * k + 1) = b.w5;
  T.block(k + m + 1, 0, k, k).setIdentity();
  T.block(k + m + 1, k, k, k).setIdentity();
  T.block(k + m + 1, 2 * k + 2, k, k) = b.w6 * MatrixXd::Identity(k, k);
  StateSpace s2 = control::series(s1, gain(T));
  // Stage 3: z1 = diag(q2) w2(s) ys, z2 = diag(q3) w3(s) u, measurements passed through.
  std::vector<StateSpace> w;
  for (int i = 0; i < k; ++i) {
    StateSpace wi = b.w2;
    wi.C *= b.q2[static_cast<std::size_t>(i)];
    wi.D *= b.q2[static_cast<std::size_t>(i)];
    w.push_back(wi);
  }
  for (int i = 0; i < m; ++i) {
    StateSpace wi = b.w3;
    wi.C *= b.q3[static_cast<std::size_t>(i)];
    wi.D *= b.q3[static_cast<std::size_t>(i)];
    w.push_back(wi);
  }
  w.push_back(gain(MatrixXd::Identity(1 + k, 1 + k)));
  return control::series(s2, control::append(w));
}

DesignResult run_design(const channel::ModelParameters& chan, const DesignParameters& p,
                        const std::vector<double>& omega, bool progress, const std::string&) {
  using clock = std::chrono::steady_clock;
  auto t_start = clock::now();
  auto say = [&](const char* what) {
    if (progress) std::fprintf(stderr, "design: %s\n", what);
  };
  const int k = p.sensors, m = p.pairs;
  DesignResult res;
  io::Json& J = res.report;

  // ---- 1. MIMO data (eq. (21)) ---------------------------------------------------------
  say("1/8 frequency responses of the channel");
  auto xs = [&](int i) { return p.first_sensor + i * p.sensor_spacing; };  // sensor i (0-based), rel. x0 of pair 1
  auto xp = [&](int j) { return j * p.pair_spacing; };                       // x0 of pair j rel. pair 1
  const double x5 = p.first_sensor - p.upstream_sensor;
  const double x_last = xs(k - 1);
  const double ana_lo = std::min(x5, 0.0) - 4 * M_PI, ana_hi = x_last + p.analysis_downstream + 10 * M_PI;
  double xi_lo = std::min({x5 - xp(m - 1), xs(0) - xp(m - 1), ana_lo - xp(m - 1), p.disturbance_x});
  double xi_hi = std::max({xs(k - 1), p.disturbance_x + 2 * M_PI, ana_hi - p.disturbance_pair});
  auto pr = pair_response(chan, xi_lo, xi_hi, omega, progress);
  control::FrequencyResponse data;
  data.omega = omega;
  for (std::size_t q = 0; q < omega.size(); ++q) {
    MatrixXcd g(k, m);
    for (int i = 0; i < k; ++i)
      for (int j = 0; j < m; ++j) g(i, j) = pr.at(static_cast<int>(q), xs(i) - xp(j)) / p.shear_scale;  // eq. (21)
    data.data.push_back(g);
  }

  // ---- 2. fitting --------------------------------------------------------------------------
  say("2/8 rational fits of the rows");
  const auto weight = control::magnitude_weight(fit_weight(), omega);
  control::FitOptions fo;
  fo.row_initial_poles = p.warm_start_poles;
  auto fit = control::fit_mimo(data, p.row_orders, weight, fo);
  for (const auto& r : fit.rows) res.row_poles.push_back(r.poles);
  io::Json jfit;
  jfit["orders"] = p.row_orders;
  jfit["model_order"] = fit.model.states();
  jfit["weighted_relative_error"] = fit.relative_error;
  io::Json rows = io::Json::array();
  for (std::size_t i = 0; i < fit.rows.size(); ++i)
    rows.push_back({{"row", i + 1},
                    {"order", p.row_orders[i]},
                    {"relative_error_in_band", fit.rows[i].relative_error_in(p.error_band_lo, p.error_band_hi)},
                    {"weighted_relative_error", fit.rows[i].relative_error},
                    {"converged", fit.rows[i].converged},
                    {"max_pole_real_part", [&] {
                       double mx = -1e300;
                       for (auto& z : fit.rows[i].poles) mx = std::max(mx, z.real());
                       return mx;
                     }()}});
  jfit["rows"] = rows;
  jfit["error_band"] = {p.error_band_lo, p.error_band_hi};
  J["fit"] = jfit;
  if (!control::is_stable(fit.model)) throw std::runtime_error("design: the fitted model is not stable");

  // ---- 3. coprime factors, validation, LMI scalings ----------------------------------------
  say("3/8 coprime factors, model validation (Theorem 1) and LMI scalings");
  auto cf = control::normalized_lcf(fit.model);
  StateSpace w2 = weight_w2(p.w2_gain), w3 = weight_w3(), W4 = weight_W4();
  auto weights_of = [&](const std::vector<double>& q1, const std::vector<double>& q2, const std::vector<double>& q3) {
    std::vector<StateSpace> a, b2, b3;
    for (double q : q1) a.push_back(gain(MatrixXd::Constant(1, 1, q)));
    for (double q : q2) {
      StateSpace s = w2;
      s.C *= q, s.D *= q;
      b2.push_back(s);
    }
    for (double q : q3) {
      StateSpace s = w3;
      s.C *= q, s.D *= q;
      b3.push_back(s);
    }
    return control::evaluate_uncertainty_data(data, cf, a, b2, b3);
  };
  std::vector<double> q1 = p.q1, q2 = p.q2, q3 = p.q3;
  auto ud0 = weights_of(q1, q2, q3);
  auto val0 = control::validate_consistency(ud0);
  io::Json jval;
  jval["paper_weights_consistent"] = val0.all_consistent;
  jval["paper_weights_worst_norm_ratio"] = val0.worst_norm_ratio;
  jval["paper_weights_worst_omega"] = val0.worst_index >= 0 ? omega[static_cast<std::size_t>(val0.worst_index)] : 0.0;
  // The primed weights W' of the LMI step: the printed weights times prime_factors (see
  // DesignParameters::prime_factors), then W1' = max(1, r) W1' — the smallest uniform
  // enlargement of W1' that makes the model set (22) consistent with our data (Theorem 1),
  // the premise of the LMI step.
  for (double& q : q1) q *= p.prime_factors[0];
  for (double& q : q2) q *= p.prime_factors[1];
  for (double& q : q3) q *= p.prime_factors[2];
  auto udp = weights_of(q1, q2, q3);
  auto valp = control::validate_consistency(udp);
  double w1_scale = valp.all_consistent ? 1.0 : valp.worst_norm_ratio * 1.001;
  for (double& q : q1) q *= w1_scale;
  auto ud1 = weights_of(q1, q2, q3);
  auto val1 = control::validate_consistency(ud1);
  jval["prime_factors"] = p.prime_factors;
  jval["w1_enlargement"] = w1_scale;
  jval["primed_weights_consistent"] = val1.all_consistent;
  jval["primed_worst_norm_ratio"] = val1.worst_norm_ratio;
  if (!val1.all_consistent) throw std::runtime_error("design: the enlarged weights are still inconsistent with the data");
  if (p.lmi_scalings) {
    control::ScalingOptions so;
    so.epsilon = p.lmi_epsilon;
    auto sc = control::minimize_scalings(ud1, {p.lmi_alpha[0], p.lmi_alpha[1], p.lmi_alpha[2]}, so);
    io::Json js;
    js["S1"] = vec_json(sc.S1);
    js["S2"] = vec_json(sc.S2);
    js["S3"] = vec_json(sc.S3);
    js["cost"] = sc.cost;
    js["converged"] = sc.converged;
    js["solver_status"] = sc.solver_status;
    io::Json bind = io::Json::array();
    for (int i : sc.binding_frequencies) bind.push_back(omega[static_cast<std::size_t>(i)]);
    js["binding_frequencies"] = bind;
    J["scalings"] = js;
    // DSDP's own verdict is recorded; what counts is that the scaled model set is still
    // consistent with every data point (checked below, Theorem 1).
    for (int i = 0; i < k; ++i) q1[static_cast<std::size_t>(i)] *= sc.Q1(i), q2[static_cast<std::size_t>(i)] *= sc.Q2(i);
    for (int i = 0; i < m; ++i) q3[static_cast<std::size_t>(i)] *= sc.Q3(i);
  }
  auto udf = weights_of(q1, q2, q3);
  auto valf = control::validate_consistency(udf, {1e-7});
  jval["final_consistent"] = valf.all_consistent;
  jval["final_worst_norm_ratio"] = valf.worst_norm_ratio;
  if (valf.worst_norm_ratio > 1 + 1e-6)
    throw std::runtime_error("design: the scaled model set is inconsistent with the data (worst ratio " +
                             std::to_string(valf.worst_norm_ratio) + ")");
  jval["frequencies"] = omega.size();
  J["validation"] = jval;
  J["weights"] = {{"w2_gain", p.w2_gain}, {"shear_scale", p.shear_scale}, {"performance_scale", p.performance_scale}, {"q1", q1}, {"q2", q2}, {"q3", q3}, {"w5", p.w5}, {"w6", p.w6},
                  {"w2_order", w2.states()}, {"w3_order", w3.states()}, {"W4_order", W4.states()}};

  // ---- 4. disturbance model ---------------------------------------------------------------
  say("4/8 disturbance model");
  std::vector<cd> f2pi;
  for (std::size_t q = 0; q < omega.size(); ++q)
    f2pi.push_back(pr.at(static_cast<int>(q), p.disturbance_x + 2 * M_PI) / pr.at(static_cast<int>(q), p.disturbance_x));  // eq. (25)
  auto ffit = control::fit_siso(omega, f2pi, std::vector<double>(omega.size(), 1.0), p.disturbance_order,
                                p.disturbance_lo, p.disturbance_hi);
  StateSpace F = cascade(ffit.model, 2, k);  // eq. (26)
  double fpeak = 0, fpeak_w = 0;
  for (std::size_t q = 0; q < omega.size(); ++q)
    if (std::abs(f2pi[q]) > fpeak && omega[q] >= p.disturbance_lo && omega[q] <= p.disturbance_hi) fpeak = std::abs(f2pi[q]), fpeak_w = omega[q];
  J["disturbance"] = {{"x", p.disturbance_x},
                      {"order_F2pi", ffit.model.states()},
                      {"order_F", F.states()},
                      {"fit_relative_error", ffit.relative_error_in(p.disturbance_lo, p.disturbance_hi)},
                      {"peak_gain", fpeak},
                      {"peak_omega", fpeak_w}};

  // ---- 5. generalised plant -----------------------------------------------------------------
  say("5/8 generalised plant (Fig. 7)");
  PlantBlocks blocks;
  blocks.G = fit.model;
  {
    // M^{-1} W1 = (I - C (sI - A)^{-1} L) R^{1/2} W1, R = I + D D^T (normalised LCF, coprime.hpp).
    MatrixXd R = MatrixXd::Identity(k, k) + fit.model.D * fit.model.D.transpose();
    Eigen::SelfAdjointEigenSolver<MatrixXd> es(R);
    MatrixXd Rh = es.eigenvectors() * es.eigenvalues().cwiseSqrt().asDiagonal() * es.eigenvectors().transpose();
    MatrixXd W1 = Eigen::Map<const Eigen::VectorXd>(q1.data(), k).asDiagonal();
    blocks.Minv_W1 = StateSpace(fit.model.A, -cf.L * Rh * W1, fit.model.C, Rh * W1);
    // check against the factor M itself at one frequency
    auto Mj = cf.M.eval({0.0, 0.22});
    auto MiW = blocks.Minv_W1.eval({0.0, 0.22});
    if ((Mj * MiW - W1.cast<cd>()).norm() > 1e-6 * (1 + W1.norm()))
      throw std::runtime_error("design: M^{-1}W1 realisation does not invert the coprime factor M");
  }
  blocks.F = F;
  blocks.W4 = W4;
  blocks.W4.C *= p.performance_scale;
  blocks.W4.D *= p.performance_scale;
  blocks.w2 = w2;
  blocks.w3 = w3;
  blocks.q1 = q1, blocks.q2 = q2, blocks.q3 = q3;
  blocks.w5 = p.w5 * p.performance_scale, blocks.w6 = p.w6 * p.performance_scale;
  res.plant = generalized_plant(blocks);
  res.nmeas = 1 + k;
  res.ncon = m;
  J["plant"] = {{"order", res.plant.states()},
                {"order_model", fit.model.states()},
                {"order_disturbance", F.states()},
                {"order_weights", res.plant.states() - fit.model.states() - F.states()},
                {"inputs", res.plant.inputs()},
                {"outputs", res.plant.outputs()},
                {"nmeas", res.nmeas},
                {"ncon", res.ncon}};

  // ---- 6. synthesis ---------------------------------------------------------------------------
  say("6/8 H-infinity synthesis (gamma-optimal, verified)");
  control::HinfOptions ho;
  ho.gamma_tolerance = p.gamma_tolerance;
  auto t_syn = clock::now();
  auto hr = control::hinf_synthesis(res.plant, res.nmeas, res.ncon, ho);
  double syn_s = std::chrono::duration<double>(clock::now() - t_syn).count();
  // The synthesis sees shear in units of shear_scale; the controller written out takes physical shear.
  auto physical = [&](StateSpace kk) {
    kk.B /= p.shear_scale;
    kk.D /= p.shear_scale;
    return kk;
  };
  res.controller = physical(hr.controller);
  J["synthesis"] = {{"gamma", hr.gamma},
                    {"gamma_lower", hr.gamma_lower},
                    {"closed_loop_norm", hr.closed_loop_norm},
                    {"closed_loop_stable", hr.closed_loop_stable},
                    {"closed_loop_abscissa", hr.closed_loop_abscissa},
                    {"controller_order", hr.controller.states()},
                    {"robust_stability_guaranteed", hr.gamma < 1.0 && hr.closed_loop_stable},
                    {"iterations", hr.iterations},
                    {"seconds", syn_s}};

  // ---- 7. reduction ---------------------------------------------------------------------------
  say("7/8 controller reduction (Hankel norm; balanced truncation for comparison)");
  io::Json jred = io::Json::array();
  for (int r : p.reduced_orders) {
    if (r >= hr.controller.states()) continue;
    io::Json e;
    e["order"] = r;
    for (const char* method : {"hankel", "balanced"}) {
      try {
        auto rr = std::string(method) == "hankel" ? control::hankel_reduction(hr.controller, r)
                                                   : control::balanced_truncation(hr.controller, r);
        auto cl = control::lft(res.plant, rr.model, res.nmeas, res.ncon);
        bool stable = control::is_stable(cl);
        double gam = stable ? control::hinf_norm(cl).norm : std::numeric_limits<double>::infinity();
        e[method] = {{"closed_loop_gamma", stable ? io::Json(gam) : io::Json("unstable")},
                     {"closed_loop_stable", stable},
                     {"unstable_controller_states", rr.unstable_order},
                     {"error_bound", rr.error_bound}};
        if (std::string(method) == "hankel") res.reduced.push_back(physical(rr.model));
      } catch (const std::exception& ex) {
        e[method] = {{"error", ex.what()}};
        if (std::string(method) == "hankel") res.reduced.push_back(StateSpace());
      }
    }
    jred.push_back(e);
  }
  J["reduction"] = jred;

  // ---- 8. closed-loop frequency analysis --------------------------------------------------------
  say("8/8 closed-loop frequency analysis (Figs. 9-11)");
  std::vector<double> wa;
  for (int i = 0; i < p.analysis_points; ++i)
    wa.push_back(p.analysis_lo + (p.analysis_hi - p.analysis_lo) * i / (p.analysis_points - 1));
  if (std::find_if(wa.begin(), wa.end(), [](double v) { return std::abs(v - 0.22) < 1e-12; }) == wa.end()) wa.push_back(0.22);
  std::sort(wa.begin(), wa.end());
  auto pa = pair_response(chan, xi_lo, xi_hi, wa, progress);
  std::vector<double> xgrid;
  for (double x = std::ceil(ana_lo / pa.step) * pa.step; x <= ana_hi + 1e-9; x += pa.step) xgrid.push_back(x);
  const int nx = static_cast<int>(xgrid.size()), nw = static_cast<int>(wa.size());
  MatrixXcd Zu(nw, nx), Zc(nw, nx), U(nw, m);
  std::vector<double> ysens = {x5};
  for (int i = 0; i < k; ++i) ysens.push_back(xs(i));
  // Shear along x for a controller K (physical units): u = (I - K G_y)^{-1} K d_y at each omega,
  // with the "true" (data) responses G_y from the pairs to the sensors [upstream, 1..k].
  auto analyse = [&](const StateSpace& K, MatrixXcd& Zc_out, MatrixXcd& U_out, MatrixXcd* Zu_out) {
    Zc_out.resize(nw, nx);
    U_out.resize(nw, m);
    for (int q = 0; q < nw; ++q) {
      MatrixXcd Gy(k + 1, m);
      Eigen::VectorXcd dy(k + 1);
      for (int i = 0; i <= k; ++i) {
        dy(i) = pa.at(q, ysens[static_cast<std::size_t>(i)] - p.disturbance_pair);
        for (int j = 0; j < m; ++j) Gy(i, j) = pa.at(q, ysens[static_cast<std::size_t>(i)] - xp(j));
      }
      MatrixXcd Kj = K.eval({0.0, wa[static_cast<std::size_t>(q)]});
      Eigen::VectorXcd u = (MatrixXcd::Identity(m, m) - Kj * Gy).partialPivLu().solve(Kj * dy);
      U_out.row(q) = u.transpose();
      for (int i = 0; i < nx; ++i) {
        cd d = pa.at(q, xgrid[static_cast<std::size_t>(i)] - p.disturbance_pair), z = d;
        for (int j = 0; j < m; ++j) z += pa.at(q, xgrid[static_cast<std::size_t>(i)] - xp(j)) * u(j);
        if (Zu_out) (*Zu_out)(q, i) = d;
        Zc_out(q, i) = z;
      }
    }
  };
  analyse(res.controller, Zc, U, &Zu);
  // downstream reduction factor (Fig. 11)
  const double xd = x_last + p.analysis_downstream;
  int id = 0;
  for (int i = 0; i < nx; ++i)
    if (std::abs(xgrid[static_cast<std::size_t>(i)] - xd) < std::abs(xgrid[static_cast<std::size_t>(id)] - xd)) id = i;
  int i22 = 0;
  for (int q = 0; q < nw; ++q)
    if (std::abs(wa[static_cast<std::size_t>(q)] - 0.22) < std::abs(wa[static_cast<std::size_t>(i22)] - 0.22)) i22 = q;
  auto factors = [&](const MatrixXcd& Z) {
    double rmin = 1e300, rmax = 0;
    for (int q = 0; q < nw; ++q) {
      if (wa[static_cast<std::size_t>(q)] < 0.17 || wa[static_cast<std::size_t>(q)] > 0.27) continue;
      double r = std::abs(Zu(q, id)) / std::abs(Z(q, id));
      rmin = std::min(rmin, r), rmax = std::max(rmax, r);
    }
    return io::Json{{"reduction_factor_at_0.22", std::abs(Zu(i22, id)) / std::abs(Z(i22, id))},
                    {"reduction_factor_min_in_growth_band", rmin},
                    {"reduction_factor_max_in_growth_band", rmax}};
  };
  J["closed_loop_analysis"] = factors(Zc);
  J["closed_loop_analysis"]["disturbance_pair"] = p.disturbance_pair;
  J["closed_loop_analysis"]["downstream_x"] = xgrid[static_cast<std::size_t>(id)];
  // The same physical analysis with each reduced (Hankel) controller.
  io::Json jr = io::Json::array();
  for (const auto& kr : res.reduced) {
    if (kr.states() == 0) continue;
    MatrixXcd Zr, Ur;
    analyse(kr, Zr, Ur, nullptr);
    io::Json e = factors(Zr);
    e["order"] = kr.states();
    jr.push_back(e);
  }
  J["closed_loop_analysis"]["reduced_controllers"] = jr;
  res.analysis_omega = wa;
  res.analysis_x = xgrid;
  res.Zu = Zu;
  res.Zc = Zc;
  res.U = U;
  res.sensors = ysens;
  res.panel_centres.clear();
  for (int j = 0; j < m; ++j) res.panel_centres.push_back(xp(j));
  res.f2pi_omega = omega;
  res.f2pi_data = f2pi;
  res.f2pi_fit = ffit.model;
  res.fit = fit.model;
  res.mimo_data = data;
  J["seconds_total"] = std::chrono::duration<double>(clock::now() - t_start).count();
  return res;
}

}  // namespace hinflow::design
