// Interconnections checked against the algebra of the blocks' frequency responses at
// random complex frequencies (an independent computation: each block is evaluated on
// its own and combined with dense complex matrix algebra).
#include <gtest/gtest.h>

#include <complex>
#include <cstdio>
#include <random>

#include "hinflow/control/interconnect.hpp"
#include "hinflow/io/error.hpp"

using namespace hinflow::control;
using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using cd = std::complex<double>;

namespace {
unsigned long long seed_for(const char* name) {
  const unsigned long long s = std::hash<std::string>{}(name) % 1000003ULL;
  std::printf("[seed] %s: %llu\n", name, s);
  return s;
}
MatrixXd randn(int r, int c, std::mt19937_64& rng) {
  std::normal_distribution<double> N(0.0, 1.0);
  MatrixXd m(r, c);
  for (int j = 0; j < c; ++j)
    for (int i = 0; i < r; ++i) m(i, j) = N(rng);
  return m;
}
StateSpace rss(int n, int p, int m, std::mt19937_64& rng) {
  MatrixXd A = randn(n, n, rng) / std::sqrt(double(std::max(n, 1)));
  A.diagonal().array() -= 1.5;
  const MatrixXd D = randn(p, m, rng), C = randn(p, n, rng), B = randn(n, m, rng);  // fixed order (gcc's)
  return StateSpace(A, B, C, D);
}
std::vector<cd> test_points(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(-3.0, 3.0);
  std::vector<cd> s;
  for (int k = 0; k < 6; ++k) s.push_back({0.3 * U(rng), std::pow(10.0, U(rng) / 1.5)});
  return s;
}
double rel(const MatrixXcd& a, const MatrixXcd& b) { return (a - b).norm() / std::max(1.0, b.norm()); }
}  // namespace

TEST(Interconnect, SeriesParallelAppend) {
  std::mt19937_64 rng(seed_for("SeriesParallelAppend"));
  const StateSpace g1 = rss(5, 3, 2, rng), g2 = rss(4, 2, 3, rng), g3 = rss(3, 3, 2, rng);
  const StateSpace s = series(g1, g2), p = parallel(g1, g3), a = append(g1, g2);
  EXPECT_EQ(s.states(), 9);
  EXPECT_EQ(a.inputs(), 5);
  EXPECT_EQ(a.outputs(), 5);
  for (cd z : test_points(rng)) {
    EXPECT_LT(rel(s.eval(z), g2.eval(z) * g1.eval(z)), 5e-15);  // measured at most 5.1e-16
    EXPECT_LT(rel(p.eval(z), g1.eval(z) + g3.eval(z)), 2e-15);  // measured at most 2.1e-16
    MatrixXcd blk = MatrixXcd::Zero(5, 5);
    blk.topLeftCorner(3, 2) = g1.eval(z);
    blk.bottomRightCorner(2, 3) = g2.eval(z);
    EXPECT_LT(rel(a.eval(z), blk), 1e-15);  // measured at most 6.7e-17
  }
  EXPECT_THROW(series(g1, g1), hinflow::InputError);
}

TEST(Interconnect, FeedbackBothSigns) {
  std::mt19937_64 rng(seed_for("FeedbackBothSigns"));
  const StateSpace g = rss(6, 2, 3, rng), h = rss(3, 3, 2, rng);
  for (double sign : {-1.0, 1.0}) {
    const StateSpace cl = feedback(g, h, sign);
    for (cd z : test_points(rng)) {
      const MatrixXcd G = g.eval(z), H = h.eval(z);
      // y = G (r + sign H y)  =>  y = (I - sign G H)^{-1} G r
      const MatrixXcd ref = (MatrixXcd::Identity(2, 2) - sign * G * H).lu().solve(G);
      EXPECT_LT(rel(cl.eval(z), ref), 5e-14) << "sign " << sign;  // measured at most 4.8e-15
    }
  }
}

TEST(Interconnect, LowerLftWithFeedthrough) {
  std::mt19937_64 rng(seed_for("LowerLftWithFeedthrough"));
  const int nz = 3, nw = 4, ny = 2, nu = 2;
  const StateSpace p = rss(7, nz + ny, nw + nu, rng);  // D22 != 0
  const StateSpace k = rss(4, nu, ny, rng);
  const StateSpace cl = lft(p, k, ny, nu);
  EXPECT_EQ(cl.states(), 11);
  for (cd z : test_points(rng)) {
    const MatrixXcd P = p.eval(z), K = k.eval(z);
    const MatrixXcd P11 = P.topLeftCorner(nz, nw), P12 = P.topRightCorner(nz, nu), P21 = P.bottomLeftCorner(ny, nw),
                    P22 = P.bottomRightCorner(ny, nu);
    const MatrixXcd ref = P11 + P12 * K * (MatrixXcd::Identity(ny, ny) - P22 * K).lu().solve(P21);
    EXPECT_LT(rel(cl.eval(z), ref), 5e-15);  // measured at most 6.5e-16
  }
  EXPECT_THROW(lft(p, rss(2, nu + 1, ny, rng), ny, nu), hinflow::InputError);
}

TEST(Interconnect, MixedSensitivityPlantMatchesAugw) {
  std::mt19937_64 rng(seed_for("MixedSensitivityPlantMatchesAugw"));
  const StateSpace g = rss(4, 2, 2, rng), ws = rss(2, 2, 2, rng), wu = StateSpace::gain(0.1 * MatrixXd::Identity(2, 2)),
                   wt = rss(1, 1, 2, rng);
  const StateSpace p = mixed_sensitivity_plant(g, ws, wu, wt);
  ASSERT_EQ(p.inputs(), 4);
  ASSERT_EQ(p.outputs(), 2 + 2 + 1 + 2);
  for (cd z : test_points(rng)) {
    const MatrixXcd G = g.eval(z), WS = ws.eval(z), WU = wu.eval(z), WT = wt.eval(z);
    const MatrixXcd I = MatrixXcd::Identity(2, 2);
    MatrixXcd ref(7, 4);
    ref << WS, -WS * G, MatrixXcd::Zero(2, 2), WU, MatrixXcd::Zero(1, 2), WT * G, I, -G;
    EXPECT_LT(rel(p.eval(z), ref), 3e-15);  // measured at most 3.7e-16
  }
  // Without WT: outputs [WS e; WU u; e].
  const StateSpace p2 = mixed_sensitivity_plant(g, ws, wu, StateSpace{});
  EXPECT_EQ(p2.outputs(), 6);
}

TEST(Interconnect, MinrealRemovesHiddenStates) {
  std::mt19937_64 rng(seed_for("MinrealRemovesHiddenStates"));
  const StateSpace g = rss(4, 2, 2, rng);
  // Parallel with an unobservable copy (C = 0) and an uncontrollable copy (B = 0).
  StateSpace hidden1 = rss(3, 2, 2, rng), hidden2 = rss(2, 2, 2, rng);
  hidden1.C.setZero();
  hidden1.D.setZero();
  hidden2.B.setZero();
  hidden2.D.setZero();
  const StateSpace big = parallel(parallel(g, hidden1), hidden2);
  const StateSpace m = minreal(big);
  EXPECT_EQ(m.states(), 4);
  for (cd z : test_points(rng)) EXPECT_LT(rel(m.eval(z), g.eval(z)), 5e-15);  // measured at most 5.4e-16
}

TEST(Interconnect, PolesStabilityAndPbh) {
  MatrixXd A(3, 3);
  A << -1, 1, 0, 0, 2, 0, 0, 0, -3;
  const StateSpace g(A, MatrixXd::Identity(3, 1), MatrixXd::Identity(1, 3), MatrixXd::Zero(1, 1));
  EXPECT_FALSE(is_stable(g));
  EXPECT_NEAR(spectral_abscissa(g), 2.0, 1e-15);  // measured 0 (exact)
  // B = e1 reaches the unstable mode 2 through A(0,1)? No: x2' = 2 x2 is driven only
  // by column 2 of B. So (A, e1) is not stabilisable; (A, e2) is.
  EXPECT_FALSE(is_stabilizable(A, MatrixXd::Identity(3, 1)));
  MatrixXd b2 = MatrixXd::Zero(3, 1);
  b2(1) = 1.0;
  EXPECT_TRUE(is_stabilizable(A, b2));
  // C = e1' sees x2 through A(0,1): detectable; C = e3' is not.
  EXPECT_TRUE(is_detectable(MatrixXd::Identity(1, 3), A));
  MatrixXd c3 = MatrixXd::Zero(1, 3);
  c3(2) = 1.0;
  EXPECT_FALSE(is_detectable(c3, A));
}
