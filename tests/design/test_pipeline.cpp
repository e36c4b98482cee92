// The design stages on the paper's configuration (Sections II-B .. III-B), run once and checked
// stage by stage against independent references:
//   - data: translation invariance of eq. (21) (G_{i+1,j+1} = G_{i,j} for equal spacings);
//   - growth band: the Orr-Sommerfeld neutral frequencies of the stability stage (a different
//     discretisation: Chebyshev collocation of eq. (32));
//   - fits: converged, errors in the band;
//   - model set: Theorem 1 recomputed, and minimality of W1 (shrinking it breaks Theorem 1);
//     the LMI answer does not depend on its floor epsilon;
//   - synthesis: the closed-loop norm recomputed by direct evaluation (sweep + golden search)
//     instead of AB13DD, and so are its robust-stability (z <- w1) and performance channels; the
//     bisection bracket of rho;
//   - exports: plant.mat and controller.mat read back and closed by lft give design.json's gamma;
//   - reduced controllers: every reported gamma recomputed;
//   - the time-domain check of the disturbance model F_2pi (Section II-C);
//   - the Reynolds-number options at their stages (Re = 12000, 80 frequencies): cover_re (the LMI over
//     two data sets, Theorem 1 by hand), disturbance_re (the second disturbance input against the block
//     algebra), reynolds_robustness (b(P, K) by a sweep, the chordal distance and Theorem 1 by hand, the
//     certificate rule) and its "inside the model set" decision at the validation's tolerance.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <vector>

#include <unistd.h>

#include "hinflow/cfd/simulate.hpp"
#include "hinflow/io/h5.hpp"
#include "hinflow/io/json.hpp"
#include "hinflow/control/interconnect.hpp"
#include "hinflow/control/norms.hpp"
#include "hinflow/control/validation.hpp"
#include "hinflow/design/cascade.hpp"
#include "hinflow/design/design.hpp"
#include "hinflow/io/matfile.hpp"
#include "hinflow/stability/orr_sommerfeld.hpp"

using namespace hinflow;
using control::StateSpace;
using cd = std::complex<double>;
namespace fs = std::filesystem;

namespace {

struct Paper {
  channel::ModelParameters chan;
  design::DesignParameters p;
  design::DesignResult r;
  io::Json report;  ///< design.json as written (design_report of r)
  fs::path dir;
};

const Paper& paper() {
  static const Paper* run = [] {
    auto* x = new Paper;
    // the printed-weights check runs beside the stages (a second thread): PrintedWeightsInEveryReading
    x->r = design::run_design(x->chan, x->p, channel::paper_frequencies(), false);
    x->dir = fs::temp_directory_path() / ("hinflow_design_test_" + std::to_string(::getpid()));
    static const fs::path dir = x->dir;  // removed when the test program ends
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(dir, ec);
    });
    design::write_design(x->dir.string(), x->r, "[design]\n");
    x->report = design::design_report(x->r);
    std::printf("%s\n", x->report.dump(1).c_str());
    return x;
  }();
  return *run;
}

// The peak gain of a stable model by direct evaluation (an independent check of AB13DD): a log
// sweep, then a golden-section search around every local maximum of the sweep (an H-infinity
// optimal loop has several peaks of nearly equal height: refining only the highest sample can
// settle on the wrong one, 1.5e-5 low on the paper design's 32-state reduction). The sweep spans
// 1e-5..1e4 and omega = infinity (the feedthrough) counts as well.
//
// f(log10 omega) locates the peaks (a fast evaluation); exact(log10 omega), when given, gives their
// heights: every located local maximum within 1e-6 of the highest is refined again by golden-section
// search with it, in +-1e-3 decades around the located one (a peak is stationary: the fast
// evaluation's small errors move where it is found, not its height).
double sweep_peak(const std::function<double(double)>& f, double at_infinity = 0,
                  const std::function<double(double)>& exact = nullptr) {
  constexpr int n = 450;
  std::vector<double> lw(n + 1), v(n + 1);
  for (int i = 0; i <= n; ++i) lw[i] = -5 + 9.0 * i / n, v[i] = f(lw[i]);
  double best = *std::max_element(v.begin(), v.end());
  const double g = (std::sqrt(5.0) - 1) / 2;
  auto golden = [&](const std::function<double(double)>& h, double a, double b, int iterations) {
    double c = b - g * (b - a), d = a + g * (b - a), fc = h(c), fd = h(d);
    for (int it = 0; it < iterations; ++it) {
      if (fc > fd) b = d, d = c, fd = fc, c = b - g * (b - a), fc = h(c);
      else a = c, c = d, fc = fd, d = a + g * (b - a), fd = h(d);
    }
    return fc > fd ? std::pair{c, fc} : std::pair{d, fd};
  };
  std::vector<std::pair<double, double>> peaks;  // (log10 omega, height) of every local maximum
  for (int i = 0; i <= n; ++i) {
    if ((i > 0 && v[i] < v[i - 1]) || (i < n && v[i] < v[i + 1])) continue;
    peaks.push_back(golden(f, lw[i] - 9.0 / n, lw[i] + 9.0 / n, 50));
    best = std::max(best, peaks.back().second);
  }
  if (!exact) return std::max(best, at_infinity);
  double top = 0;
  for (const auto& [x, h] : peaks)
    if (h >= best * (1 - 1e-6)) top = std::max(top, golden(exact, x - 1e-3, x + 1e-3, 30).second);
  return std::max(top, at_infinity);
}
// G(j w) = C (j w I - A)^{-1} B + D through the Hessenberg form A = Q H Q^T, reduced once: each
// frequency is one O(n^2) elimination of the Hessenberg matrix j w I - H (partial pivoting between
// neighbouring rows), not a dense O(n^3) solve (the closed loops here have 284 states).
class HessenbergEval {
 public:
  explicit HessenbergEval(const StateSpace& g) : D_(g.D.cast<cd>()) {
    Eigen::HessenbergDecomposition<Eigen::MatrixXd> hd(g.A);
    H_ = hd.matrixH();
    const Eigen::MatrixXd Q = hd.matrixQ();
    QtB_ = (Q.transpose() * g.B).cast<cd>();
    CQ_ = (g.C * Q).cast<cd>();
  }
  Eigen::MatrixXcd operator()(double w) const {
    const long n = H_.rows();
    Eigen::MatrixXcd M = -H_.cast<cd>(), X = QtB_;
    M.diagonal().array() += cd(0.0, w);
    for (long j = 0; j + 1 < n; ++j) {  // rows j, j+1 are zero left of column j
      if (std::abs(M(j + 1, j)) > std::abs(M(j, j))) M.row(j).swap(M.row(j + 1)), X.row(j).swap(X.row(j + 1));
      const cd l = M(j + 1, j) / M(j, j);
      M.row(j + 1).tail(n - j) -= l * M.row(j).tail(n - j);
      X.row(j + 1) -= l * X.row(j);
    }
    M.triangularView<Eigen::Upper>().solveInPlace(X);
    return CQ_ * X + D_;
  }

 private:
  Eigen::MatrixXd H_;
  Eigen::MatrixXcd QtB_, CQ_, D_;
};

double peak_gain(const StateSpace& cl) {
  Eigen::JacobiSVD<Eigen::MatrixXd> dsv(cl.D);
  const HessenbergEval g(cl);
  auto sigma = [&](double w) { return Eigen::JacobiSVD<Eigen::MatrixXcd>(g(w)).singularValues()(0); };
  // the fast evaluation (to locate the peaks) against StateSpace::eval (a dense solve, for their
  // heights) at one frequency: they differ by the Hessenberg reduction's rounding on the badly
  // scaled loops of the design (1.5e-10 at omega = 0.2 on the paper's closed loop)
  EXPECT_NEAR(sigma(0.2) / control::sigma_max(cl, 0.2), 1.0, 1e-7);
  return sweep_peak([&](double lw) { return sigma(std::pow(10.0, lw)); },
                    dsv.singularValues().size() ? dsv.singularValues()(0) : 0.0,
                    [&](double lw) { return control::sigma_max(cl, std::pow(10.0, lw)); });
}

// The closed-loop peak gain by direct evaluation.
double closed_loop_norm(const StateSpace& P, const StateSpace& K, int nmeas, int ncon) {
  const auto cl = control::lft(P, K, nmeas, ncon);
  EXPECT_TRUE(control::is_stable(cl));
  return peak_gain(cl);
}

// ---- the Reynolds-number options -------------------------------------------

using Eigen::MatrixXcd;

MatrixXcd inv_sqrt(const MatrixXcd& h) {  // h Hermitian positive definite
  Eigen::SelfAdjointEigenSolver<MatrixXcd> es(h);
  return es.eigenvectors() * es.eigenvalues().cwiseSqrt().cwiseInverse().asDiagonal() * es.eigenvectors().adjoint();
}

// Theorem 1 by hand (validation.hpp, the norm form of eq. (24)): the worst
// ||W1^{-1} (M G - N) (W3^* W3 + G^* W2^* W2 G)^{-1/2}|| over the data, W1 = diag(q1),
// W2 = diag(q2) w2(s), W3 = diag(q3) w3(s), M, N the model's normalised left-coprime factors.
double theorem1_ratio(const control::FrequencyResponse& data, const design::UncertaintyModel& u, const design::Weights& w) {
  double worst = 0;
  for (std::size_t q = 0; q < data.omega.size(); ++q) {
    const cd s(0.0, data.omega[q]);
    const MatrixXcd& G = data.data[q];
    const long k = G.rows(), m = G.cols();
    const MatrixXcd M = u.lcf.M.eval(s), N = u.lcf.N.eval(s);
    Eigen::VectorXcd w1(k), w2(k), w3(m);
    for (long i = 0; i < k; ++i) w1(i) = u.q1[std::size_t(i)], w2(i) = u.q2[std::size_t(i)] * w.w2.eval(s)(0, 0);
    for (long j = 0; j < m; ++j) w3(j) = u.q3[std::size_t(j)] * w.w3.eval(s)(0, 0);
    const MatrixXcd W2G = w2.asDiagonal() * G;
    const MatrixXcd Pm = MatrixXcd(w3.cwiseAbs2().asDiagonal()) + W2G.adjoint() * W2G;
    const MatrixXcd R = w1.cwiseInverse().asDiagonal() * (M * G - N) * inv_sqrt(Pm);
    worst = std::max(worst, Eigen::JacobiSVD<MatrixXcd>(R).singularValues()(0));
  }
  return worst;
}

// The paper design's model set (22), rebuilt from design.json's weights and the fitted model.
design::UncertaintyModel paper_uncertainty() {
  const auto& P = paper();
  design::UncertaintyModel u;
  u.lcf = control::normalized_lcf(P.r.fits.fit.model);
  u.q1 = P.report["weights"]["q1"].get<std::vector<double>>();
  u.q2 = P.report["weights"]["q2"].get<std::vector<double>>();
  u.q3 = P.report["weights"]["q3"].get<std::vector<double>>();
  return u;
}

// The design plant and controller (design units: shear / shear_scale), from the physical pair.
StateSpace design_plant() {
  const auto& P = paper();
  StateSpace g = P.r.plant;
  g.C.bottomRows(P.r.nmeas) /= P.r.shear_scale;
  g.D.bottomRows(P.r.nmeas) /= P.r.shear_scale;
  return g;
}

// Every 4th of the paper's frequencies (80): the robustness tests' grid.
std::vector<double> robustness_grid() {
  const auto all = channel::paper_frequencies();
  std::vector<double> w;
  for (std::size_t i = 0; i < all.size(); i += 4) w.push_back(all[i]);
  return w;
}
control::FrequencyResponse every_4th(const control::FrequencyResponse& d) {
  control::FrequencyResponse r;
  for (std::size_t i = 0; i < d.omega.size(); i += 4) r.omega.push_back(d.omega[i]), r.data.push_back(d.data[i]);
  return r;
}

// The channel's data at Re = 12000 and 1e4 on the robustness grid, each computed once.
const design::ChannelData& data_at(double re) {
  static std::map<double, design::ChannelData> cache;
  if (auto it = cache.find(re); it != cache.end()) return it->second;
  channel::ModelParameters c = paper().chan;
  c.re = re;
  return cache.emplace(re, design::channel_data(c, paper().p, robustness_grid(), false)).first->second;
}
const design::ChannelData& data_12000() { return data_at(12000); }
control::FrequencyResponse scaled(const control::FrequencyResponse& d, double s) {
  control::FrequencyResponse r = d;
  for (auto& m : r.data) m /= s;
  return r;
}

/// A nonlinear run of examples/EXAMPLE at the main job's shortened resolution (768 x 49, two threads,
/// wall profile at t_end only, no fields, no checkpoint) with the sensors and further keys given, in
/// P.dir / NAME; returns that folder.
std::string shortened_run(const Paper& P, const std::string& example, const std::string& name, double t_end,
                          const std::string& sensors, const std::vector<std::string>& extra) {
  io::Config cfg = io::Config::from_file(HINFLOW_SOURCE_DIR "/examples/" + example);
  for (const std::string& s : {std::string("cfd.grid.nx=768"), std::string("cfd.grid.ny=49"), "cfd.t_end=" + std::to_string(t_end),
                               std::string("cfd.threads=2"), "cfd.output.wall_times=[" + std::to_string(t_end) + "]",
                               std::string("cfd.output.field_times=[]"), std::string("cfd.output.checkpoint_every=0.0"),
                               "cfd.sensors.x=" + sensors})
    cfg.set(s);
  for (const auto& s : extra) cfg.set(s);
  cfd::RunOptions opt;
  opt.out_dir = (P.dir / name).string();
  opt.progress = false;
  const auto res = cfd::run_simulation(cfd::read_simulation_config(cfg), opt, cfg.resolved_toml());
  EXPECT_FALSE(res.diverged) << name << ": " << res.message;
  return opt.out_dir;
}

}  // namespace

TEST(DesignPipeline, DataAreTranslationInvariant) {
  const auto& P = paper();
  const auto& G = P.r.mimo_data;
  double worst = 0;
  for (const auto& g : G.data)
    for (int i = 0; i + 1 < g.rows(); ++i)
      for (int j = 0; j + 1 < g.cols(); ++j) worst = std::max(worst, std::abs(g(i + 1, j + 1) - g(i, j)) / std::abs(g(i, j)));
  EXPECT_LT(worst, 1e-12);  // the same offsets x_i - x_j: identical samples
}

TEST(DesignPipeline, GrowthBandAgreesWithOrrSommerfeld) {
  const auto& J = paper().report["disturbance"];
  const auto band = J["growth_band"];
  const auto neutral = stability::OrrSommerfeld(1e4).neutral_frequencies(0.05, 0.6);
  ASSERT_EQ(neutral.size(), 2u);
  std::printf("growth band [%.6f, %.6f], Orr-Sommerfeld neutral [%.6f, %.6f]: differences %.2e, %.2e\n",
              band[0].get<double>(), band[1].get<double>(), neutral[0], neutral[1], band[0].get<double>() - neutral[0],
              band[1].get<double>() - neutral[1]);
  // finite differences in x (delta = pi/50) against the OS operator: the band edges move by ~1e-4
  EXPECT_NEAR(band[0].get<double>(), neutral[0], 2e-4);
  EXPECT_NEAR(band[1].get<double>(), neutral[1], 1e-3);
  // the paper: maximum growth about 1.08 per 2 pi near omega = 0.22
  EXPECT_NEAR(J["peak_growth_per_2pi"].get<double>(), 1.08, 0.002);
  EXPECT_NEAR(J["peak_growth_omega"].get<double>(), 0.22, 0.005);
  EXPECT_EQ(J["order_F"].get<int>(), 20);
  EXPECT_LT(J["fit_relative_error"].get<double>(), 1e-2);  // reached: 1.6e-3
}

// The printed weights of Section III-A in the 12 readings of their units (design.json
// "paper_weights", computed on a second thread beside stages 4-9): the same report as a direct
// call on this thread from the same stages, and the README's findings: with w2's gain 2.8e4 as
// printed every reading passes Theorem 1 but none gives a usable gamma (> 1e5, or no controller),
// with 2.8e-4 none passes, and no reading at all gives a gamma below 1e4.
TEST(DesignPipeline, PrintedWeightsInEveryReading) {
  const auto& P = paper();
  const io::Json& J = P.report["paper_weights"];
  ASSERT_EQ(J["readings"].size(), 12u) << J.dump();
  const double s = P.p.shear_scale_for(P.chan.re);
  const auto data = design::channel_data(P.chan, P.p, channel::paper_frequencies(), false);
  control::FrequencyResponse g = data.G;
  for (auto& m : g.data) m /= s;
  const auto fits = design::fit_rows(g, P.p);
  const auto dist = design::disturbance_model(data.pair, P.p, channel::paper_frequencies());
  const io::Json direct = design::paper_weights_json(design::paper_weights_check(data, fits, dist, P.p, P.chan.re, true));
  io::Json threaded = J;
  threaded.erase("seconds");
  EXPECT_EQ(threaded, direct) << "second thread:\n" << threaded.dump(1) << "\nthis thread:\n" << direct.dump(1);
  for (const auto& r : J["readings"]) {
    const double w2 = r["w2_gain"].get<double>();
    std::printf("printed weights, input %s, shear %s, w2 gain %g: Theorem 1 ratio %.4g, gamma %s\n",
                r["input"].get<std::string>().c_str(), r["shear"].get<std::string>().c_str(), w2,
                r["worst_norm_ratio"].get<double>(), r.contains("gamma") ? r["gamma"].dump().c_str() : "-");
    if (w2 > 1e3) {
      EXPECT_TRUE(r["passes_theorem_1"].get<bool>()) << r.dump();
      EXPECT_TRUE(!r.contains("gamma") || r["gamma"].get<double>() > 1e5) << r.dump();  // reached: 3.1e8 at best
    }
    if (w2 < 1e-3) {
      EXPECT_FALSE(r["passes_theorem_1"].get<bool>()) << r.dump();
    }
    if (r.contains("gamma")) {
      EXPECT_GT(r["gamma"].get<double>(), 1e4) << r.dump();  // no usable gamma; reached: 3.3e4 at best
    }
  }
}

TEST(DesignPipeline, FitsConvergeInTheBand) {
  const auto& J = paper().report["fit"];
  EXPECT_EQ(J["model_order"].get<int>(), 46);
  for (const auto& row : J["rows"]) {
    EXPECT_TRUE(row["converged"].get<bool>()) << row.dump();
    EXPECT_LT(row["max_pole_real_part"].get<double>(), 0.0);
    EXPECT_LT(row["relative_error_in_band"].get<double>(), 0.035);  // reached: 0.030, 0.013, 0.015, 0.0076
  }
}

TEST(DesignPipeline, ModelSetIsConsistentAndMinimal) {
  const auto& J = paper().report;
  EXPECT_TRUE(J["validation"]["final_consistent"].get<bool>());
  const double ratio = J["validation"]["final_worst_norm_ratio"].get<double>();
  // the LMI optimum is on the Theorem 1 boundary: some frequency needs all of W1
  EXPECT_GT(ratio, 1 - 1e-6);
  EXPECT_LT(ratio, 1 + 1e-6);
  EXPECT_TRUE(J["scalings"]["active_bounds"].empty()) << J["scalings"].dump();
}

TEST(DesignPipeline, LmiAnswerDoesNotDependOnItsFloor) {
  // Rule (a): W2, W3 fixed, min trace S1. The same data with eps = 1e-12 and 1e-8.
  const auto& P = paper();
  const auto omega = channel::paper_frequencies();
  const auto data = design::channel_data(P.chan, P.p, omega, false);
  control::FrequencyResponse g = data.G;
  for (auto& m : g.data) m /= P.r.shear_scale;
  const auto& w = P.r.weights;
  const std::vector<double> q2 = P.report["weights"]["q2"], q3 = P.report["weights"]["q3"];
  std::vector<double> s1[2];
  int n = 0;
  for (double eps : {1e-12, 1e-8}) {
    design::DesignParameters p = P.p;
    p.lmi_epsilon = eps;
    const auto u = design::uncertainty_model({g}, P.r.fits.fit.model, w, q2, q3, p);
    s1[n++] = u.q1;
    EXPECT_TRUE(u.scalings.active_bounds.empty());
  }
  for (std::size_t i = 0; i < s1[0].size(); ++i)
    EXPECT_NEAR(s1[0][i] / s1[1][i], 1.0, 1e-4) << i;  // DSDP gap 1e-10: W1 agrees to ~1e-6
}

TEST(DesignPipeline, GammaVerifiedIndependently) {
  const auto& P = paper();
  const auto& S = P.report["synthesis"];
  const double gamma = S["gamma"].get<double>();
  EXPECT_TRUE(P.r.guaranteed);
  EXPECT_LE(gamma, P.p.gamma_target * (1 + 1e-6));
  // the physical plant and controller, closed by lft, recomputed by the Hamiltonian bisection
  const double ref = closed_loop_norm(P.r.plant, P.r.controller, P.r.nmeas, P.r.ncon);
  std::printf("gamma %.8f, bisection on the physical pair %.8f\n", gamma, ref);
  EXPECT_NEAR(ref / gamma, 1.0, 1e-6);
  // The robust-stability channel z <- w1 and the performance channel z <- [w2 w3 w4] (
  // the earlier check, "below gamma", holds for any sub-block): the closed loop of the
  // physical pair cut by hand (inputs [w1 (k); w2 (1); w3 (1); w4 (k)], outputs [z1 (k); z2 (m)])
  // and normed by the sweep, against design.json.
  const int k = P.p.sensors;
  const StateSpace cl = control::lft(P.r.plant, P.r.controller, P.r.nmeas, P.r.ncon);
  ASSERT_EQ(cl.inputs(), 2 * k + 2);
  ASSERT_EQ(cl.outputs(), k + P.p.pairs);
  const StateSpace rs(cl.A, cl.B.leftCols(k), cl.C, cl.D.leftCols(k));
  const StateSpace perf(cl.A, cl.B.rightCols(k + 2), cl.C, cl.D.rightCols(k + 2));
  const double rs_ref = peak_gain(rs), perf_ref = peak_gain(perf);
  const double rs_rep = S["robust_stability_norm"].get<double>(), perf_rep = S["performance_norm"].get<double>();
  std::printf("robust-stability channel: sweep %.10f, design.json %.10f (rel. %.2e); performance channel: sweep %.10f, "
              "design.json %.10f (rel. %.2e); margin 1/||T_zw1|| %.6f, design.json %.6f\n", rs_ref, rs_rep,
              rs_ref / rs_rep - 1, perf_ref, perf_rep, perf_ref / perf_rep - 1, 1 / rs_ref,
              S["robust_stability_margin"].get<double>());
  EXPECT_NEAR(rs_ref / rs_rep, 1.0, 3e-12);      // measured 5.3e-14, 4.2e-14
  EXPECT_NEAR(perf_ref / perf_rep, 1.0, 3e-12);  // measured 4.7e-13
  EXPECT_NEAR(S["robust_stability_margin"].get<double>() * rs_ref, 1.0, 3e-12);
  // rho is the largest feasible to the tolerance: some probe above rho * (1 + tol) failed
  const double rho = S["rho"].get<double>();
  bool failed_above = false;
  for (const auto& pr : S["probes"])
    if (!pr["feasible"].get<bool>() && pr["rho"].get<double>() <= rho * (1 + 1.01 * P.p.rho_tolerance)) failed_above = true;
  EXPECT_TRUE(failed_above) << S["probes"].dump();
  // the paper configuration: at least 40x less downstream shear at omega = 0.22 (the target of the design)
  EXPECT_GE(P.report["closed_loop_analysis"]["reduction_factor_at_0.22"].get<double>(), 40.0);
}

TEST(DesignPipeline, ExportedFilesCloseTheLoopAtGamma) {
  const auto& P = paper();
  io::MatReader pm((P.dir / "plant.mat").string());
  const StateSpace plant(pm.matrix("A"), pm.matrix("B"), pm.matrix("C"), pm.matrix("D"));
  const int nmeas = static_cast<int>(pm.scalar("nmeas")), ncon = static_cast<int>(pm.scalar("ncon"));
  const StateSpace K = control::read_statespace_mat((P.dir / "controller.mat").string());
  const double gamma = P.report["synthesis"]["gamma"].get<double>();
  const double g = closed_loop_norm(plant, K, nmeas, ncon);
  std::printf("exported pair: %.8f vs design.json %.8f\n", g, gamma);
  EXPECT_NEAR(g / gamma, 1.0, 1e-6);
  for (const auto& red : P.r.reduced) {
    if (!red.error.empty() || !red.norms.stable) continue;
    const double gr = closed_loop_norm(P.r.plant, design::to_physical_controller(red.controller, P.r.shear_scale),
                                       nmeas, ncon);
    EXPECT_NEAR(gr / red.norms.total, 1.0, 1e-6) << design::method_label(red) << " " << red.order << ", AB13DD peak at omega = "
                                                 << control::hinf_norm(control::lft(P.r.plant, design::to_physical_controller(red.controller, P.r.shear_scale), nmeas, ncon)).peak_frequency;
  }
}

// On the paper configuration: the 32-state controller of the primary method
// (performance: the parametrisation's weights, gamma_p by the documented ladder rule) keeps
// gamma_32 <= 1.02 gamma_full and < 1; the smallest order with gamma < 1 is at most 32. Every
// level tried is reported, and the one kept is the best of them. (gamma_32 from the exported
// files: ExportedFilesCloseTheLoopAtGamma.) The 24-state target gamma_24 < 1 is NOT met (1.91
// measured; README).
TEST(DesignPipeline, ReducedControllersKeepTheGuarantee) {
  const auto& P = paper();
  const double gamma = P.report["synthesis"]["gamma"].get<double>();
  const design::ReducedController *r32 = nullptr, *smallest = nullptr;
  for (const auto& red : P.r.reduced) {
    std::printf("%-22s %3d states: gamma %.5f (%.4f gamma_full)%s\n", design::method_label(red).c_str(), red.order, red.norms.total,
                red.norms.total / gamma, red.gamma_p > 0 ? (", gamma_p " + std::to_string(red.gamma_p)).c_str() : "");
    if (red.method == control::ReductionMethod::Performance && !red.smallest && red.order == 32) r32 = &red;
    if (red.method == control::ReductionMethod::Performance && red.smallest) smallest = &red;
  }
  ASSERT_NE(r32, nullptr);
  ASSERT_TRUE(r32->error.empty()) << r32->error;
  EXPECT_LE(r32->norms.total, 1.02 * gamma);  // 1.0109 gamma_full measured
  EXPECT_LT(r32->norms.total, 1.0);
  EXPECT_EQ(r32->levels.size(), P.p.performance_levels.size());
  for (const auto& [gp, g] : r32->levels) EXPECT_LE(r32->norms.total, g * (1 + 1e-9)) << gp;
  ASSERT_NE(smallest, nullptr);
  EXPECT_LT(smallest->norms.total, 1.0);
  EXPECT_LE(smallest->order, 32);  // 32 measured (39 with the closed-loop method)
}

// The paper's configuration at a lower performance level (design.gamma_target = 0.6, the same
// rules otherwise): its 32-state closed-loop reduction (method closed_loop) keeps the guarantee
// (README, "The performance level and the neighbours";
// examples/study_gamma_target.toml), which at the default level (0.95) it does not (gamma_32 =
// 1.096; the performance method does), and the full-order design loses nothing downstream. gamma_32 recomputed by direct evaluation on the physical pair.
TEST(DesignPipeline, LowerPerformanceLevelKeepsTheGuaranteeWith32States) {
  channel::ModelParameters chan;
  design::DesignParameters p;
  p.gamma_target = 0.6;
  p.reduced_orders = {32};
  p.reduction_methods = {control::ReductionMethod::ClosedLoop};
  p.smallest_order = false;
  p.paper_weights_check = false;
  const auto r = design::run_design(chan, p, channel::paper_frequencies(), false);
  ASSERT_TRUE(r.guaranteed);
  const double gamma = r.gamma();
  const double reduction = r.analysis.reduction_022;
  ASSERT_EQ(r.reduced.size(), 1u);
  const auto& red = r.reduced[0];
  ASSERT_TRUE(red.error.empty()) << red.error;
  const double g32 = closed_loop_norm(r.plant, design::to_physical_controller(red.controller, r.shear_scale), r.nmeas, r.ncon);
  std::printf("gamma_target 0.6: rho %.5g, gamma %.6f, gamma_32 %.6f (direct %.6f), reduction at 0.22 %.2f\n",
              r.performance.rho, gamma, red.norms.total, g32, reduction);
  EXPECT_LE(gamma, 0.6 * (1 + 1e-6));
  EXPECT_NEAR(g32 / red.norms.total, 1.0, 1e-6);  // reached: < 1e-7 (as ExportedFilesCloseTheLoopAtGamma)
  EXPECT_LT(red.norms.total, 1.0);                // 0.682 measured
  EXPECT_GT(red.norms.total, gamma);              // reduction costs: gamma_32 / gamma = 1.14
  EXPECT_GE(reduction, 40.0);                     // 49.7 measured; the default level gives 46.4
}

TEST(DesignPipeline, DisturbanceModelPredictsTheShearInTime) {
  // F_2pi predicts the shear 2 pi downstream, in the time domain. Input: a sum of sinusoids in
  // [0.17, 0.27]; the exact downstream signal from the channel data.
  const auto& r = paper().r;
  const auto& f = r.disturbance.fit.model;
  std::vector<double> wk;
  std::vector<cd> Fk;
  for (std::size_t q = 0; q < r.disturbance.omega.size(); ++q)
    if (r.disturbance.omega[q] > 0.17 && r.disturbance.omega[q] < 0.27 && wk.size() < 6 && q % 4 == 0) {
      wk.push_back(r.disturbance.omega[q]);
      Fk.push_back(r.disturbance.f2pi[q]);
    }
  ASSERT_GE(wk.size(), 3u);
  const double dt = 0.05, T = 3000;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(f.states());
  auto input = [&](double t) {
    double v = 0;
    for (std::size_t i = 0; i < wk.size(); ++i) v += std::cos(wk[i] * t + i);
    return v;
  };
  double err2 = 0, ref2 = 0;
  for (double t = 0; t < T; t += dt) {  // RK4
    auto rhs = [&](const Eigen::VectorXd& xx, double tt) { return Eigen::VectorXd(f.A * xx + f.B.col(0) * input(tt)); };
    Eigen::VectorXd k1 = rhs(x, t), k2 = rhs(x + 0.5 * dt * k1, t + 0.5 * dt), k3 = rhs(x + 0.5 * dt * k2, t + 0.5 * dt),
                    k4 = rhs(x + dt * k3, t + dt);
    x += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    const double tn = t + dt;
    if (tn < T / 2) continue;
    const double pred = (f.C * x)(0) + f.D(0, 0) * input(tn);
    double exact = 0;
    for (std::size_t i = 0; i < wk.size(); ++i) exact += std::abs(Fk[i]) * std::cos(wk[i] * tn + i + std::arg(Fk[i]));
    err2 += (pred - exact) * (pred - exact);
    ref2 += exact * exact;
  }
  const double rel = std::sqrt(err2 / ref2);
  std::printf("time-domain prediction 2 pi downstream: relative rms error %.3e\n", rel);
  EXPECT_LT(rel, 0.01);  // reached: 1.3e-3 (the 4th-order fit's error on the band, 1.6e-3)
}

// The controllers this pipeline designs, in a coarse but real nonlinear loop.
// examples/cfd_controller.toml (single inlet mode alpha_r = 1, Re = 1e4, sensors [5, 1..4],
// four actuator pairs) at 384 x 33 to t = 300 (the paper: 1536 x 65 to t = 2000, in the main job):
// rms shear at the most downstream sensor over the last quarter, uncontrolled against the
// full-order controller and the smallest reduced one with gamma < 1 (primary method).
TEST(DesignPipeline, ControllersReduceTheShearInTheNonlinearLoop) {
  const auto& P = paper();
  auto sensor4_rms = [&](const std::string& type, const fs::path& file, const std::string& name) {
    io::Config cfg = io::Config::from_file(HINFLOW_SOURCE_DIR "/examples/cfd_controller.toml");
    cfg.set("cfd.grid.nx=384");
    cfg.set("cfd.grid.ny=33");
    cfg.set("cfd.t_end=300.0");
    cfg.set("cfd.threads=1");
    cfg.set("cfd.output.wall_times=[300.0]");
    cfg.set("cfd.output.field_times=[]");
    cfg.set("cfd.output.checkpoint_every=0.0");
    cfg.set("cfd.control.type=\"" + type + "\"");
    cfg.set("cfd.control.file=\"" + file.string() + "\"");
    const auto sim = cfd::read_simulation_config(cfg);
    cfd::RunOptions opt;
    opt.out_dir = (P.dir / name).string();
    opt.progress = false;
    const auto res = cfd::run_simulation(sim, opt, cfg.resolved_toml());
    EXPECT_FALSE(res.diverged) << name << ": " << res.message;
    return res.sensor_rms.back();
  };
  const double none = sensor4_rms("none", "", "loop_none");
  const double full = sensor4_rms("statespace", P.dir / "controller.mat", "loop_full");
  const design::ReducedController* smallest = nullptr;
  for (const auto& red : P.r.reduced)
    if (red.error.empty() && red.norms.stable && red.norms.total < 1 && red.primary &&
        (smallest == nullptr || red.order < smallest->order))
      smallest = &red;
  ASSERT_NE(smallest, nullptr) << "no reduced controller keeps gamma < 1";
  // the primary method's controller of that order, as design::write_design names it
  const std::string file = "controller_" + std::to_string(smallest->order) + ".mat";
  const double reduced = sensor4_rms("statespace", P.dir / file, "loop_reduced");
  std::printf("384 x 33, t = 300, sensor 4 rms: uncontrolled %.4e, full order (%d states) %.4e (%.1fx), "
              "reduced (%d states, gamma %.4f) %.4e (%.1fx)\n",
              none, P.r.controller.states(), full, none / full, smallest->order, smallest->norms.total, reduced,
              none / reduced);
  EXPECT_GT(none / full, 100.0);     // reached: 256x
  EXPECT_GT(none / reduced, 100.0);  // reached: 135x (32 states, performance; 277x with the closed-loop method's 39)
}

// One measure, computed by both codes: the reduction uncontrolled / controlled at the sensors and
// at two probes that are not fed back (10 pi and 20 pi past sensor 4), predicted by the design's
// closed-loop analysis (design.json "closed_loop_analysis.probes", linear, interpolated at the inlet
// mode's omega) and measured in the nonlinear loop (cfd::measured_reduction: the amplitude at that
// omega over the last quarter), at the main job's shortened setting (768 x 49, t = 600).
TEST(DesignPipeline, PredictedReductionIsMeasuredInTheNonlinearLoop) {
  const auto& P = paper();
  const std::string probes = "[66.4956, 79.0620, 85.3452, 91.6284, 97.9115, 129.3274, 160.7434]";
  auto run = [&](const std::string& example, const std::string& name, const std::string& reference) {
    std::vector<std::string> extra;
    if (!reference.empty())
      extra = {"cfd.control.file=\"" + (P.dir / "controller.mat").string() + "\"", "cfd.output.reference=\"" + reference + "\""};
    return shortened_run(P, example, name, 600.0, probes, extra);
  };
  const std::string open = run("cfd_single_mode.toml", "probes_open", "");
  const std::string closed = run("cfd_controller.toml", "probes_closed", open);
  const io::Json summary = io::read_json(closed + "/summary.json");
  const auto m = summary.at("/reduction_against_reference/measured"_json_pointer);
  const auto xs = m.at("x").get<std::vector<double>>();
  const double omega = m.at("omega")[0].get<double>();
  // x - x0 of the design: from the first actuator pair of the run's configuration
  const double x0 = io::Config::from_file(HINFLOW_SOURCE_DIR "/examples/cfd_controller.toml")
                        .get("cfd.actuators.x0", std::vector<double>{})
                        .at(0);
  const auto& points = P.report.at("/closed_loop_analysis/probes/points"_json_pointer);
  ASSERT_EQ(points.size(), xs.size());  // [upstream, 1..4] and the two probes, in the same order
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const auto& pt = points[i];
    ASSERT_NEAR(pt.at("x").get<double>(), xs[i] - x0, 1e-3) << pt.at("name");
    const auto w = pt.at("omega").get<std::vector<double>>(), f = pt.at("reduction").get<std::vector<double>>();
    const auto q = std::size_t(std::upper_bound(w.begin(), w.end(), omega) - w.begin());
    ASSERT_TRUE(q > 0 && q < w.size());
    const double predicted = f[q - 1] + (f[q] - f[q - 1]) * (omega - w[q - 1]) / (w[q] - w[q - 1]);
    const double measured = m.at("per_omega")[i][0].get<double>();
    std::printf("  %-20s x - x0 = %6.2f: predicted %7.2f, measured %7.2f (ratio %.3f)%s\n",
                pt.at("name").get<std::string>().c_str(), xs[i] - x0, predicted, measured, measured / predicted,
                pt.at("fed_back").get<bool>() ? "" : "  not fed back");
    // The probes past the actuators see the TS wave alone: the linear model holds to 1.6 % there
    // (measured ratios 1.016 at +10 pi, 1.007 at +20 pi). At the sensors between the panels the
    // DNS resolves the panel edges with 2-3 points (measured ratios 0.89-1.10).
    EXPECT_NEAR(measured / predicted, 1.0, pt.at("fed_back").get<bool>() ? 0.2 : 0.05) << pt.at("name");
  }
}

// The adaptive alternative in the same loop: FXLMS feedforward (control/fxlms.hpp) from the upstream
// sensor, the errors at sensors 1..4, its secondary-path model the u -> y block of the paper design's
// plant.mat, at the main job's shortened setting (768 x 49, t = 600, the uncontrolled run shared with
// the test above when it ran first). Measured: the rms shear at sensor 4 over the last quarter, the
// reduction at the two probes past it (not fed back), and when the adaptation settled.
TEST(DesignPipeline, FxlmsReducesTheShearInTheNonlinearLoop) {
  const auto& P = paper();
  auto run = [&](const std::string& example, const std::string& name, const std::vector<std::string>& extra) {
    return shortened_run(P, example, name, 600.0, "[66.4956, 79.0620, 85.3452, 91.6284, 97.9115, 129.3274, 160.7434]", extra);
  };
  std::string open = (P.dir / "probes_open").string();
  if (!fs::exists(open + "/summary.json")) open = run("cfd_single_mode.toml", "probes_open", {});
  const std::string fx = run("cfd_controller.toml", "fxlms_closed",
                             {"cfd.control.type=\"fxlms\"", "cfd.control.fxlms.plant=\"" + (P.dir / "plant.mat").string() + "\"",
                              "cfd.control.fxlms.error_sensors=[1, 2, 3, 4]", "cfd.output.reference=\"" + open + "\""});
  const io::Json s = io::read_json(fx + "/summary.json"), so = io::read_json(open + "/summary.json");
  const auto& f = s.at("fxlms");
  const auto& m = s.at("/reduction_against_reference/measured"_json_pointer);
  const auto xs = m.at("x").get<std::vector<double>>();
  const auto rms = m.at("rms").get<std::vector<double>>();
  ASSERT_EQ(xs.size(), 7u);
  std::printf("FXLMS: taps %d (rule %d), step_size %.4g (bound %.4g), Ts %.3g, secondary delay %.1f samples, settling "
              "%d, group velocity %.4f, final weight norm %.4e\n",
              f.at("taps").get<int>(), int(f.at("taps_rule").get<bool>()), f.at("step_size").get<double>(),
              f.at("step_bound").get<double>(), f.at("ts").get<double>(), f.at("secondary_delay_samples").get<double>(),
              f.at("secondary_settling_samples").get<int>(), f.at("group_velocity").get<double>(),
              f.at("final_weight_norm").get<double>());
  for (std::size_t i = 0; i < xs.size(); ++i)
    std::printf("  x = %8.4f: rms uncontrolled %.4e, FXLMS %.4e, reduction %.2fx%s\n", xs[i],
                so.at("sensor_rms_last_quarter")[i].get<double>(), s.at("sensor_rms_last_quarter")[i].get<double>(), rms[i],
                m.at("fed_back")[i].get<bool>() ? "" : "  not fed back");
  // when it settled: the rms at sensor 4 over each forcing period, against the last period's
  {
    io::H5Reader h(fx + "/simulation.h5");
    const auto t = h.read("/series/t");
    const Eigen::MatrixXd y = h.read_matrix("/series/sensor_shear");
    const double period = 2 * 3.14159265358979323846 / s.at("forcing_omega")[0].get<double>();
    std::vector<double> tw, rw;
    for (std::size_t i = 0, j = 0; i < t.size(); i = j) {
      double acc = 0;
      for (j = i; j < t.size() && t[j] < t[i] + period; ++j) acc += y(long(j), 4) * y(long(j), 4);
      tw.push_back(t[j - 1]);
      rw.push_back(std::sqrt(acc / double(j - i)));
    }
    double settled = tw.back();
    for (std::size_t k = tw.size(); k-- > 0 && rw[k] < 2 * rw[tw.size() - 2];) settled = tw[k];
    std::printf("  sensor 4: rms per period 50 / 200 / 400 / last: %.3e %.3e %.3e %.3e; within 2x of the final level "
                "from t = %.1f on\n",
                rw[std::size_t(50 / period)], rw[std::size_t(200 / period)], rw[std::size_t(400 / period)],
                rw[tw.size() - 2], settled);
  }
  EXPECT_NEAR(rms[0], 1.0, 0.05);  // upstream of the panels: the wave unchanged (measured 1.009)
  EXPECT_GT(rms[4], 5.0);          // sensor 4 (measured 13.8 with the default rules)
  EXPECT_GT(rms[6], 3.0);          // the probe 20 pi past it, not fed back (measured 7.9)
}

// Every controller kind at an off-design Re (the operating-range issue): Re = 11500 in the main job's
// shortened setting (768 x 49, t = 600, single inlet mode, the probes 10 pi and 20 pi past sensor 4):
// the nominal controller (the paper design, Re = 1e4), FXLMS (secondary path from its plant), and a
// two-member family scheduled on the Re: the paper design and a member designed here at 12000 by
// the family rule of examples/study_schedule.toml (its model set covering 11500), switched (the
// member of 12000 runs: 11500 lies past the midpoint 11000) and interpolated (l = 0.75). Asserted:
// the rms shear at sensor 4 and at the far probe over the last quarter, uncontrolled / controlled.
TEST(DesignPipeline, EveryControllerKindReducesTheShearOffDesign) {
  const auto& P = paper();
  channel::ModelParameters chan = P.chan;
  chan.re = 12000;
  design::DesignParameters p = P.p;
  p.cover_re = {11500};
  const design::DesignResult m = design::run_design(chan, p, channel::paper_frequencies(), false);
  const fs::path member = P.dir / "member12000";
  design::write_design(member.string(), m, "[design]\n");
  std::printf("member of Re 12000 (model set covering 11500): gamma %.4f, guaranteed %d, %d states\n",
              m.gamma(), int(m.guaranteed), m.controller.states());
  ASSERT_TRUE(m.guaranteed);
  const std::string probes = "[66.4956, 79.0620, 85.3452, 91.6284, 97.9115, 129.3274, 160.7434]";
  auto run = [&](const std::string& example, const std::string& name, std::vector<std::string> extra) {
    extra.push_back("cfd.re=11500.0");
    return shortened_run(P, example, name, 600.0, probes, extra);
  };
  const std::string open = run("cfd_single_mode.toml", "off_open", {});
  const std::string ref = "cfd.output.reference=\"" + open + "\"";
  const std::string family = "cfd.control.schedule.files=[\"" + (P.dir / "controller.mat").string() + "\", \"" +
                             (member / "controller.mat").string() + "\"]";
  struct Kind {
    std::string name;
    std::vector<std::string> keys;
    double sensor4, far;  // asserted lower bounds, about a third of the measured reduction
  };
  const std::vector<Kind> kinds = {
      // measured 60.8x / 84.9x
      {"nominal", {"cfd.control.file=\"" + (P.dir / "controller.mat").string() + "\""}, 20, 25},
      // measured 18.9x / 24.1x (the member of 12000 runs)
      {"scheduled", {"cfd.control.type=\"scheduled\"", family, "cfd.control.schedule.re=[10000.0, 12000.0]"}, 6, 8},
      // measured 49.5x / 147x
      {"interpolated",
       {"cfd.control.type=\"scheduled\"", family, "cfd.control.schedule.re=[10000.0, 12000.0]",
        "cfd.control.schedule.method=\"interpolate\""},
       15, 45},
      // measured 13.7x / 7.9x
      {"fxlms",
       {"cfd.control.type=\"fxlms\"", "cfd.control.fxlms.plant=\"" + (P.dir / "plant.mat").string() + "\"",
        "cfd.control.fxlms.error_sensors=[1, 2, 3, 4]"},
       4, 2.5}};
  for (const auto& k : kinds) {
    std::vector<std::string> keys = k.keys;
    keys.push_back(ref);
    const io::Json s = io::read_json(run("cfd_controller.toml", "off_" + k.name, keys) + "/summary.json");
    const auto rms = s.at("/reduction_against_reference/measured/rms"_json_pointer).get<std::vector<double>>();
    ASSERT_EQ(rms.size(), 7u);
    std::printf("Re = 11500, %-12s: sensor 4 %.1fx, far probe %.1fx, max |v_w| over the last quarter %.3e\n", k.name.c_str(), rms[4], rms[6],
                s.at("max_abs_wall_velocity_last_quarter").get<double>());
    EXPECT_GT(rms[4], k.sensor4) << k.name;
    EXPECT_GT(rms[6], k.far) << k.name;
  }
}

// Cascaded blocks in the nonlinear loop ([cfd.blocks], issue on cascades): the paper design's
// controller in block 1 and, 20 pi downstream, in a copy of block 1 ("two"), against block 1 alone
// ("one") and the uncontrolled channel, at the shortened resolution (768 x 49) to t = 1200 (the
// residual behind block 2 takes until about t = 600 to settle at x = 180, measured). The measure is
// the amplitude at the inlet mode's omega over the last quarter (summary.json
// "reduction_against_reference"), at probes that are not fed back: x = 117.17 and 120 (between the
// blocks) and x = 170 and 180 (behind block 2). Block 2 meets the residual of block 1 as block 1
// meets the inlet wave, so behind it the reduction is block 1's at x times block 1's at x - 20 pi.
TEST(DesignPipeline, CascadedBlocksMultiplyTheReductionInTheNonlinearLoop) {
  const auto& P = paper();
  auto run = [&](const std::string& example, const std::string& name, const std::vector<std::string>& extra) {
    return shortened_run(P, example, name, 1200.0,
                         "[66.4956, 79.0620, 85.3452, 91.6284, 97.9115, 117.1681, 120.0, 170.0, 180.0]", extra);
  };
  const std::string open = run("cfd_single_mode.toml", "cascade_open", {});
  const std::vector<std::string> k{"cfd.control.file=\"" + (P.dir / "controller.mat").string() + "\"",
                                   "cfd.output.reference=\"" + open + "\""};
  auto reduction = [](const std::string& dir) {
    const auto m = io::read_json(dir + "/summary.json").at("/reduction_against_reference/measured"_json_pointer);
    std::vector<double> r;
    for (const auto& v : m.at("per_omega")) r.push_back(v[0].get<double>());
    return r;
  };
  const auto one = reduction(run("cfd_controller.toml", "cascade_one", k));
  auto k2 = k;
  k2.push_back("cfd.blocks.shifts=[62.83185307179586]");  // 20 pi
  const auto two = reduction(run("cfd_controller.toml", "cascade_two", k2));
  ASSERT_EQ(two.size(), 9u);  // the positions the reference has (block 2's own sensors are not among them)
  ASSERT_EQ(one.size(), 9u);
  const std::size_t between = 5, behind = 7, at180 = 8;
  const double product = one[at180] * one[between];  // block 1 at x = 180, times block 1 at 180 - 20 pi
  std::printf("cascade, 768 x 49, t = 1200 (reduction at omega, last quarter): x = 117.17: one block %.1f, two %.1f; "
              "x = 170: one %.1f, two %.1f; x = 180: one %.1f, two %.1f, product of single blocks %.1f (ratio %.3f)\n",
              one[between], two[between], one[behind], two[behind], one[at180], two[at180], product, two[at180] / product);
  // between the blocks the second block changes nothing (reached: equal to 0.1 %)
  EXPECT_NEAR(two[between] / one[between], 1.0, 0.01);
  EXPECT_NEAR(two[6] / one[6], 1.0, 0.01);
  // behind block 2: the product of two single blocks (reached ratio 1.24 at x = 180, 1.29 at 170,
  // the residual there is 4000x below the wave and the last quarter's fit still varies by 25 %)
  EXPECT_GT(two[at180] / product, 0.6);
  EXPECT_LT(two[at180] / product, 2.0);
  EXPECT_GT(two[at180], 1000.0);  // reached 4066 (block 1 alone: 57)
}

// A block designed for what reaches it (design.disturbance.residual): the paper design's closed-loop
// analysis gives the residual T = Zc / Zu behind block 1; block 2 is designed with the disturbance
// shaped by |T| / peak. Its guarantee is verified on its own plant (gamma < 1 by the same
// verification as every design), the plant's disturbance column is the paper plant's times |W_r|
// (the only change), and the two-block cascade (the linear analysis of the coupled loops, 40 pi
// apart) is compared with the cascade of two paper blocks, at 0.22, worst over the growth band and
// for a flat spectrum over the band.
TEST(DesignPipeline, ResidualShapedBlockKeepsItsGuaranteeInTheCascade) {
  const auto& P = paper();
  design::DesignParameters p2 = P.p;
  p2.residual_file = (P.dir / "closedloop.h5").string();
  const auto r2 = design::run_design(P.chan, p2, channel::paper_frequencies(), false);
  const auto& q = r2.residual;
  std::printf("residual of the paper block: peak %.4f at omega %.4f, fit on [%.4f, %.4f] misses |T| by %.2e of the peak, "
              "|T| changes by %.2e over the last 10 pi in the band\n",
              q.peak, q.peak_omega, q.fit_lo, q.fit_hi, q.relative_error, q.x_variation);
  EXPECT_LT(q.relative_error, 0.05);   // the rule's bound (reached 0.024)
  EXPECT_LT(q.x_variation, 0.05);      // reached 4.9e-3: far behind the block T no longer depends on x
  EXPECT_GT(q.peak_omega, 0.0);
  ASSERT_TRUE(r2.guaranteed) << r2.status;
  EXPECT_LT(r2.gamma(), 1.0);
  std::printf("block 2: gamma %.6f (verified), rho %.4g (paper block %.4g), alone: %.1fx at 0.22, worst %.2fx in the band\n",
              r2.gamma(), r2.performance.rho, P.r.performance.rho, r2.analysis.reduction_022, r2.analysis.reduction_min);
  // the disturbance column: W4 -> W4 W_r, nothing else (the plants' input w2, the one disturbance input)
  const int k = P.p.sensors;
  const int w2 = k;  // inputs [w1 (k); w2; ...]
  for (double w : {0.15, 0.2, 0.22, 0.25, 0.3}) {
    const auto g1 = P.r.performance.plant.eval({0.0, w}), g2 = r2.performance.plant.eval({0.0, w});
    const double wr = std::abs(q.weight.eval({0.0, w})(0, 0));
    const double rho = r2.performance.rho / P.r.performance.rho;
    const int y1 = int(g1.rows()) - (k + 1);  // the upstream sensor
    EXPECT_NEAR(std::abs(g2(y1, w2)) / std::abs(g1(y1, w2)), wr * rho, 1e-8 * wr * rho) << "omega " << w;
  }
  // the cascade of the coupled loops
  auto cascade = [&](const StateSpace& k2) {
    std::vector<design::CascadeBlock> blocks{{0.0, P.r.controller, "paper"}, {40 * M_PI, k2, "second"}};
    const double x_end = P.r.geometry.sensors.back() + 40 * M_PI + P.p.analysis_downstream;
    return design::cascade_analysis(P.chan, P.r.geometry, P.p, blocks, P.r.disturbance.band(), x_end, false).total;
  };
  const auto same = cascade(P.r.controller), shaped = cascade(r2.controller);
  std::printf("two blocks 40 pi apart, at the last sensor + 60 pi: paper + paper %.0fx at 0.22, worst %.1fx, band rms %.0fx; "
              "paper + residual-shaped %.0fx at 0.22, worst %.1fx, band rms %.0fx\n",
              same.at_reference, same.worst, same.band_rms, shaped.at_reference, shaped.worst, shaped.band_rms);
  EXPECT_GT(shaped.at_reference, 1000.0);  // reached 23570 (paper + paper: 2160)
  EXPECT_GT(shaped.worst, 10.0);           // reached 27.2 (paper + paper: 33.6)
}

// design.robustness.cover_re, at the stage that implements it: the uncertainty
// LMI over two data sets, the design's data at Re = 1e4 and the channel's at Re = 12000 (80
// frequencies). The paper's model set does not cover the Re = 12000 data (Theorem 1 ratio > 1, by
// hand); the model set of both sets covers both (ratio <= 1 + 1e-6 on each, by hand), is minimal (the
// worse set sits on the boundary) and needs a larger W1 than the paper's.
TEST(DesignPipeline, CoverReCoversTheNeighbourData) {
  const auto& P = paper();
  const auto u0 = paper_uncertainty();
  const auto g0 = every_4th(P.r.mimo_data), g12 = scaled(data_12000().G, P.r.shear_scale);
  const double r0 = theorem1_ratio(g0, u0, P.r.weights), r12 = theorem1_ratio(g12, u0, P.r.weights);
  const double full = theorem1_ratio(P.r.mimo_data, u0, P.r.weights);
  std::printf("paper model set, by hand: Theorem 1 ratio on its data %.10f (design.json %.10f), on the 80-point "
              "grid %.10f, on the Re = 12000 data %.4f\n", full,
              P.report["validation"]["final_worst_norm_ratio"].get<double>(), r0, r12);
  const double lib12 = design::model_set_worst_ratio(g12, u0, P.r.weights);
  std::printf("by hand against the library: %.2e (design data), %.2e (Re = 12000)\n",
              full / P.report["validation"]["final_worst_norm_ratio"].get<double>() - 1, lib12 / r12 - 1);
  EXPECT_NEAR(full / P.report["validation"]["final_worst_norm_ratio"].get<double>(), 1.0, 3e-10);  // measured 2.8e-11
  EXPECT_NEAR(lib12 / r12, 1.0, 6e-11);                                                              // measured 6.1e-12
  EXPECT_GT(r12, 1.0);  // the neighbour is outside the paper's model set: covering it changes W1
  const auto u = design::uncertainty_model({g0, g12}, P.r.fits.fit.model, P.r.weights, u0.q2, u0.q3, P.p);
  const double c0 = theorem1_ratio(g0, u, P.r.weights), c12 = theorem1_ratio(g12, u, P.r.weights);
  double trace0 = 0, trace = 0;
  for (std::size_t i = 0; i < u.q1.size(); ++i) trace0 += u0.q1[i] * u0.q1[i], trace += u.q1[i] * u.q1[i];
  std::printf("model set covering both: ratio %.10f (Re = 1e4), %.10f (Re = 12000); trace W1^2 %.4e against the "
              "paper's %.4e; validation: consistent %d, worst %.10f\n", c0, c12, trace, trace0,
              int(u.validation.all_consistent), u.validation.worst_norm_ratio);
  EXPECT_TRUE(u.validation.all_consistent);
  EXPECT_LE(c0, 1 + 1e-6);
  EXPECT_LE(c12, 1 + 1e-6);
  EXPECT_GT(std::max(c0, c12), 1 - 1e-6);  // minimal: the LMI optimum is on the boundary
  EXPECT_GT(trace, trace0);
}

// design.robustness.disturbance_re, at the stage that implements it: the disturbance model F(s) of
// Re = 12000 enters the plant of Fig. 7 as a second disturbance input w2' (through W4, like the
// nominal one). Against the block algebra, evaluated by hand at five frequencies: y1 <- w2' = W4 (the
// upstream sensor), y2 <- w2' = W4 F_12000, z1 <- w2' = W2 W4 F_12000; nothing else moves.
TEST(DesignPipeline, DisturbanceReIsASecondDisturbanceInput) {
  const auto& P = paper();
  const auto u0 = paper_uncertainty();
  const auto d12 = design::disturbance_model(data_12000().pair, P.p, robustness_grid());
  const auto dist = design::disturbance_model(data_at(1e4).pair, P.p, robustness_grid());
  auto d = dist;
  d.F_extra = {d12.F};
  const double rho = P.report["synthesis"]["rho"].get<double>();
  const StateSpace plain = design::generalized_plant(design::plant_blocks(P.r.fits.fit.model, u0, dist, P.r.weights, P.p, rho));
  const StateSpace two = design::generalized_plant(design::plant_blocks(P.r.fits.fit.model, u0, d, P.r.weights, P.p, rho));
  const int k = P.p.sensors, m = P.p.pairs;
  ASSERT_EQ(plain.inputs(), 2 * k + 2 + m);
  ASSERT_EQ(two.inputs(), 2 * k + 3 + m);  // [w1 (k); w2 (2); w3; w4 (k); u (m)]
  ASSERT_EQ(two.outputs(), plain.outputs());
  double worst = 0, others = 0, diff = 0;
  for (double w : {0.1, 0.17, 0.22, 0.27, 0.35}) {
    const cd s(0.0, w);
    const MatrixXcd T = two.eval(s), T0 = plain.eval(s);
    const cd W4 = rho * P.r.weights.W4.eval(s)(0, 0), w2 = P.r.weights.w2.eval(s)(0, 0);
    const MatrixXcd F = d12.F.eval(s), F0 = dist.F.eval(s);
    Eigen::VectorXcd ref(T.rows());  // the column of w2' : [z1 (k); z2 (m); y1; y2 (k)]
    for (int i = 0; i < k; ++i) ref(i) = u0.q2[std::size_t(i)] * w2 * W4 * F(i, 0);
    for (int j = 0; j < m; ++j) ref(k + j) = 0.0;
    ref(k + m) = W4;
    for (int i = 0; i < k; ++i) ref(k + m + 1 + i) = W4 * F(i, 0);
    worst = std::max(worst, (T.col(k + 1) - ref).norm() / ref.norm());
    // every other column as without the second input
    MatrixXcd rest(T.rows(), T.cols() - 1);
    rest << T.leftCols(k + 1), T.rightCols(T.cols() - k - 2);
    others = std::max(others, (rest - T0).norm() / T0.norm());
    diff = std::max(diff, (F - F0).norm() / F0.norm());
  }
  std::printf("second disturbance input against W4 [q2 w2 F; 0; 1; F]: rel. %.2e; other columns changed by %.2e; "
              "F_12000 differs from F_10000 by up to %.2f\n", worst, others, diff);
  EXPECT_LT(worst, 3e-14);   // measured 3.2e-15
  EXPECT_LT(others, 5e-12);  // measured 4.8e-13
  EXPECT_GT(diff, 0.05);     // the second model is a different one
}

// design::reynolds_robustness (design.robustness.analyse_re) with the paper's controller at Re = 1e4
// and 12000 (80 frequencies), against references computed here:
//   - b(P22, K) of the positive-feedback loop, 1 / sup_w ||[P; I](I - K P)^{-1}[-K, I]|| by a dense
//     sweep with golden-section refinement (P22: [upstream; sensors] <- pump inputs, design units);
//   - the chordal distance between P22 and the Re = 12000 data ([upstream; sensors], design units)
//     at every frequency, and its supremum, the nu-gap (winding 0);
//   - Theorem 1 by hand on the Re = 12000 data with the paper's model set;
//   - the rule: certified = (guaranteed and in the model set) or nu-gap < b; at Re = 1e4 the
//     model set holds the design's own data, the downstream reduction is design.json's.
TEST(DesignPipeline, ReynoldsRobustnessAgainstIndependentReferences) {
  const auto& P = paper();
  const auto u0 = paper_uncertainty();
  design::DesignParameters p = P.p;
  p.analyse_re = {1e4, 12000};
  p.analysis_points = 101;
  const StateSpace plant = design_plant();
  const StateSpace K = design::to_design_controller(P.r.controller, P.r.shear_scale);
  const io::Json J = design::robustness_json(design::reynolds_robustness(P.chan, p, plant, K, P.r.nmeas, P.r.ncon, P.r.shear_scale,
                                                 robustness_grid(), false, u0, P.r.weights, P.r.guaranteed));
  std::printf("%s\n", J.dump(1).c_str());
  const int nmeas = P.r.nmeas, ncon = P.r.ncon;
  const StateSpace P22(plant.A, plant.B.rightCols(ncon), plant.C.bottomRows(nmeas), plant.D.bottomRightCorner(nmeas, ncon));
  // b by a sweep
  const HessenbergEval p22(P22), kk(K);
  auto gain = [&](const MatrixXcd& Pj, const MatrixXcd& Kj) {
    const MatrixXcd S = (MatrixXcd::Identity(ncon, ncon) - Kj * Pj).inverse();
    MatrixXcd left(nmeas + ncon, ncon), right(ncon, nmeas + ncon);
    left << Pj, MatrixXcd::Identity(ncon, ncon);
    right << -Kj, MatrixXcd::Identity(ncon, ncon);
    return Eigen::JacobiSVD<MatrixXcd>(left * S * right).singularValues()(0);
  };
  const double b_ref = 1 / sweep_peak([&](double lw) { return gain(p22(std::pow(10.0, lw)), kk(std::pow(10.0, lw))); },
                                      gain(P22.D.cast<cd>(), K.D.cast<cd>()), [&](double lw) {
                                        const cd s(0.0, std::pow(10.0, lw));
                                        return gain(P22.eval(s), K.eval(s));
                                      });
  const double b = J["stability_margin_b"].get<double>();
  std::printf("b(P22, K): reynolds_robustness %.10f, sweep %.10f (rel. %.2e)\n", b, b_ref, b / b_ref - 1);
  EXPECT_NEAR(b / b_ref, 1.0, 1e-9);  // measured 8.4e-11
  // the chordal distance to the Re = 12000 data
  const auto& d12 = data_12000();
  const auto& g = d12.geometry;
  double kmax = 0;
  for (std::size_t q = 0; q < d12.G.omega.size(); ++q) {
    MatrixXcd P2(nmeas, ncon);
    for (int j = 0; j < ncon; ++j) {
      P2(0, j) = d12.pair.at(int(q), g.upstream - g.pairs[std::size_t(j)]) / P.r.shear_scale;
      for (int i = 0; i < nmeas - 1; ++i) P2(i + 1, j) = d12.G.data[q](i, j) / P.r.shear_scale;
    }
    const MatrixXcd P1 = P22.eval({0.0, d12.G.omega[q]});
    const MatrixXcd L = inv_sqrt(MatrixXcd::Identity(nmeas, nmeas) + P2 * P2.adjoint());
    const MatrixXcd R = inv_sqrt(MatrixXcd::Identity(ncon, ncon) + P1.adjoint() * P1);
    kmax = std::max(kmax, Eigen::JacobiSVD<MatrixXcd>(L * (P2 - P1) * R).singularValues()(0));
  }
  const auto& rows = J["reynolds"];
  ASSERT_EQ(rows.size(), 2u);
  const auto& r0 = rows[0];
  const auto& r12 = rows[1];
  ASSERT_EQ(r12["re"].get<double>(), 12000.0);
  const double t1 = theorem1_ratio(scaled(d12.G, P.r.shear_scale), u0, P.r.weights);
  std::printf("Re = 12000: chordal max %.10f by hand, %.10f reported (rel. %.2e); Theorem 1 ratio %.6f by hand, %.6f "
              "reported (rel. %.2e)\n", kmax, r12["chordal_max"].get<double>(), r12["chordal_max"].get<double>() / kmax - 1,
              t1, r12["model_set_worst_ratio"].get<double>(), r12["model_set_worst_ratio"].get<double>() / t1 - 1);
  EXPECT_NEAR(r12["chordal_max"].get<double>() / kmax, 1.0, 1e-13);  // measured 0 (same arithmetic order)
  EXPECT_EQ(r12["winding"].get<int>(), 0);
  EXPECT_EQ(r12["nu_gap"].get<double>(), r12["chordal_max"].get<double>());
  EXPECT_NEAR(r12["model_set_worst_ratio"].get<double>() / t1, 1.0, 6e-11);  // measured 6.1e-12
  for (const auto& r : rows) {
    const bool in_set = r["model_set_worst_ratio"].get<double>() <= 1.0;
    EXPECT_EQ(r["in_model_set"].get<bool>(), in_set);
    EXPECT_EQ(r["certified_stable"].get<bool>(), (P.r.guaranteed && in_set) || r["nu_gap"].get<double>() < b);
  }
  // at the design's Re: its own data, its own model set, its own downstream reduction
  EXPECT_TRUE(r0["in_model_set"].get<bool>());
  EXPECT_TRUE(r0["certified_stable"].get<bool>());
  EXPECT_NEAR(r0["reduction_factor_at_0.22"].get<double>() /
                  P.report["closed_loop_analysis"]["reduction_factor_at_0.22"].get<double>(), 1.0, 1e-9);
  EXPECT_TRUE(J["nominal_certified"].get<bool>());
}

// The "inside the model set" decision of reynolds_robustness at the edge of the model set: the
// design accepts the LMI's W1 when Theorem 1's worst ratio is <= 1 + kModelSetRatioTolerance
// (uncertainty_model corrects W1 only above that) and validates it with the eigenvalue tolerance
// 1e-7; reynolds_robustness must decide "in_model_set" by the same rule, or a design whose LMI
// lands in (1, 1 + 1e-6] is not certified by its own model set at its own Reynolds number. The
// paper's model set with W1 shrunk by 5e-7 (measured ratio
// 1.0000004953; the validation consistent, normalised min eigenvalue -3.4e-10), asked at the
// design's Re at its worst frequency: the validation and the decision agree. The eigenvalue
// tolerance is looser in ratio terms: the validation still accepts ratio 1 + 1e-4 and first
// refuses 1 + 2e-4 (printed below).
TEST(DesignPipeline, ModelSetDecisionAgreesWithTheValidationAtItsTolerance) {
  const auto& P = paper();
  auto u = paper_uncertainty();
  for (double& q : u.q1) q /= 1 + 5e-7;
  const double ratio = design::model_set_worst_ratio(P.r.mimo_data, u, P.r.weights);
  std::vector<StateSpace> w1;
  for (double q : u.q1) w1.push_back(StateSpace::gain(Eigen::MatrixXd::Constant(1, 1, q)));
  const auto v = control::validate_consistency(
      control::evaluate_uncertainty_data(P.r.mimo_data, u.lcf, w1, design::diagonal_weight(P.r.weights.w2, u.q2),
                                         design::diagonal_weight(P.r.weights.w3, u.q3)),
      {1e-7});
  const double w_worst = v.omega[std::size_t(v.worst_index)];
  design::DesignParameters p = P.p;
  p.analyse_re = {P.chan.re};
  p.analysis_points = 5;
  const io::Json J = design::robustness_json(design::reynolds_robustness(P.chan, p, design_plant(),
                                                 design::to_design_controller(P.r.controller, P.r.shear_scale),
                                                 P.r.nmeas, P.r.ncon, P.r.shear_scale, {w_worst}, false, u,
                                                 P.r.weights, true));
  const auto& row = J["reynolds"][0];
  std::printf("W1 / (1 + 5e-7): worst ratio %.10f at omega %.6f; Theorem 1 validation (tolerance 1e-7): consistent %d, "
              "worst normalised eigenvalue %.3e; reynolds_robustness at Re = %.0f: ratio %.10f, in_model_set %d\n",
              ratio, w_worst, int(v.all_consistent),
              *std::min_element(v.normalized_min_eigenvalue.begin(), v.normalized_min_eigenvalue.end()), P.chan.re,
              row["model_set_worst_ratio"].get<double>(), int(row["in_model_set"].get<bool>()));
  // how far the validation's eigenvalue tolerance reaches, in terms of the ratio
  for (double shrink : {1e-5, 1e-4, 2e-4, 5e-4, 1e-3}) {
    std::vector<StateSpace> w1s;
    for (double q : u.q1) w1s.push_back(StateSpace::gain(Eigen::MatrixXd::Constant(1, 1, q * (1 + 5e-7) / (1 + shrink))));
    const auto vs = control::validate_consistency(
        control::evaluate_uncertainty_data(P.r.mimo_data, u.lcf, w1s, design::diagonal_weight(P.r.weights.w2, u.q2),
                                           design::diagonal_weight(P.r.weights.w3, u.q3)),
        {1e-7});
    std::printf("  W1 / (1 + %.0e): worst ratio %.6f, validation consistent %d\n", shrink, vs.worst_norm_ratio,
                int(vs.all_consistent));
  }
  EXPECT_GT(ratio, 1.0);
  EXPECT_LT(ratio, 1 + design::kModelSetRatioTolerance);  // inside the design's acceptance: W1 not corrected
  EXPECT_EQ(row["in_model_set"].get<bool>(), v.all_consistent);
}
