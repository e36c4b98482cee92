// Verification of the design stage (paper Sections II-B, II-C, III-A, III-B).
//
// Independent references: block algebra of the generalised plant at random frequencies
// (printed seed), the printed weight formulas evaluated pointwise, the closed-loop norm
// recomputed by a frequency sweep, and a time-domain simulation of the disturbance model
// against the exact channel response.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "hinflow/control/interconnect.hpp"
#include "hinflow/control/norms.hpp"
#include "hinflow/design/design.hpp"

using namespace hinflow;
using control::StateSpace;
using cd = std::complex<double>;

namespace {

StateSpace random_stable(int n, int in, int out, std::mt19937& rng) {
  std::normal_distribution<double> N(0.0, 1.0);
  Eigen::MatrixXd A(n, n), B(n, in), C(out, n), D(out, in);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) A(i, j) = 0.3 * N(rng);
  A.diagonal().array() -= 2.0;
  for (int i = 0; i < B.size(); ++i) B.data()[i] = N(rng);
  for (int i = 0; i < C.size(); ++i) C.data()[i] = N(rng);
  for (int i = 0; i < D.size(); ++i) D.data()[i] = 0.1 * N(rng);
  return {A, B, C, D};
}

}  // namespace

TEST(DesignWeights, PrintedFormulas) {
  const auto w3 = design::weight_w3(), W4 = design::weight_W4();
  const auto w2 = design::weight_w2(1.0);
  EXPECT_EQ(w2.states(), 6);
  EXPECT_EQ(W4.states(), 4);
  EXPECT_EQ(w3.states(), 12);
  for (double w : {0.001, 0.05, 0.2, 0.22, 0.4, 3.0}) {
    const cd s(0.0, w);
    const cd W4s = 2.0 * (s * s + 1.349 * s + 1.007) * (s * s + 0.0649 * s + 0.0023) /
                   ((s * s + 0.0382 * s + 0.0569) * (s * s + 0.0325 * s + 0.0412));
    const cd w2s = (s + 2.135) * (s + 0.0248) / (s * s + 0.2847 * s + 0.2) * (s * s + 2.136 * s + 4.7197) /
                   (s * s + 0.36 * s + 0.0529) * (s * s + 0.0239 * s + 6e-4) / (s * s + 0.0753 * s + 0.014);
    EXPECT_NEAR(std::abs(W4.eval(s)(0, 0) - W4s) / std::abs(W4s), 0.0, 1e-12) << w;
    EXPECT_NEAR(std::abs(w2.eval(s)(0, 0) - w2s) / std::abs(w2s), 0.0, 1e-12) << w;
    const cd w3s = 5.12e5 / (W4s * W4s * W4s);
    // 12 lightly damped states and a 1e8 gain range: evaluating C (sI - A)^{-1} B loses ~8 digits.
    EXPECT_NEAR(std::abs(w3.eval(s)(0, 0) - w3s) / std::abs(w3s), 0.0, 1e-7) << w;
  }
  // band-pass / band-stop shapes of the text
  auto mag = [](const StateSpace& g, double w) { return std::abs(g.eval({0.0, w})(0, 0)); };
  EXPECT_GT(mag(w2, 0.22), 10 * mag(w2, 0.001));
  EXPECT_GT(mag(w2, 0.22), 10 * mag(w2, 10.0));
  EXPECT_LT(mag(w3, 0.22), 1e-3 * mag(w3, 0.001));
  EXPECT_LT(mag(w3, 0.22), 1e-3 * mag(w3, 10.0));
}

TEST(DesignPlant, MatchesBlockAlgebraAtRandomFrequencies) {
  const unsigned seed = 20261212;
  std::printf("seed %u\n", seed);
  std::mt19937 rng(seed);
  const int k = 4, m = 4;
  design::PlantBlocks b;
  b.G = random_stable(6, m, k, rng);
  // M^{-1} W1 shares A and C with G
  StateSpace mw = random_stable(6, k, k, rng);
  b.Minv_W1 = StateSpace(b.G.A, mw.B, b.G.C, mw.D);
  b.F = random_stable(5, 1, k, rng);
  b.W4 = random_stable(2, 1, 1, rng);
  b.w2 = random_stable(3, 1, 1, rng);
  b.w3 = random_stable(2, 1, 1, rng);
  b.q1 = {1, 2, 3, 4};
  b.q2 = {0.5, 0.6, 0.7, 0.8};
  b.q3 = {1.5, 1.6, 1.7, 1.8};
  b.w5 = 2.5;
  b.w6 = 3.5;
  auto P = design::generalized_plant(b);
  EXPECT_EQ(P.states(), 6 + 5 + 2 + k * 3 + m * 2);
  EXPECT_EQ(P.inputs(), k + 1 + 1 + k + m);
  EXPECT_EQ(P.outputs(), k + m + 1 + k);
  std::uniform_real_distribution<double> U(-2, 1);
  for (int t = 0; t < 5; ++t) {
    const cd s(0.0, std::pow(10.0, U(rng)));
    Eigen::MatrixXcd Ps = P.eval(s), G = b.G.eval(s), MW = b.Minv_W1.eval(s), F = b.F.eval(s);
    const cd W4 = b.W4.eval(s)(0, 0), w2 = b.w2.eval(s)(0, 0), w3 = b.w3.eval(s)(0, 0);
    Eigen::MatrixXcd R = Eigen::MatrixXcd::Zero(P.outputs(), P.inputs());
    // inputs [w1 (k) | w2 | w3 | w4 (k) | u (m)], outputs [z1 (k) | z2 (m) | y1 | y2 (k)]
    const int iw2 = k, iw3 = k + 1, iw4 = k + 2, iu = 2 * k + 2;
    Eigen::MatrixXcd ys_w1 = MW, ys_u = G;
    Eigen::VectorXcd ys_w2 = F.col(0) * W4;
    for (int i = 0; i < k; ++i) {
      const cd W2 = b.q2[static_cast<std::size_t>(i)] * w2;
      R.block(i, 0, 1, k) = W2 * ys_w1.row(i);
      R(i, iw2) = W2 * ys_w2(i);
      R.block(i, iu, 1, m) = W2 * ys_u.row(i);
    }
    for (int j = 0; j < m; ++j) R(k + j, iu + j) = b.q3[static_cast<std::size_t>(j)] * w3;
    R(k + m, iw2) = W4;
    R(k + m, iw3) = b.w5;
    R.block(k + m + 1, 0, k, k) = ys_w1;
    R.block(k + m + 1, iw2, k, 1) = ys_w2;
    R.block(k + m + 1, iw4, k, k) = b.w6 * Eigen::MatrixXd::Identity(k, k);
    R.block(k + m + 1, iu, k, m) = ys_u;
    EXPECT_LT((Ps - R).norm() / R.norm(), 1e-10) << "omega " << s.imag();
  }
}

TEST(DesignPipeline, PaperConfiguration) {
  // The whole design on the paper's configuration (about half a minute).
  channel::ModelParameters chan;
  design::DesignParameters p;
  auto r = design::run_design(chan, p, channel::paper_frequencies(), false);
  const auto& J = r.report;
  std::printf("%s\n", J.dump(1).c_str());
  EXPECT_EQ(r.plant.states(), 142);  // the paper: 46 + 20 + weights
  EXPECT_EQ(J["fit"]["model_order"].get<int>(), 46);
  for (const auto& row : J["fit"]["rows"]) {
    EXPECT_LT(row["max_pole_real_part"].get<double>(), 0.0);
    EXPECT_LT(row["relative_error_in_band"].get<double>(), 0.1);
  }
  EXPECT_TRUE(J["validation"]["final_consistent"].get<bool>());
  EXPECT_EQ(J["disturbance"]["order_F"].get<int>(), 20);
  // the verified synthesis: stable closed loop, norm recomputed by a sweep <= gamma
  const double gamma = J["synthesis"]["gamma"].get<double>();
  EXPECT_TRUE(J["synthesis"]["closed_loop_stable"].get<bool>());
  auto cl = control::lft(r.plant, [&] {
    StateSpace k = r.controller;  // written in physical shear units: back to the design's units
    k.B *= p.shear_scale;
    k.D *= p.shear_scale;
    return k;
  }(), r.nmeas, r.ncon);
  double sweep = 0;
  for (int i = 0; i < 400; ++i) sweep = std::max(sweep, control::sigma_max(cl, std::pow(10.0, -3 + 5.0 * i / 399)));
  std::printf("gamma %.6f, closed-loop sweep max %.6f\n", gamma, sweep);
  EXPECT_LE(sweep, gamma * (1 + 1e-6));
  EXPECT_LT(gamma, 1.0) << "robust stability for the model set needs gamma < 1 (paper: 0.945)";
  // the controller reduces the downstream shear (Fig. 11)
  EXPECT_GT(J["closed_loop_analysis"]["reduction_factor_at_0.22"].get<double>(), 2.0);

  // Disturbance model: F_2pi predicts the shear 2 pi downstream, in the time domain.
  // Input: a sum of sinusoids in [0.17, 0.27]; exact downstream signal from the channel data.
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
  EXPECT_LT(rel, 0.05);
}
