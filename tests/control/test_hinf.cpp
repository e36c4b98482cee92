// H-infinity synthesis: known answers (published problems), verification of every
// accepted gamma on random plants, and the assumption checks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "hinflow/control/hinf.hpp"
#include "hinflow/control/interconnect.hpp"
#include "hinflow/control/norms.hpp"
#include "hinflow/control/random.hpp"
#include "hinflow/io/error.hpp"

using namespace hinflow::control;
using Eigen::MatrixXd;

namespace {
MatrixXd rows(std::initializer_list<std::initializer_list<double>> v) {
  MatrixXd m(v.size(), v.begin()->size());
  int i = 0;
  for (const auto& r : v) {
    int j = 0;
    for (double x : r) m(i, j++) = x;
    ++i;
  }
  return m;
}
std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const hinflow::InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}
}  // namespace

// REFERENCES.md, "H-infinity synthesis known answers": the MIT mixed-sensitivity example
// G = 200/(0.025 s^3 + 1.0025 s^2 + 10.1 s + 1), W_S = (s/1.5 + 10)/(s + 1e-3),
// W_U = 0.1, no W_T (augw form); optimal gamma 0.923430 +- 1e-3.
TEST(Hinf, MitMixedSensitivityKnownAnswer) {
  // G in controllable canonical form: s^3 + 40.1 s^2 + 404 s + 40, numerator 8000.
  const StateSpace g(rows({{0, 1, 0}, {0, 0, 1}, {-40.0, -404.0, -40.1}}), rows({{0}, {0}, {1}}),
                     rows({{8000.0, 0, 0}}), rows({{0}}));
  // W_S = 1/1.5 + (10 - 1e-3/1.5)/(s + 1e-3).
  const StateSpace ws(rows({{-1e-3}}), rows({{1}}), rows({{10.0 - 1e-3 / 1.5}}), rows({{1.0 / 1.5}}));
  const StateSpace wu = StateSpace::gain(rows({{0.1}}));
  const StateSpace p = mixed_sensitivity_plant(g, ws, wu, StateSpace{});
  ASSERT_EQ(p.states(), 4);
  HinfOptions o;
  o.gamma_tolerance = 1e-5;
  const HinfResult r = hinf_synthesis(p, 1, 1, o);
  std::printf("MIT example: gamma = %.6f (rejected %.6f), ||Tzw|| = %.6f, %d SB10FD calls\n", r.gamma, r.gamma_lower,
              r.closed_loop_norm, r.iterations);
  // REFERENCES.md: 0.92342 (five decimals, rounding 5e-6); the bisection stops within 1e-5 (relative)
  // above the optimum. Measured 0.923419 (1e-6 from the reference).
  EXPECT_NEAR(r.gamma, 0.92342, 1.5e-5);
  EXPECT_TRUE(r.closed_loop_stable);
  EXPECT_LE(r.closed_loop_norm, r.gamma * (1 + 1e-6));
  // Independent closed loop: rebuild F_l(P, K) and evaluate with the Eigen
  // Hamiltonian iteration (attained gains). Near the optimum the central controller
  // has a pole near -4e6 next to the weight pole at -1e-3, a stiff loop on which AB13DD
  // over-estimates slightly (its peak at w = 0 is not attained by sigma_max(G(0))).
  const auto b = linf_norm_bisection(lft(p, r.controller, 1, 1), 1e-9);
  std::printf("  independent closed-loop norm %.8f (AB13DD %.8f, relative difference %.1e)\n", b.norm,
              r.closed_loop_norm, std::abs(b.norm - r.closed_loop_norm) / r.closed_loop_norm);
  EXPECT_LE(b.norm, r.gamma * (1 + 1e-6));
  EXPECT_NEAR(b.norm, r.closed_loop_norm, 3e-7 * r.closed_loop_norm);  // measured 2.9e-8 (relative)
}

// SLICOT SB10FD example (SLICOT Library documentation of SB10FD, example program data;
// the same numbers appear in examples/data/SB10FD.dat of the SLICOT reference):
// N = 6, M = 5, NP = 5, NCON = 2, NMEAS = 2, GAMMA = 15. Published test input;
// REFERENCES.md: optimal gamma 10.18426, closed-loop H-infinity norm 13.3242 at gamma 15.
StateSpace sb10fd_example_plant() {
  const MatrixXd A = rows({{-1.0, 0.0, 4.0, 5.0, -3.0, -2.0},
                           {-2.0, 4.0, -7.0, -2.0, 0.0, 3.0},
                           {-6.0, 9.0, -5.0, 0.0, 2.0, -1.0},
                           {-8.0, 4.0, 7.0, -1.0, -3.0, 0.0},
                           {2.0, 5.0, 8.0, -9.0, 1.0, -4.0},
                           {3.0, -5.0, 8.0, 0.0, 2.0, -6.0}});
  const MatrixXd B = rows({{-3.0, -4.0, -2.0, 1.0, 0.0},
                           {2.0, 0.0, 1.0, -5.0, 2.0},
                           {-5.0, -7.0, 0.0, 7.0, -2.0},
                           {4.0, -6.0, 1.0, 1.0, -2.0},
                           {-3.0, 9.0, -8.0, 0.0, 5.0},
                           {1.0, -2.0, 3.0, -6.0, -2.0}});
  const MatrixXd C = rows({{1.0, -1.0, 2.0, -4.0, 0.0, -3.0},
                           {-3.0, 0.0, 5.0, -1.0, 1.0, 1.0},
                           {-7.0, 5.0, 0.0, -8.0, 2.0, -2.0},
                           {9.0, -3.0, 4.0, 0.0, 3.0, 7.0},
                           {0.0, 1.0, -2.0, 1.0, -6.0, -2.0}});
  const MatrixXd D = rows({{1.0, -2.0, -3.0, 0.0, 0.0},
                           {0.0, 4.0, 0.0, 1.0, 0.0},
                           {5.0, -3.0, -4.0, 0.0, 1.0},
                           {0.0, 1.0, 0.0, 1.0, -3.0},
                           {0.0, 0.0, 1.0, 7.0, 1.0}});
  return StateSpace(A, B, C, D);
}

TEST(Hinf, Sb10fdExampleAtGamma15) {
  const StateSpace p = sb10fd_example_plant();
  const HinfAttempt a = hinf_controller(p, 2, 2, 15.0);
  ASSERT_TRUE(a.feasible) << a.reason;
  std::printf("SB10FD example at gamma 15: ||Tzw|| = %.6f\n", a.closed_loop_norm);
  EXPECT_NEAR(a.closed_loop_norm, 13.3242, 5e-5);  // the reference's rounding; measured 3.5e-6
  EXPECT_LT(a.closed_loop_abscissa, 0.0);
}

TEST(Hinf, Sb10fdExampleOptimalGamma) {
  const StateSpace p = sb10fd_example_plant();
  HinfOptions o;
  o.gamma_tolerance = 1e-6;
  const HinfResult r = hinf_synthesis(p, 2, 2, o);
  std::printf("SB10FD example: gamma = %.7f (rejected %.7f), ||Tzw|| = %.7f, %d SB10FD calls\n", r.gamma,
              r.gamma_lower, r.closed_loop_norm, r.iterations);
  EXPECT_NEAR(r.gamma, 10.18426, 2e-5);  // reference rounding 5e-6 + bisection 1e-6 relative; measured 2.7e-6
  EXPECT_TRUE(r.closed_loop_stable);
  EXPECT_LE(r.closed_loop_norm, r.gamma * (1 + 1e-6));
}

TEST(Hinf, RandomPlantsVerifiedAndTight) {
  const unsigned long long seed = 2004;
  std::printf("[seed] RandomPlantsVerifiedAndTight: %llu\n", seed);
  std::mt19937_64 rng(seed);
  const double tol = 1e-4;
  for (int trial = 0; trial < 4; ++trial) {
    const int n = 6 + 3 * trial, nw = 3 + trial % 2, nz = 3, nu = 2, ny = 2;
    MatrixXd A = randn(n, n, rng) / std::sqrt(double(n));
    A.diagonal().array() -= 0.3;  // a few unstable poles remain likely
    MatrixXd B(n, nw + nu), C(nz + ny, n), D = MatrixXd::Zero(nz + ny, nw + nu);
    B << randn(n, nw, rng), randn(n, nu, rng);
    C << randn(nz, n, rng), randn(ny, n, rng);
    D.topRightCorner(nz, nu) = randn(nz, nu, rng);    // general (non-normalised) D12
    D.bottomLeftCorner(ny, nw) = randn(ny, nw, rng);  // general D21
    D.topLeftCorner(nz, nw) = 0.2 * randn(nz, nw, rng);
    D.bottomRightCorner(ny, nu) = 0.1 * randn(ny, nu, rng);  // D22 != 0
    const StateSpace p(A, B, C, D);
    HinfOptions o;
    o.gamma_tolerance = tol;
    const HinfResult r = hinf_synthesis(p, ny, nu, o);
    const auto b = linf_norm_bisection(r.closed_loop, 1e-9);
    std::printf("  trial %d n=%d: open-loop max Re %.3f, gamma %.6f, rejected %.6f, ||Tzw|| %.6f (bisection %.6f), "
                "%d calls\n",
                trial, n, spectral_abscissa(p), r.gamma, r.gamma_lower, r.closed_loop_norm, b.norm, r.iterations);
    EXPECT_TRUE(r.closed_loop_stable);
    EXPECT_LT(spectral_abscissa(r.closed_loop), 0.0);
    EXPECT_LE(b.norm, r.gamma * (1 + 1e-6));
    EXPECT_LE(r.gamma / r.gamma_lower - 1.0, tol * (1 + 1e-12));
    const HinfAttempt below = hinf_controller(p, ny, nu, r.gamma * (1 - 2 * tol));
    EXPECT_FALSE(below.feasible) << "a verified controller exists below the reported optimum, trial " << trial;
    std::printf("    at gamma(1-2 tol): %s\n", below.reason.c_str());
  }
}

TEST(Hinf, AssumptionViolationsAreInputErrors) {
  // Oscillator plant: x' = A x + B1 w + B2 u, z = C1 x + D12 u, y = C2 x + D21 w.
  const MatrixXd A = rows({{0, 1}, {-1, 0}});
  auto make = [&](MatrixXd B1, MatrixXd B2, MatrixXd C1, MatrixXd C2, MatrixXd D12, MatrixXd D21) {
    MatrixXd B(2, B1.cols() + B2.cols());
    B << B1, B2;
    MatrixXd C(C1.rows() + C2.rows(), 2);
    C << C1, C2;
    MatrixXd D = MatrixXd::Zero(C.rows(), B.cols());
    D.topRightCorner(D12.rows(), D12.cols()) = D12;
    D.bottomLeftCorner(D21.rows(), D21.cols()) = D21;
    return StateSpace(A, B, C, D);
  };
  const MatrixXd B1 = rows({{1, 0}, {0, 0}}), B2 = rows({{0}, {1}}), C1 = rows({{1, 0}, {0, 0}}),
                 C2 = rows({{1, 0}}), D12 = rows({{0}, {1}}), D21 = rows({{0, 1}});
  // A good plant first.
  EXPECT_NO_THROW(check_hinf_assumptions(make(B1, B2, C1, C2, D12, D21), 1, 1));
  EXPECT_NE(message_of([&] { check_hinf_assumptions(make(B1, B2, C1, C2, rows({{0}, {0}}), D21), 1, 1); })
                .find("D12 does not have full column rank"),
            std::string::npos);
  EXPECT_NE(message_of([&] { check_hinf_assumptions(make(B1, B2, C1, C2, D12, rows({{0, 0}})), 1, 1); })
                .find("D21 does not have full row rank"),
            std::string::npos);
  EXPECT_NE(message_of([&] { check_hinf_assumptions(make(B1, rows({{0}, {0}}), C1, C2, D12, D21), 1, 1); })
                .find("(A, B2) is not stabilisable"),
            std::string::npos);
  EXPECT_NE(message_of([&] { check_hinf_assumptions(make(B1, B2, C1, rows({{0, 0}}), D12, D21), 1, 1); })
                .find("(C2, A) is not detectable"),
            std::string::npos);
  // C1 = 0: z = [0; u], the oscillator modes +-j are zeros of (A, B2, C1, D12).
  EXPECT_NE(message_of([&] { check_hinf_assumptions(make(B1, B2, rows({{0, 0}, {0, 0}}), C2, D12, D21), 1, 1); })
                .find("(A, B2, C1, D12) has a zero on the imaginary axis"),
            std::string::npos);
  // B1 = 0: the same for (A, B1, C2, D21).
  EXPECT_NE(message_of([&] { check_hinf_assumptions(make(rows({{0, 0}, {0, 0}}), B2, C1, C2, D12, D21), 1, 1); })
                .find("(A, B1, C2, D21) has a zero on the imaginary axis"),
            std::string::npos);
  // gamma_max below the optimum: not an input error but a search that found nothing.
  HinfOptions o;
  o.gamma_max = 1e-3;
  try {
    hinf_synthesis(sb10fd_example_plant(), 2, 2, o);
    ADD_FAILURE() << "no NumericalError";
  } catch (const hinflow::NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("no stabilising controller for any gamma <= gamma_max"), std::string::npos);
  }
  // Sizes.
  EXPECT_THROW(hinf_synthesis(sb10fd_example_plant(), 0, 2), hinflow::InputError);
}

TEST(Hinf, DeferredNormCheckGivesTheSameVerifiedOptimum) {
  const StateSpace p = sb10fd_example_plant();
  HinfOptions strict, deferred;
  strict.gamma_tolerance = deferred.gamma_tolerance = 1e-5;
  deferred.defer_norm_check = true;
  const HinfResult a = hinf_synthesis(p, 2, 2, strict), b = hinf_synthesis(p, 2, 2, deferred);
  std::printf("SB10FD example: strict %.7f (%d SB10FD, %d AB13DD), deferred %.7f (%d SB10FD, %d AB13DD)\n", a.gamma,
              a.iterations, a.norm_evaluations, b.gamma, b.iterations, b.norm_evaluations);
  EXPECT_NEAR(b.gamma, a.gamma, 2e-5 * a.gamma);
  EXPECT_TRUE(b.closed_loop_stable);
  EXPECT_LE(b.closed_loop_norm, b.gamma * (1 + 1e-6));
  EXPECT_LE(linf_norm_bisection(lft(p, b.controller, 2, 2), 1e-9).norm, b.gamma * (1 + 1e-6));
  EXPECT_LT(b.norm_evaluations, a.norm_evaluations);
}
