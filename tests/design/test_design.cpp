// Verification of the design stage's pieces that need no channel data (paper Section III-A,
// Fig. 7): the printed weight formulas, the frequency shift of the weights, the generalised
// plant against its block algebra, and the physical-unit conversion of plant and controller.
//
// Independent references: the printed formulas evaluated pointwise, the block algebra of Fig. 7
// at random frequencies (printed seed), the closed loop recomputed by lft in both unit systems.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <filesystem>
#include <random>

#include "hinflow/control/interconnect.hpp"
#include "hinflow/control/norms.hpp"
#include "hinflow/control/random.hpp"
#include "hinflow/design/design.hpp"
#include "hinflow/io/error.hpp"
#include "hinflow/io/h5.hpp"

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

design::PlantBlocks random_blocks(std::mt19937& rng, int k, int m) {
  design::PlantBlocks b;
  b.G = random_stable(6, m, k, rng);
  StateSpace mw = random_stable(6, k, k, rng);  // M^{-1} W1 shares A and C with G
  b.Minv_W1 = StateSpace(b.G.A, mw.B, b.G.C, mw.D);
  b.F = random_stable(5, 1, k, rng);
  b.W4 = random_stable(2, 1, 1, rng);
  b.w2 = random_stable(3, 1, 1, rng);
  b.w3 = random_stable(2, 1, 1, rng);
  for (int i = 0; i < k; ++i) b.q1.push_back(1 + i), b.q2.push_back(0.5 + 0.1 * i);
  for (int j = 0; j < m; ++j) b.q3.push_back(1.5 + 0.1 * j);
  b.w5 = 2.5;
  b.w6 = 3.5;
  return b;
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

TEST(DesignWeights, FrequencyShiftAndNormalisation) {
  // g(s / a) evaluated at j a w must equal g(j w); design_weights normalises w2, w3 at the centre.
  const auto W4 = design::weight_W4();
  for (double a : {0.75, 1.0, 1.25})
    for (double w : {0.01, 0.2, 0.3, 5.0}) {
      const cd ref = W4.eval({0.0, w})(0, 0), got = design::frequency_scaled(W4, a).eval({0.0, a * w})(0, 0);
      EXPECT_LT(std::abs(got - ref) / std::abs(ref), 1e-12) << a << " " << w;
    }
  const auto wt = design::design_weights(1.2, 0.26);
  EXPECT_NEAR(std::abs(wt.w2.eval({0.0, 0.26})(0, 0)), 1.0, 1e-12);
  EXPECT_NEAR(std::abs(wt.w3.eval({0.0, 0.26})(0, 0)), 1.0, 1e-8);  // reached: 2.8e-9 (w3 loses ~8 digits, above)
  EXPECT_LT(std::abs(wt.W4.eval({0.0, 1.2 * 0.22})(0, 0) - design::weight_W4().eval({0.0, 0.22})(0, 0)), 1e-9);
}

// Rule (d2): the weights' band stretched by k in log frequency about the printed centre w_c.
// Reference 1, the rule written out per quadratic: omega_n -> w_c (omega_n / w_c)^k, zeta -> k zeta
// (complex pairs), each real root moved alone. Reference 2, what the rule is for: the band where
// |W4| is within 3 dB of its peak is k times as wide in log frequency, and the band where |w2| is
// widens too, by less than k (both measured on a dense log grid; the test prints the factors).
TEST(DesignWeights, BandStretchWidensTheBandInLogFrequency) {
  const double wc = 0.21424285285628;
  auto mag = [](const StateSpace& g, double w) { return std::abs(g.eval({0.0, w})(0, 0)); };
  auto quad = [&](double c1, double c0, double k, cd s) {  // the rule, written out again
    const double disc = c1 * c1 - 4 * c0;
    auto mv = [&](double w) { return wc * std::pow(w / wc, k); };
    if (disc < 0) {
      const double wn = std::sqrt(c0), z = c1 / (2 * wn), m = mv(wn);
      return s * s + 2 * k * z * m * s + m * m;
    }
    const double r1 = (c1 + std::sqrt(disc)) / 2, r2 = (c1 - std::sqrt(disc)) / 2;
    return (s + mv(r1)) * (s + mv(r2));
  };
  // log-width of the band where |g| >= its peak / sqrt(2) (one connected band around the peak)
  auto width_3db = [&](const StateSpace& g) {
    std::vector<double> w, m;
    for (int i = 0; i <= 20000; ++i) w.push_back(0.02 * std::pow(10.0, 2.0 * i / 20000)), m.push_back(mag(g, w.back()));
    const auto ip = std::max_element(m.begin(), m.end()) - m.begin();
    const double lim = m[ip] / std::sqrt(2.0);
    auto lo = ip, hi = ip;
    while (lo > 0 && m[lo - 1] >= lim) --lo;
    while (hi + 1 < static_cast<long>(m.size()) && m[hi + 1] >= lim) ++hi;
    return std::log(w[hi] / w[lo]);
  };
  const double W4_width = width_3db(design::weight_W4()), w2_width = width_3db(design::weight_w2(1.0));
  for (double k : {0.7, 1.5, 2.0}) {
    const design::BandStretch st{k, wc};
    const auto W4 = design::weight_W4(st), w2 = design::weight_w2(1.0, st);
    const cd sc(0.0, wc);
    const cd printed_c = 2.0 * (sc * sc + 1.349 * sc + 1.007) * (sc * sc + 0.0649 * sc + 0.0023) /
                         ((sc * sc + 0.0382 * sc + 0.0569) * (sc * sc + 0.0325 * sc + 0.0412));
    const cd raw_c = 2.0 * quad(1.349, 1.007, k, sc) * quad(0.0649, 0.0023, k, sc) /
                     (quad(0.0382, 0.0569, k, sc) * quad(0.0325, 0.0412, k, sc));
    for (double w : {0.01, 0.15, 0.214, 0.3, 2.0}) {
      const cd s(0.0, w);
      const cd W4s = 2.0 * quad(1.349, 1.007, k, s) * quad(0.0649, 0.0023, k, s) /
                     (quad(0.0382, 0.0569, k, s) * quad(0.0325, 0.0412, k, s)) * (std::abs(printed_c) / std::abs(raw_c));
      const cd w2s = quad(2.135 + 0.0248, 2.135 * 0.0248, k, s) / quad(0.2847, 0.2, k, s) * quad(2.136, 4.7197, k, s) /
                     quad(0.36, 0.0529, k, s) * quad(0.0239, 6e-4, k, s) / quad(0.0753, 0.014, k, s);
      EXPECT_LT(std::abs(W4.eval(s)(0, 0) - W4s) / std::abs(W4s), 1e-11) << k << " " << w;
      EXPECT_LT(std::abs(w2.eval(s)(0, 0) - w2s) / std::abs(w2s), 1e-11) << k << " " << w;
    }
    EXPECT_NEAR(mag(W4, wc), std::abs(printed_c), 1e-12 * std::abs(printed_c));  // the level at the centre kept
    const double rW4 = width_3db(W4) / W4_width, rw2 = width_3db(w2) / w2_width;
    std::printf("bandwidth %.2f: 3 dB log-width of W4 x %.4f, of w2 x %.4f\n", k, rW4, rw2);
    // W4 (two resonances near w_c): k times as wide to 1.1 % (reached: 0.0012, 0.0034, 0.011 of k).
    EXPECT_NEAR(rW4, k, 0.025 * k) << k;
    // w2 (broad, its edges set by sections with fixed slopes): wider for k > 1, narrower for k < 1,
    // by less than k (reached: x 0.731, 1.317, 1.502 for k = 0.7, 1.5, 2).
    EXPECT_GT(rw2, std::min(k, 1.0) + 0.02) << k;
    EXPECT_LT(rw2, std::max(k, 1.0) - 0.02) << k;
  }
  // factor 1 is the printed weights, bit for bit, through design_weights too
  const auto a = design::design_weights(1.2, 0.26), b = design::design_weights(1.2, 0.26, 1.0, wc);
  EXPECT_EQ(a.w2.C, b.w2.C);
  EXPECT_EQ(a.w3.A, b.w3.A);
  EXPECT_EQ(a.W4.D, b.W4.D);
}

TEST(DesignPlant, MatchesBlockAlgebraAtRandomFrequencies) {
  const unsigned seed = 20261212;
  std::printf("[seed] %u\n", seed);
  std::mt19937 rng(seed);
  const int k = 4, m = 4;
  const auto b = random_blocks(rng, k, m);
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
    Eigen::VectorXcd ys_w2 = F.col(0) * W4;
    for (int i = 0; i < k; ++i) {
      const cd W2 = b.q2[static_cast<std::size_t>(i)] * w2;
      R.block(i, 0, 1, k) = W2 * MW.row(i);
      R(i, iw2) = W2 * ys_w2(i);
      R.block(i, iu, 1, m) = W2 * G.row(i);
    }
    for (int j = 0; j < m; ++j) R(k + j, iu + j) = b.q3[static_cast<std::size_t>(j)] * w3;
    R(k + m, iw2) = W4;
    R(k + m, iw3) = b.w5;
    R.block(k + m + 1, 0, k, k) = MW;
    R.block(k + m + 1, iw2, k, 1) = ys_w2;
    R.block(k + m + 1, iw4, k, k) = b.w6 * Eigen::MatrixXd::Identity(k, k);
    R.block(k + m + 1, iu, k, m) = G;
    EXPECT_LT((Ps - R).norm() / R.norm(), 1e-10) << "omega " << s.imag();  // reached: ~1e-15
  }
}

// The downstream objective (rule (e)): nf unmeasured rows join z1, fed by G_far and by the far
// outputs of F, weighted by q_far w2(s); no w1 or noise enters them and the measurements are the
// sensor-only plant's.
TEST(DesignPlant, FarRowsMatchBlockAlgebraAtRandomFrequencies) {
  const unsigned seed = 20261223;
  std::printf("[seed] %u\n", seed);
  std::mt19937 rng(seed);
  const int k = 3, m = 2, nf = 2;
  auto b = random_blocks(rng, k, m);
  b.F = random_stable(7, 1, k + nf, rng);
  b.G_far = random_stable(5, m, nf, rng);
  b.q_far = {0.7, 1.9};
  const auto P = design::generalized_plant(b);
  EXPECT_EQ(P.states(), 6 + 5 + 7 + 2 + (k + nf) * 3 + m * 2);
  EXPECT_EQ(P.inputs(), k + 1 + 1 + k + m);
  EXPECT_EQ(P.outputs(), k + nf + m + 1 + k);
  std::uniform_real_distribution<double> U(-2, 1);
  for (int t = 0; t < 5; ++t) {
    const cd s(0.0, std::pow(10.0, U(rng)));
    Eigen::MatrixXcd Ps = P.eval(s), G = b.G.eval(s), MW = b.Minv_W1.eval(s), F = b.F.eval(s), Gf = b.G_far.eval(s);
    const cd W4 = b.W4.eval(s)(0, 0), w2 = b.w2.eval(s)(0, 0), w3 = b.w3.eval(s)(0, 0);
    Eigen::MatrixXcd R = Eigen::MatrixXcd::Zero(P.outputs(), P.inputs());
    // inputs [w1 (k) | w2 | w3 | w4 (k) | u (m)], outputs [z1 (k + nf) | z2 (m) | y1 | y2 (k)]
    const int iw2 = k, iw3 = k + 1, iw4 = k + 2, iu = 2 * k + 2, oz2 = k + nf, oy1 = k + nf + m;
    const Eigen::VectorXcd f_w2 = F.col(0) * W4;
    for (int i = 0; i < k; ++i) {
      const cd W2 = b.q2[static_cast<std::size_t>(i)] * w2;
      R.block(i, 0, 1, k) = W2 * MW.row(i);
      R(i, iw2) = W2 * f_w2(i);
      R.block(i, iu, 1, m) = W2 * G.row(i);
    }
    for (int f = 0; f < nf; ++f) {
      const cd W2 = b.q_far[static_cast<std::size_t>(f)] * w2;
      R(k + f, iw2) = W2 * f_w2(k + f);
      R.block(k + f, iu, 1, m) = W2 * Gf.row(f);
    }
    for (int j = 0; j < m; ++j) R(oz2 + j, iu + j) = b.q3[static_cast<std::size_t>(j)] * w3;
    R(oy1, iw2) = W4;
    R(oy1, iw3) = b.w5;
    R.block(oy1 + 1, 0, k, k) = MW;
    R.block(oy1 + 1, iw2, k, 1) = f_w2.head(k);
    R.block(oy1 + 1, iw4, k, k) = b.w6 * Eigen::MatrixXd::Identity(k, k);
    R.block(oy1 + 1, iu, k, m) = G;
    EXPECT_LT((Ps - R).norm() / R.norm(), 1e-10) << "omega " << s.imag();  // reached: ~1e-15
  }
  // a disturbance model without the far outputs is refused
  b.F = random_stable(5, 1, k, rng);
  EXPECT_THROW(design::generalized_plant(b), std::invalid_argument);
}

TEST(DesignPlant, PhysicalUnitsKeepTheClosedLoop) {
  // The exported plant measures physical shear (design y times shear_scale), the exported
  // controller takes physical shear: lft of the pair is the design's closed loop.
  const unsigned seed = 20261215;
  std::printf("[seed] %u\n", seed);
  std::mt19937 rng(seed);
  const int k = 3, m = 2, nmeas = k + 1;
  const auto P = design::generalized_plant(random_blocks(rng, k, m));
  const StateSpace K = random_stable(4, nmeas, m, rng);
  const double s = 1e4;
  const auto cl = control::lft(P, K, nmeas, m);
  const auto Pp = design::to_physical_plant(P, nmeas, s);
  const auto Kp = design::to_physical_controller(K, s);
  const auto clp = control::lft(Pp, Kp, nmeas, m);
  for (double w : {1e-3, 0.1, 0.22, 3.0}) {
    const Eigen::MatrixXcd a = cl.eval({0.0, w}), b = clp.eval({0.0, w});
    EXPECT_LT((a - b).norm() / a.norm(), 1e-12) << w;  // reached: ~1e-16
  }
  // the measured outputs of the physical plant are shear_scale times the design's
  const Eigen::MatrixXcd g = P.eval({0.0, 0.2}), gp = Pp.eval({0.0, 0.2});
  EXPECT_LT((gp.bottomRows(nmeas) - s * g.bottomRows(nmeas)).norm() / (s * g.bottomRows(nmeas).norm()), 1e-14);
  EXPECT_LT((gp.topRows(P.outputs() - nmeas) - g.topRows(P.outputs() - nmeas)).norm(), 1e-14 * g.norm());
  const auto back = design::to_design_controller(Kp, s);
  EXPECT_LT((back.eval({0.0, 0.3}) - K.eval({0.0, 0.3})).norm(), 1e-14 * K.eval({0.0, 0.3}).norm());
}

TEST(DesignParameters, PerChannelValuesAndBadInput) {
  auto cfg = io::Config::from_string("[design]\npairs = 3\nsensors = 5\nrow_orders = 10\n[design.weights]\nq2 = 2.0\n"
                                     "control_penalty = [1e-4, 2e-4, 3e-4]\n");
  const auto p = design::read_design_parameters(cfg);
  EXPECT_EQ(p.row_orders, std::vector<int>(5, 10));
  EXPECT_EQ(p.q2, std::vector<double>(5, 2.0));
  EXPECT_EQ(p.control_penalty, (std::vector<double>{1e-4, 2e-4, 3e-4}));
  // automatic orders for a sensor count without the paper's list; "auto" penalty by default
  auto c2 = io::Config::from_string("[design]\nsensors = 3\n");
  const auto p2 = design::read_design_parameters(c2);
  EXPECT_TRUE(p2.row_orders.empty());
  EXPECT_TRUE(p2.control_penalty.empty());
  auto bad = [](const char* text, const char* needle) {
    auto c = io::Config::from_string(text);
    try {
      design::read_design_parameters(c);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  bad("[design]\npairs = 3\n[design.weights]\ncontrol_penalty = [1e-4, 2e-4]\n", "design.weights.control_penalty");
  bad("[design]\nsensors = 3\nrow_orders = [8, 10]\n", "design.row_orders");
  bad("[design]\ngamma_target = 1.2\n", "design.gamma_target");
  bad("[design.weights]\nq2 = -1.0\n", "design.weights.q2");
  // the downstream objective: points as lengths, whole multiples of 2 pi
  auto c3 = io::Config::from_string("[design]\nobjective = \"downstream\"\nobjective_points = [\"4pi\", \"30pi\"]\n");
  const auto p3 = design::read_design_parameters(c3);
  EXPECT_EQ(p3.objective, design::Objective::Downstream);
  EXPECT_EQ(p3.objective_points, (std::vector<double>{4 * M_PI, 30 * M_PI}));
  EXPECT_EQ(p2.objective, design::Objective::Sensors);
  EXPECT_EQ(p2.objective_points, (std::vector<double>{10 * M_PI, 20 * M_PI}));
  EXPECT_EQ(p2.objective_weight, 1.0);
  EXPECT_EQ(design::objective_name(design::parse_objective("downstream")), "downstream");
  bad("[design]\nobjective = \"far\"\n", "design.objective");
  bad("[design]\nobjective = \"downstream\"\nobjective_points = [\"3pi\"]\n", "design.objective_points");
  bad("[design]\nobjective_points = [\"ten pi\"]\n", "design.objective_points");
  bad("[design]\nobjective = \"downstream\"\nobjective_points = []\n", "design.objective_points");
  bad("[design]\nobjective_weight = 0.0\n", "design.objective_weight");
}

// downstream_check: a design that keeps the guarantee but amplifies the shear downstream of the
// last sensor somewhere in the growth band says where (every such point) and names the cause:
// pairs reaching past the last sensor, the sensor objective's blindness downstream, the downstream
// objective's weight. A fed-back sensor amplified is a warning only; the upstream sensor is not checked.
TEST(DesignWarnings, AmplificationDownstreamIsReportedWithItsCause) {
  design::DesignParameters p;  // the paper's geometry: sensors 2.3 pi .. 8.3 pi, pairs 0 .. 6 pi
  auto g = design::design_geometry(p);
  design::ClosedLoopAnalysis a;
  a.band = {0.17, 0.27, 0.22};
  a.downstream_x = g.sensors.back() + p.analysis_downstream;
  const auto probe = [](std::string name, double x, bool fed_back, double min, double omega) {
    design::ProbeReduction r;
    r.name = std::move(name), r.x = x, r.fed_back = fed_back, r.min_in_band = min, r.omega_of_min = omega;
    return r;
  };
  // the paper design's worst reductions in the band (design.json); the upstream sensor at 0.98
  const auto sensors = [&](double s1) {
    return std::vector<design::ProbeReduction>{probe("upstream sensor", -1.7 * M_PI, true, 0.98, 0.18),
                                               probe("sensor 1", 2.3 * M_PI, true, s1, 0.18),
                                               probe("sensor 4", 8.3 * M_PI, true, 8.1, 0.17)};
  };
  a.probes = sensors(3.6);
  a.probes.push_back(probe("last sensor + 20 pi", a.downstream_x, false, 6.9, 0.17));
  a.reduction_min = 6.9;
  auto c = design::downstream_check(a, g, p, M_PI);
  EXPECT_FALSE(c.amplifies);
  EXPECT_TRUE(c.messages.empty());

  // 6 pairs with 4 sensors (examples/study_configurations.toml): far probe 0.0842 at 0.232
  a.probes.back().min_in_band = a.reduction_min = 0.0842, a.probes.back().omega_of_min = 0.232;
  p.pairs = 6;
  g = design::design_geometry(p);
  c = design::downstream_check(a, g, p, M_PI);
  EXPECT_TRUE(c.amplifies);
  auto w = c.messages;
  ASSERT_EQ(w.size(), 1u);
  std::printf("warning: %s\n", w[0].c_str());
  EXPECT_NE(w[0].find("downstream of the last sensor in the growth band [0.17, 0.27]: at last sensor + 20 pi (x - x0 = 28.3 pi) 11.9-fold at "
                      "omega = 0.232 (reduction factor 0.0842)"),
            std::string::npos) << w[0];  // 1 / 0.0842
  EXPECT_NE(w[0].find("2 of the 6 pairs reach past the last sensor"), std::string::npos) << w[0];  // x0 8 pi, 10 pi
  EXPECT_EQ(w[0].find("upstream"), std::string::npos) << w[0];  // 0.98 there, but upstream of every pair

  // 3 sensors: the last pair (x0 = 6 pi, panels to 7 pi) reaches past the last sensor (6.3 pi);
  // the far point listed without a probe there (design.analysis.probes = [])
  p.pairs = 4, p.sensors = 3;
  g = design::design_geometry(p);
  a.downstream_x = g.sensors.back() + p.analysis_downstream;
  a.probes = sensors(3.6);
  a.probes.pop_back();  // no sensor 4
  a.reduction_min = 0.4, a.reduction_min_omega = 0.25;
  c = design::downstream_check(a, g, p, M_PI);
  w = c.messages;
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("at last sensor + 20 pi (x - x0 = 26.3 pi) 2.5-fold at omega = 0.25"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("1 of the 4 pairs reaches past the last sensor (x - x0 = 6.3 pi; a pair's panels end 1 pi after"),
            std::string::npos) << w[0];
  // the paper's geometry: the general cause; and with the downstream objective, its weight
  p.sensors = 4;
  g = design::design_geometry(p);
  a.downstream_x = g.sensors.back() + p.analysis_downstream;
  c = design::downstream_check(a, g, p, M_PI);
  w = c.messages;
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("the objective weighs the shear at the sensors only (Fig. 7)"), std::string::npos) << w[0];
  p.objective = design::Objective::Downstream;
  c = design::downstream_check(a, g, p, M_PI);
  w = c.messages;
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("a larger design.objective_weight"), std::string::npos) << w[0];

  // fed-back sensors amplified, the far field reduced (sensor 1 at 0.814 with 6 pairs and the
  // downstream objective, examples/study_configurations.toml): a warning that lists them, no failure
  a.reduction_min = 6.9;
  a.probes = sensors(0.814);
  a.probes[2].min_in_band = 0.968;
  a.probes.push_back(probe("last sensor + 20 pi", a.downstream_x, false, 11.0, 0.17));
  c = design::downstream_check(a, g, p, M_PI);
  EXPECT_FALSE(c.amplifies);
  w = c.messages;
  ASSERT_EQ(w.size(), 1u);
  std::printf("warning: %s\n", w[0].c_str());
  EXPECT_NE(w[0].find("at a fed-back sensor in the growth band [0.17, 0.27]: at sensor 1 (x - x0 = 2.3 pi) 1.23-fold "
                      "at omega = 0.18 (reduction factor 0.814), sensor 4 (x - x0 = 8.3 pi) 1.03-fold"),
            std::string::npos) << w[0];
  EXPECT_NE(w[0].find("downstream of the last sensor the shear is reduced throughout the band"), std::string::npos) << w[0];
  // both: the far field first (the failure), then the sensors
  a.probes.back().min_in_band = 0.5;
  c = design::downstream_check(a, g, p, M_PI);
  EXPECT_TRUE(c.amplifies);
  ASSERT_EQ(c.messages.size(), 2u);
  EXPECT_NE(c.messages[0].find("downstream of the last sensor in the growth band"), std::string::npos) << c.messages[0];
  EXPECT_NE(c.messages[1].find("at a fed-back sensor"), std::string::npos) << c.messages[1];
  EXPECT_EQ(c.messages[1].find("reduced throughout the band"), std::string::npos) << c.messages[1];
}

// unconverged_fits: an unconverged row fit is called harmless only when Theorem 1 holds on the
// data; design.json's "fit" entries say so.
TEST(DesignFits, UnconvergedRowsAreHarmlessOnlyUnderTheorem1) {
  design::RowFits fits;
  fits.error_band_lo = 0.1;
  fits.error_band_hi = 0.3;
  fits.orders = {8, 8, 8};
  fits.fit.rows.resize(3);
  for (auto& r : fits.fit.rows) {
    r.converged = true;
    r.omega = {0.2};
    r.data = Eigen::MatrixXcd::Constant(1, 1, 1.0);
    r.fitted = Eigen::MatrixXcd::Constant(1, 1, 1.03);
  }
  fits.fit.rows[2].converged = false;
  fits.fit.rows[2].fitted(0, 0) = 1.12;
  design::UncertaintyModel u;
  u.validation.all_consistent = true;
  u.validation.worst_norm_ratio = 0.99999;
  u.frequencies = 320;
  auto f = design::unconverged_fits(fits, u);
  EXPECT_EQ(f.rows, std::vector<int>({3}));
  EXPECT_TRUE(f.covered);
  EXPECT_EQ(f.frequencies, 320u);
  EXPECT_NEAR(f.worst_error, 0.12, 1e-15);  // the unconverged row's error only (the others have 0.03); reached 1.1e-16
  // design.json's "fit" entries, as written from the typed result
  design::DesignResult r;
  r.fits = fits;
  r.penalty.given = true;
  r.penalty.uncertainty = u;
  r.disturbance.fit = fits.fit.rows[0];
  r.disturbance.fit_lo = 0.1;
  r.disturbance.fit_hi = 0.3;
  io::Json j = design::design_report(r)["fit"];
  std::printf("%s\n", j.dump().c_str());
  EXPECT_EQ(j["unconverged_rows"], io::Json::array({3}));
  EXPECT_TRUE(j["unconverged_covered_by_theorem_1"].get<bool>());
  EXPECT_NE(j["unconverged_note"].get<std::string>().find("0.12) are harmless"), std::string::npos);
  EXPECT_NE(j["unconverged_note"].get<std::string>().find("every one of the 320 validation frequencies"), std::string::npos);
  u.validation.all_consistent = false;
  EXPECT_FALSE(design::unconverged_fits(fits, u).covered);
  r.penalty.uncertainty = u;
  j = design::design_report(r)["fit"];
  EXPECT_NE(j["unconverged_note"].get<std::string>().find("not covered"), std::string::npos);
  fits.fit.rows[2].converged = true;
  EXPECT_TRUE(design::unconverged_fits(fits, u).rows.empty());
}

namespace {

// Every 4th of the paper's frequencies (80), as the pipeline's robustness tests.
std::vector<double> every_4th_frequency() {
  const auto all = channel::paper_frequencies();
  std::vector<double> w;
  for (std::size_t i = 0; i < all.size(); i += 4) w.push_back(all[i]);
  return w;
}

}  // namespace

// The downstream objective on the paper's geometry (80 frequencies, the control penalty of rule (b)
// on the paper configuration given, no reduction, one far point 10 pi past the last sensor, where
// the analysis measures the reduction): the far row of the design plant is the channel's
// far-point response through the fit and the extended cascade of eq. (26), the guarantee holds,
// and the shear at the far point is reduced at least as much over the growth band as by the
// sensors-only design of the same configuration.
// The disturbance model F(s) of eq. (26) at a spacing that is not a whole number of F_2pi stages
// (1.5 pi, examples/study_configurations.toml): against a second method, the data of the wave over
// each whole distance from the upstream sensor (G(x + d_i) / G(x) far downstream, where the TS
// wave alone is left, with d_i = 4 pi + 1.5 pi (i - 1)), not the product of fitted stages. The
// paper's reading, F_2pi stages only, misplaces the phase by 0.5 pi alpha per sensor there; and at
// the paper's geometry the chain is the F_2pi cascade itself.
TEST(DesignDisturbance, ChainHasTheWavesPhaseAtEverySensor) {
  channel::ModelParameters chan;
  design::DesignParameters p;
  p.sensor_spacing = p.pair_spacing = 1.5 * M_PI;
  const auto omega = every_4th_frequency();
  const auto data = design::channel_data(chan, p, omega, false);
  const auto d = design::disturbance_model(data.pair, p, omega);
  ASSERT_EQ(d.other_stages.size(), 1u);
  EXPECT_NEAR(d.other_stages[0].distance, 1.5 * M_PI, 1e-12);
  const double x = d.x;
  double worst = 0, worst_f2pi_only = 0;
  for (std::size_t q = 0; q < omega.size(); ++q) {
    if (omega[q] < d.band_lo || omega[q] > d.band_hi) continue;
    const auto F = d.F.eval({0.0, omega[q]});
    const auto f2 = d.fit.model.eval({0.0, omega[q]})(0, 0);
    for (int i = 0; i < p.sensors; ++i) {
      const std::complex<double> wave =
          data.pair.at(static_cast<int>(q), x + 4 * M_PI + 1.5 * M_PI * i) / data.pair.at(static_cast<int>(q), x);
      worst = std::max(worst, std::abs(F(i, 0) / wave - 1.0));
      worst_f2pi_only = std::max(worst_f2pi_only, std::abs(std::pow(f2, 2 + i) / wave - 1.0));
    }
  }
  std::printf("1.5 pi spacing, growth band: F(s) against the wave's data, worst relative error %.3g; F_2pi stages "
              "only %.3g; F_1.5pi fit error %.3g\n",
              worst, worst_f2pi_only, d.other_stages[0].fit.relative_error_in(d.fit_lo, d.fit_hi));
  EXPECT_LT(worst, 0.02);           // reached: 6.0e-3
  EXPECT_GT(worst_f2pi_only, 0.5);  // the phase misplaced

  design::DesignParameters paper;  // 4 pi and 2 pi: F_2pi stages only, row i = F_2pi^(i + 1)
  const auto dp = design::disturbance_model(data.pair, paper, omega);
  EXPECT_TRUE(dp.other_stages.empty());
  double err = 0;
  for (double w : {0.17, 0.22, 0.27}) {
    const auto F = dp.F.eval({0.0, w});
    const auto f2 = dp.fit.model.eval({0.0, w})(0, 0);
    for (int i = 0; i < paper.sensors; ++i) err = std::max(err, std::abs(F(i, 0) - std::pow(f2, 2 + i)));
  }
  EXPECT_LT(err, 1e-12);
}

TEST(DesignObjective, DownstreamRowsAreTheFarPointResponses) {
  channel::ModelParameters chan;
  design::DesignParameters p;
  p.control_penalty = {5.623413251903491e-05};  // rule (b)'s c on the paper configuration (design.json)
  p.rho_tolerance = 0.05;
  p.reduced_orders = {};
  p.smallest_order = false;
  p.paper_weights_check = false;
  p.objective_points = {10 * M_PI};
  p.analysis_downstream = 10 * M_PI;
  const auto omega = every_4th_frequency();
  const auto sensors = design::run_design(chan, p, omega, false);
  p.objective = design::Objective::Downstream;
  const auto down = design::run_design(chan, p, omega, false);
  ASSERT_TRUE(sensors.guaranteed) << sensors.status;
  ASSERT_TRUE(down.guaranteed) << down.status;
  const io::Json Js = design::design_report(sensors), Jd = design::design_report(down);
  const int k = p.sensors, m = p.pairs, nf = 1, nmeas = k + 1;
  const auto& obj = Jd["objective"];
  std::printf("%s\n", obj.dump(1).c_str());
  EXPECT_EQ(Js["objective"]["z1_rows"].get<int>(), k);
  EXPECT_EQ(obj["z1_rows"].get<int>(), k + nf);
  EXPECT_EQ(down.plant.outputs(), k + nf + m + nmeas);
  EXPECT_EQ(sensors.plant.outputs(), k + m + nmeas);
  EXPECT_EQ(down.plant.inputs(), sensors.plant.inputs());

  // The far rows z1_f <- u, divided by q_f w2, against the channel's response at x_k + d_f
  // (design units), with the error of the fit (relative_error_in over the error band).
  const auto data = design::channel_data(chan, p, omega, false);
  const double s = down.shear_scale, rho = Jd["synthesis"]["rho"].get<double>();
  const int iw2 = k, iu = down.plant.inputs() - m;
  const double last = data.geometry.sensors.back();
  for (int f = 0; f < nf; ++f) {
    const auto& pt = obj["points"][static_cast<std::size_t>(f)];
    const double d = pt["distance_past_last_sensor"].get<double>(), q = pt["q"].get<double>();
    const int stages = pt["F2pi_stages_past_upstream_sensor"].get<int>();
    EXPECT_NEAR(d, 10 * M_PI * (f + 1), 1e-12);
    EXPECT_EQ(stages, 1 + k + 5 * (f + 1));
    double num2 = 0, den2 = 0, dist_err = 0;
    for (std::size_t i = 0; i < omega.size(); ++i) {
      const cd jw(0.0, omega[i]);
      const Eigen::MatrixXcd P = down.plant.eval(jw);
      const cd w2 = down.weights.w2.eval(jw)(0, 0), W4 = down.weights.W4.eval(jw)(0, 0);
      // disturbance row: q_f w2 F_f rho W4 with F_f = F_2pi^stages (the fitted F_2pi)
      const cd Ff = std::pow(down.disturbance.fit.model.eval(jw)(0, 0), stages);
      if (omega[i] >= down.analysis.band.lo &&
          omega[i] <= down.analysis.band.hi)  // where |F_2pi| > 1
        dist_err = std::max(dist_err, std::abs(P(k + f, iw2) / (q * w2 * rho * W4) - Ff) / std::abs(Ff));
      if (omega[i] < p.error_band_lo || omega[i] > p.error_band_hi) continue;
      for (int j = 0; j < m; ++j) {
        const cd g = data.pair.at(static_cast<int>(i), last + d - data.geometry.pairs[static_cast<std::size_t>(j)]) / s;
        num2 += std::norm(P(k + f, iu + j) / (q * w2) - g);
        den2 += std::norm(g);
      }
    }
    const double err = std::sqrt(num2 / den2), reported = pt["fit_relative_error_in_band"].get<double>();
    std::printf("far point %d: fit error in band %.6g (reported %.6g), disturbance row error in the growth band %.3g\n", f + 1, err,
                reported, dist_err);
    EXPECT_NEAR(err, reported, 1e-6 * reported);  // the same quantity recomputed from the plant: reached ~1e-12
    EXPECT_LT(err, 0.1);                          // reached: 0.0175 (order 18, the automatic rule's 0.03 met)
    EXPECT_LT(dist_err, 2e-13);                   // reached: 1.6e-14
    // rule (e): q_f = q2_k ||G_k(j w_c)|| / ||G_f(j w_c)|| of the fitted rows (objective_weight 1)
    const double wc = obj["growth_band_centre"].get<double>();
    const Eigen::MatrixXcd Pc = down.plant.eval({0.0, wc});
    const double gk = down.fits.fit.model.eval({0.0, wc}).row(k - 1).norm();
    const double gf = (Pc.block(k + f, iu, 1, m) / (q * down.weights.w2.eval({0.0, wc})(0, 0))).norm();
    EXPECT_NEAR(q, gk / gf, 1e-9 * q);  // reached: ~1e-15
  }
  // the measurements and the robust-stability channel are the sensor rows' (model set (22) unchanged)
  EXPECT_EQ(Jd["weights"]["q1"], Js["weights"]["q1"]);

  const auto& a_s = Js["closed_loop_analysis"];
  const auto& a_d = Jd["closed_loop_analysis"];
  const double min_s = a_s["reduction_factor_min_in_growth_band"].get<double>();
  const double min_d = a_d["reduction_factor_min_in_growth_band"].get<double>();
  std::printf("gamma %.6f / %.6f, rho %.5g / %.5g, reduction at 0.22 %.4g / %.4g, min in band %.4g / %.4g\n",
              Js["synthesis"]["gamma"].get<double>(), Jd["synthesis"]["gamma"].get<double>(),
              Js["synthesis"]["rho"].get<double>(), rho, a_s["reduction_factor_at_0.22"].get<double>(),
              a_d["reduction_factor_at_0.22"].get<double>(), min_s, min_d);
  EXPECT_GE(min_d, min_s);  // measured: 9.34 (downstream) against 5.69 (sensors); at 0.22: 51.4 against 44.2
}

// Bode's gain-phase relation (design::minimum_phase) against a known minimum-phase function,
// H(s) = (s + 0.5) / ((s + 1)(s^2 + 0.4 s + 4)), its magnitude on [1e-3, 1e5] (held outside),
// checked on [1e-2, 10]: holding |H| beyond b = 1e5 where it falls as 1/w^2 costs about
// 4 w / (pi b) there (1.3e-4 at w = 10; 0.13 at w = 100 with b = 1e3, measured).
TEST(DesignResidual, MinimumPhaseOfAKnownFunction) {
  auto H = [](double w) {
    const std::complex<double> s(0.0, w);
    return (s + 0.5) / ((s + 1.0) * (s * s + 0.4 * s + 4.0));
  };
  std::vector<double> w, mag;
  for (int i = 0; i <= 1600; ++i) w.push_back(std::pow(10.0, -3.0 + 8.0 * i / 1600)), mag.push_back(std::abs(H(w.back())));
  const auto phi = design::minimum_phase(w, mag);
  double err = 0;
  for (std::size_t i = 200; i <= 800; ++i) {  // [1e-2, 10]
    double d = phi[i] - std::arg(H(w[i]));
    d = std::remainder(d, 2 * M_PI);
    err = std::max(err, std::abs(d));
  }
  std::printf("minimum_phase: max |phase error| on [1e-2, 10] = %.2e rad\n", err);
  EXPECT_LT(err, 5e-3);  // reached: 8.6e-4 (the held ends, the trapezoidal rule; 1.3e-2 with a resonance 10x sharper)
  EXPECT_THROW(design::minimum_phase({0.1, 0.1}, {1.0, 1.0}), InputError);
  EXPECT_THROW(design::minimum_phase({0.1, 0.2}, {1.0, 0.0}), InputError);
}

// The block-design step on a known residual spectrum: a closedloop.h5 whose T = Zc / Zu is a known
// transfer function with a pole in the right half-plane (a zero of Zu), the same at every x. The
// weight is stable, its magnitude is |T| / (max |T| over the growth band), and the fitting range is
// the whole file (T does not change with x).
TEST(DesignResidual, ShapesTheDisturbanceByAKnownResidual) {
  auto T = [](double w) {
    const std::complex<double> s(0.0, w);
    // a notch at 0.22 (|T| = 0.02 there), 1 far from it, times (s + 0.05) / (s - 0.05): all-pass, unstable
    return (s * s + 0.0088 * s + 0.0484) / (s * s + 0.44 * s + 0.0484) * (s + 0.05) / (s - 0.05);
  };
  const auto dir = std::filesystem::temp_directory_path() / "hinflow_design_test_residual";
  std::filesystem::create_directories(dir);
  const std::string file = (dir / "closedloop.h5").string();
  std::vector<double> omega, x;
  for (int q = 0; q <= 100; ++q) omega.push_back(0.1 + 0.0025 * q);
  for (int i = 0; i <= 60; ++i) x.push_back(i * M_PI / 2);
  Eigen::MatrixXcd zu(omega.size(), x.size()), zc(omega.size(), x.size());
  for (std::size_t q = 0; q < omega.size(); ++q)
    for (std::size_t i = 0; i < x.size(); ++i) {
      zu(long(q), long(i)) = std::polar(1.0 + 0.01 * double(i), -omega[q] * 4.0 * x[i]);
      zc(long(q), long(i)) = zu(long(q), long(i)) * T(omega[q]);
    }
  {
    io::H5Writer h(file);
    h.write("omega", omega);
    h.write("x", x);
    h.write("Z_uncontrolled", zu);
    h.write("Z_controlled", zc);
    h.commit();
  }
  const design::GrowthBand band{0.17, 0.27, 0.22};
  const auto r = design::residual_spectrum(file, band, 8);
  double peak = 0;
  for (double w : omega)
    if (w >= band.lo && w <= band.hi) peak = std::max(peak, std::abs(T(w)));
  double err = 0;
  for (double w : omega) err = std::max(err, std::abs(std::abs(r.weight.eval({0.0, w})(0, 0)) - std::abs(T(w)) / peak));
  const double rmax = r.weight.A.eigenvalues().real().maxCoeff();
  std::printf("residual: peak %.6f (by hand %.6f) at %.4f, fit on [%.4f, %.4f], max ||W_r| - |T| / peak| = %.2e, "
              "largest pole real part %.3g\n", r.peak, peak, r.peak_omega, r.fit_lo, r.fit_hi, err, rmax);
  EXPECT_NEAR(r.peak, peak, 1e-14 * peak);  // the same samples (reached: equal)
  EXPECT_LT(r.x_variation, 1e-12);          // T is the same at every x (reached: 2e-16)
  EXPECT_DOUBLE_EQ(r.fit_lo, omega.front());
  EXPECT_DOUBLE_EQ(r.fit_hi, omega.back());
  EXPECT_LT(rmax, 0.0);                     // the weight is stable although T is not
  EXPECT_LT(err, 5e-3);                     // reached: 7.1e-4 (the held ends of the minimum-phase phase)
  EXPECT_NEAR(r.relative_error, err, 1e-12);
  // not a closed-loop analysis: the file is named
  {
    io::H5Writer h((dir / "other.h5").string());
    h.write("omega", omega);
    h.write("x", x);
    h.write("Z_uncontrolled", zu);
    h.write("Z_controlled", Eigen::MatrixXcd(zu.leftCols(3)));
    h.commit();
  }
  try {
    design::residual_spectrum((dir / "other.h5").string(), band, 8);
    ADD_FAILURE() << "a mis-sized Z_controlled was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("other.h5 is not a closed-loop analysis"), std::string::npos) << e.what();
  }
}
