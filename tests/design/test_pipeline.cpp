// The design stages on the paper's configuration (Sections II-B .. III-B), run once and checked
// stage by stage against independent references:
//   - data: translation invariance of eq. (21) (G_{i+1,j+1} = G_{i,j} for equal spacings);
//   - growth band: the Orr-Sommerfeld neutral frequencies of the stability stage (a different
//     discretisation: Chebyshev collocation of eq. (32));
//   - fits: converged, errors in the band;
//   - model set: Theorem 1 recomputed, and minimality of W1 (shrinking it breaks Theorem 1);
//     the LMI answer does not depend on its floor epsilon;
//   - synthesis: the closed-loop norm recomputed by direct evaluation (sweep + golden search)
//     instead of AB13DD; the bisection bracket of rho;
//   - exports: plant.mat and controller.mat read back and closed by lft give design.json's gamma;
//   - reduced controllers: every reported gamma recomputed;
//   - the time-domain check of the disturbance model F_2pi (Section II-C).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <vector>

#include <unistd.h>

#include "hinflow/cfd/simulate.hpp"
#include "hinflow/control/interconnect.hpp"
#include "hinflow/control/norms.hpp"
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
    std::printf("%s\n", x->r.report.dump(1).c_str());
    return x;
  }();
  return *run;
}

// The closed-loop peak gain by direct evaluation (an independent check of AB13DD): a log sweep,
// then a golden-section search around the best sample.
double closed_loop_norm(const StateSpace& P, const StateSpace& K, int nmeas, int ncon) {
  const auto cl = control::lft(P, K, nmeas, ncon);
  EXPECT_TRUE(control::is_stable(cl));
  auto f = [&](double lw) { return control::sigma_max(cl, std::pow(10.0, lw)); };
  // A log sweep, then a golden-section refinement of every local maximum of the sweep (an
  // H-infinity optimal loop has several peaks of nearly equal height: refining only the highest
  // sample can settle on the wrong one, 1.5e-5 low on the paper design's 32-state reduction).
  // The sweep spans 1e-5..1e4 and omega = infinity (the feedthrough) counts as well.
  constexpr int n = 450;
  std::vector<double> lw(n + 1), v(n + 1);
  for (int i = 0; i <= n; ++i) lw[i] = -5 + 9.0 * i / n, v[i] = f(lw[i]);
  Eigen::JacobiSVD<Eigen::MatrixXd> dsv(cl.D);
  double best = std::max(*std::max_element(v.begin(), v.end()), dsv.singularValues().size() ? dsv.singularValues()(0) : 0.0);
  const double g = (std::sqrt(5.0) - 1) / 2;
  for (int i = 0; i <= n; ++i) {
    if ((i > 0 && v[i] < v[i - 1]) || (i < n && v[i] < v[i + 1])) continue;
    double a = lw[i] - 9.0 / n, b = lw[i] + 9.0 / n;
    double c = b - g * (b - a), d = a + g * (b - a), fc = f(c), fd = f(d);
    for (int it = 0; it < 50; ++it) {
      if (fc > fd) b = d, d = c, fd = fc, c = b - g * (b - a), fc = f(c);
      else a = c, c = d, fc = fd, d = a + g * (b - a), fd = f(d);
    }
    best = std::max({best, fc, fd});
  }
  return best;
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
  const auto& J = paper().r.report["disturbance"];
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
  const io::Json& J = P.r.report["paper_weights"];
  ASSERT_EQ(J["readings"].size(), 12u) << J.dump();
  const double s = P.p.shear_scale_for(P.chan.re);
  const auto data = design::channel_data(P.chan, P.p, channel::paper_frequencies(), false);
  control::FrequencyResponse g = data.G;
  for (auto& m : g.data) m /= s;
  const auto fits = design::fit_rows(g, P.p);
  const auto dist = design::disturbance_model(data.pair, P.p, channel::paper_frequencies());
  io::Json direct = design::paper_weights_check(data, fits, dist, P.p, P.chan.re, true);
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
  const auto& J = paper().r.report["fit"];
  EXPECT_EQ(J["model_order"].get<int>(), 46);
  for (const auto& row : J["rows"]) {
    EXPECT_TRUE(row["converged"].get<bool>()) << row.dump();
    EXPECT_LT(row["max_pole_real_part"].get<double>(), 0.0);
    EXPECT_LT(row["relative_error_in_band"].get<double>(), 0.035);  // reached: 0.030, 0.013, 0.015, 0.0076
  }
}

TEST(DesignPipeline, ModelSetIsConsistentAndMinimal) {
  const auto& J = paper().r.report;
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
  const std::vector<double> q2 = P.r.report["weights"]["q2"], q3 = P.r.report["weights"]["q3"];
  std::vector<double> s1[2];
  int n = 0;
  for (double eps : {1e-12, 1e-8}) {
    design::DesignParameters p = P.p;
    p.lmi_epsilon = eps;
    const auto u = design::uncertainty_model({g}, P.r.fit, w, q2, q3, p);
    s1[n++] = u.q1;
    EXPECT_TRUE(u.scalings.active_bounds.empty());
  }
  for (std::size_t i = 0; i < s1[0].size(); ++i)
    EXPECT_NEAR(s1[0][i] / s1[1][i], 1.0, 1e-4) << i;  // DSDP gap 1e-10: W1 agrees to ~1e-6
}

TEST(DesignPipeline, GammaVerifiedIndependently) {
  const auto& P = paper();
  const auto& S = P.r.report["synthesis"];
  const double gamma = S["gamma"].get<double>();
  EXPECT_TRUE(P.r.guaranteed);
  EXPECT_LE(gamma, P.p.gamma_target * (1 + 1e-6));
  EXPECT_LT(S["robust_stability_norm"].get<double>(), gamma);
  // the physical plant and controller, closed by lft, recomputed by the Hamiltonian bisection
  const double ref = closed_loop_norm(P.r.plant, P.r.controller, P.r.nmeas, P.r.ncon);
  std::printf("gamma %.8f, bisection on the physical pair %.8f\n", gamma, ref);
  EXPECT_NEAR(ref / gamma, 1.0, 1e-6);
  // rho is the largest feasible to the tolerance: some probe above rho * (1 + tol) failed
  const double rho = S["rho"].get<double>();
  bool failed_above = false;
  for (const auto& pr : S["probes"])
    if (!pr["feasible"].get<bool>() && pr["rho"].get<double>() <= rho * (1 + 1.01 * P.p.rho_tolerance)) failed_above = true;
  EXPECT_TRUE(failed_above) << S["probes"].dump();
  // the paper configuration: at least 40x less downstream shear at omega = 0.22 (issue target)
  EXPECT_GE(P.r.report["closed_loop_analysis"]["reduction_factor_at_0.22"].get<double>(), 40.0);
}

TEST(DesignPipeline, ExportedFilesCloseTheLoopAtGamma) {
  const auto& P = paper();
  io::MatReader pm((P.dir / "plant.mat").string());
  const StateSpace plant(pm.matrix("A"), pm.matrix("B"), pm.matrix("C"), pm.matrix("D"));
  const int nmeas = static_cast<int>(pm.scalar("nmeas")), ncon = static_cast<int>(pm.scalar("ncon"));
  const StateSpace K = control::read_statespace_mat((P.dir / "controller.mat").string());
  const double gamma = P.r.report["synthesis"]["gamma"].get<double>();
  const double g = closed_loop_norm(plant, K, nmeas, ncon);
  std::printf("exported pair: %.8f vs design.json %.8f\n", g, gamma);
  EXPECT_NEAR(g / gamma, 1.0, 1e-6);
  for (const auto& red : P.r.reduced) {
    if (!red.error.empty() || !red.norms.stable) continue;
    const double gr = closed_loop_norm(P.r.plant, design::to_physical_controller(red.controller, P.r.shear_scale),
                                       nmeas, ncon);
    EXPECT_NEAR(gr / red.norms.total, 1.0, 1e-6) << red.method << " " << red.order << ", AB13DD peak at omega = "
                                                 << control::hinf_norm(control::lft(P.r.plant, design::to_physical_controller(red.controller, P.r.shear_scale), nmeas, ncon)).peak_frequency;
  }
}

// Issue 9 item 1 on the paper configuration: the 32-state controller of the primary method
// (performance: the parametrisation's weights, gamma_p by the documented ladder rule) keeps
// gamma_32 <= 1.02 gamma_full and < 1; the smallest order with gamma < 1 is at most 32. Every
// level tried is reported, and the one kept is the best of them. (gamma_32 from the exported
// files: ExportedFilesCloseTheLoopAtGamma.) The 24-state target gamma_24 < 1 is NOT met (1.91
// measured; README).
TEST(DesignPipeline, ReducedControllersKeepTheGuarantee) {
  const auto& P = paper();
  const double gamma = P.r.report["synthesis"]["gamma"].get<double>();
  const design::ReducedController *r32 = nullptr, *smallest = nullptr;
  for (const auto& red : P.r.reduced) {
    std::printf("%-22s %3d states: gamma %.5f (%.4f gamma_full)%s\n", red.method.c_str(), red.order, red.norms.total,
                red.norms.total / gamma, red.gamma_p > 0 ? (", gamma_p " + std::to_string(red.gamma_p)).c_str() : "");
    if (red.method == "performance" && red.order == 32) r32 = &red;
    if (red.method == "performance_smallest") smallest = &red;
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
  p.reduction_methods = {"closed_loop"};
  p.smallest_order = false;
  p.check_paper_weights = false;
  const auto r = design::run_design(chan, p, channel::paper_frequencies(), false);
  ASSERT_TRUE(r.guaranteed);
  const double gamma = r.report["synthesis"]["gamma"].get<double>();
  const double reduction = r.report["closed_loop_analysis"]["reduction_factor_at_0.22"].get<double>();
  ASSERT_EQ(r.reduced.size(), 1u);
  const auto& red = r.reduced[0];
  ASSERT_TRUE(red.error.empty()) << red.error;
  const double g32 = closed_loop_norm(r.plant, design::to_physical_controller(red.controller, r.shear_scale), r.nmeas, r.ncon);
  std::printf("gamma_target 0.6: rho %.5g, gamma %.6f, gamma_32 %.6f (direct %.6f), reduction at 0.22 %.2f\n",
              r.report["synthesis"]["rho"].get<double>(), gamma, red.norms.total, g32, reduction);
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
  const auto& f = r.f2pi_fit;
  std::vector<double> wk;
  std::vector<cd> Fk;
  for (std::size_t q = 0; q < r.f2pi_omega.size(); ++q)
    if (r.f2pi_omega[q] > 0.17 && r.f2pi_omega[q] < 0.27 && wk.size() < 6 && q % 4 == 0) {
      wk.push_back(r.f2pi_omega[q]);
      Fk.push_back(r.f2pi_data[q]);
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

// Issue 9 item 3: the controllers this pipeline designs, in a coarse but real nonlinear loop.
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
