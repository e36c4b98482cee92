// Filtered-x LMS against an independent reference: the Wiener (least-squares optimal) FIR filter
// of a synthetic two-output, two-error problem, computed directly from the normal equations; the
// plant is simulated here by direct convolution, not by the controller's state-space model. Also:
// ZOH discretisation against closed forms, divergence with a wrong-sign model and with a step above
// the stability bound (the tests can fail), feedback neutralisation, bit-identical restart.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "hinflow/control/fxlms.hpp"
#include "hinflow/io/error.hpp"

using namespace hinflow;
using namespace hinflow::control;

namespace {

constexpr int L = 2, M = 2, N = 16;

// FIR impulse responses h[j] (j = 0..K-1; h[0] must be 0: strictly causal) of the secondary path
// S_lm: a gain, a delay of 2-3 samples and a decaying tail.
std::vector<double> secondary_fir(int l, int m, double sign = 1) {
  std::vector<double> h(8, 0.0);
  const int d = 2 + (l + m) % 2;
  const double g = (l == m ? 1.0 : 0.4) * sign;
  for (int j = d; j < 8; ++j) h[std::size_t(j)] = g * std::pow(0.5, j - d);
  return h;
}

// The L x M FIR as a discrete state space: per input a shift register of its last K inputs.
DiscreteStateSpace fir_model(double sign) {
  const int K = 8, n = K * M;
  DiscreteStateSpace g;
  g.A = Eigen::MatrixXd::Zero(n, n);
  g.B = Eigen::MatrixXd::Zero(n, M);
  g.C = Eigen::MatrixXd::Zero(L, n);
  g.D = Eigen::MatrixXd::Zero(L, M);
  g.ts = 1;
  for (int m = 0; m < M; ++m) {
    g.B(m * K, m) = 1;  // x = [u(n-1) .. u(n-K)]
    for (int j = 1; j < K; ++j) g.A(m * K + j, m * K + j - 1) = 1;
    for (int l = 0; l < L; ++l) {
      const auto h = secondary_fir(l, m, sign);
      for (int j = 1; j < K; ++j) g.C(l, m * K + j - 1) = h[std::size_t(j)];
    }
  }
  return g;
}

double conv_at(const std::vector<double>& h, const std::vector<double>& s, long n) {
  double acc = 0;
  for (long j = 0; j < long(h.size()) && j <= n; ++j) acc += h[std::size_t(j)] * s[std::size_t(n - j)];
  return acc;
}

struct Problem {
  std::vector<double> r;                  // reference
  std::vector<std::vector<double>> d;     // disturbance at the errors
};

// Reference: white noise through r(n) = 0.5 r(n-1) + w(n); primary paths: FIRs at lags 6..11 of
// r, plus independent white noise (so that the Wiener minimum is not zero).
Problem make_problem(long samples, unsigned seed) {
  std::printf("seed = %u\n", seed);
  std::mt19937 gen(seed);
  std::normal_distribution<double> g;
  Problem p;
  p.r.resize(std::size_t(samples));
  double a = 0;
  for (long n = 0; n < samples; ++n) p.r[std::size_t(n)] = a = 0.5 * a + g(gen);
  p.d.assign(L, std::vector<double>(std::size_t(samples)));
  for (int l = 0; l < L; ++l) {
    std::vector<double> h(12, 0.0);
    for (int j = 6; j < 12; ++j) h[std::size_t(j)] = (l == 0 ? 1.0 : -0.7) * std::cos(0.6 * j + l);
    for (long n = 0; n < samples; ++n) p.d[std::size_t(l)][std::size_t(n)] = conv_at(h, p.r, n) + 0.05 * g(gen);
  }
  return p;
}

// Wiener FIR: min sum_{n,l} (d_l(n) + sum_{m,k} w_mk x_lm(n-k))^2, x_lm = S_lm * r, by the normal
// equations. Returns w (M x N) and the minimum mean error power per sample (summed over l).
std::pair<Eigen::MatrixXd, double> wiener(const Problem& p, long from) {
  const long ns = long(p.r.size());
  std::vector<std::vector<double>> x(L * M, std::vector<double>(std::size_t(ns)));
  for (int l = 0; l < L; ++l)
    for (int m = 0; m < M; ++m)
      for (long n = 0; n < ns; ++n) x[std::size_t(l + L * m)][std::size_t(n)] = conv_at(secondary_fir(l, m), p.r, n);
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(M * N, M * N);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(M * N);
  double dd = 0;
  Eigen::VectorXd phi(M * N);
  for (long n = from; n < ns; ++n)
    for (int l = 0; l < L; ++l) {
      for (int m = 0; m < M; ++m)
        for (int k = 0; k < N; ++k) phi(m * N + k) = x[std::size_t(l + L * m)][std::size_t(n - k)];
      R += phi * phi.transpose();
      q += phi * p.d[std::size_t(l)][std::size_t(n)];
      dd += p.d[std::size_t(l)][std::size_t(n)] * p.d[std::size_t(l)][std::size_t(n)];
    }
  const Eigen::VectorXd w = -R.ldlt().solve(q);
  const double jmin = (dd + q.dot(w)) / double(ns - from);
  Eigen::MatrixXd W(M, N);
  for (int m = 0; m < M; ++m) W.row(m) = w.segment(m * N, N).transpose();
  return {W, jmin};
}

struct RunResult {
  Eigen::MatrixXd w;
  double power_first = 0, power_last = 0;  // mean sum_l e_l^2 over the first / last 10 % of the run
  bool finite = true;
};

// Runs FXLMS on p with the plant simulated by convolution; neutral: the reference sensor also sees
// the outputs through the path h_ref (and the controller removes it with its model).
RunResult run(const Problem& p, Fxlms& fx, long samples, bool neutral = false, long restart_at = -1,
              Fxlms* second = nullptr) {
  std::vector<std::vector<double>> u(M, std::vector<double>(std::size_t(samples), 0.0));
  RunResult res;
  const long tenth = samples / 10;
  Fxlms* c = &fx;
  for (long n = 0; n < samples; ++n) {
    if (n == restart_at && second != nullptr) {
      second->state() = fx.state();
      c = second;
    }
    Eigen::VectorXd e(L);
    for (int l = 0; l < L; ++l) {
      double acc = p.d[std::size_t(l)][std::size_t(n)];
      for (int m = 0; m < M; ++m) acc += conv_at(secondary_fir(l, m), u[std::size_t(m)], n);
      e(l) = acc;
    }
    double yref = p.r[std::size_t(n)];
    if (neutral)
      for (int m = 0; m < M; ++m) yref += conv_at({0.0, 0.0, 0.8, 0.3}, u[std::size_t(m)], n);
    const Eigen::VectorXd& un = c->step(yref, e, true);
    for (int m = 0; m < M; ++m) u[std::size_t(m)][std::size_t(n)] = un(m);
    if (!un.allFinite() || !e.allFinite() || e.norm() > 1e100) {
      res.finite = false;
      break;
    }
    if (n < tenth) res.power_first += e.squaredNorm() / double(tenth);
    if (n >= samples - tenth) res.power_last += e.squaredNorm() / double(tenth);
  }
  res.w = c->state().w;
  return res;
}

DiscreteStateSpace neutral_model() {  // y_ref <- u: 0.8 u(n-2) + 0.3 u(n-3) from each output
  const int K = 3;
  DiscreteStateSpace g;
  g.A = Eigen::MatrixXd::Zero(K * M, K * M);
  g.B = Eigen::MatrixXd::Zero(K * M, M);
  g.C = Eigen::MatrixXd::Zero(1, K * M);
  g.D = Eigen::MatrixXd::Zero(1, M);
  g.ts = 1;
  for (int m = 0; m < M; ++m) {
    g.B(m * K, m) = 1;
    for (int j = 1; j < K; ++j) g.A(m * K + j, m * K + j - 1) = 1;
    g.C(0, m * K + 1) = 0.8;
    g.C(0, m * K + 2) = 0.3;
  }
  return g;
}

constexpr long kSamples = 60000;
constexpr unsigned kSeed = 20261224;

}  // namespace

TEST(Fxlms, ZohMatchesClosedForms) {
  // first order: ad = e^{a ts}, bd = (e^{a ts} - 1) / a b
  const double a = -0.7, b = 2.5, ts = 0.3;
  const auto d1 = c2d_zoh(StateSpace(Eigen::MatrixXd::Constant(1, 1, a), Eigen::MatrixXd::Constant(1, 1, b),
                                     Eigen::MatrixXd::Constant(1, 1, 1.0), Eigen::MatrixXd::Zero(1, 1)),
                          ts);
  // double integrator: Ad = [1 ts; 0 1], Bd = [ts^2 / 2; ts]
  Eigen::MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  const auto d2 = c2d_zoh(StateSpace(A, B, Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Zero(2, 1)), ts);
  const double e1 = std::max(std::abs(d1.A(0, 0) - std::exp(a * ts)), std::abs(d1.B(0, 0) - (std::exp(a * ts) - 1) / a * b));
  Eigen::MatrixXd Ad(2, 2), Bd(2, 1);
  Ad << 1, ts, 0, 1;
  Bd << ts * ts / 2, ts;
  const double e2 = std::max((d2.A - Ad).cwiseAbs().maxCoeff(), (d2.B - Bd).cwiseAbs().maxCoeff());
  std::printf("ZOH against closed forms: first order %.2e, double integrator %.2e\n", e1, e2);
  EXPECT_LT(e1, 1e-14);  // measured 0 .. 1e-16 (Pade of the exponential at double precision)
  EXPECT_LT(e2, 1e-14);
  EXPECT_THROW(c2d_zoh(StateSpace(A, B, Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Zero(2, 1)), 0.0),
               InputError);
}

TEST(Fxlms, ConvergesToTheWienerFilter) {
  const Problem p = make_problem(kSamples, kSeed);
  const auto [wopt, jmin] = wiener(p, kSamples / 2);
  FxlmsOptions o;
  o.taps = N;
  o.step_size = 0.05;
  Fxlms fx(fir_model(1.0), nullptr, o);
  const RunResult r = run(p, fx, kSamples);
  ASSERT_TRUE(r.finite);
  const double werr = (r.w - wopt).norm() / wopt.norm();
  std::printf("Wiener minimum %.5e, FXLMS last 10 %% %.5e (excess %.3f), uncontrolled %.4e; weights rel. error %.3e\n",
              jmin, r.power_last, r.power_last / jmin - 1, r.power_first, werr);
  // misadjustment of the normalised step 0.05 and the last weight noise
  EXPECT_LT(r.power_last / jmin - 1, 0.1);  // measured 0.049
  EXPECT_LT(werr, 0.05);                    // measured 0.021
  EXPECT_GT(r.power_first / jmin, 10.0);    // the problem has something to cancel (measured 115)
}

TEST(Fxlms, NeutralisationRemovesTheOutputsFromTheReference) {
  const Problem p = make_problem(kSamples, kSeed);
  const auto [wopt, jmin] = wiener(p, kSamples / 2);
  FxlmsOptions o;
  o.taps = N;
  o.step_size = 0.05;
  const DiscreteStateSpace f = neutral_model();
  Fxlms fx(fir_model(1.0), &f, o);
  const RunResult r = run(p, fx, kSamples, true);
  ASSERT_TRUE(r.finite);
  const double werr = (r.w - wopt).norm() / wopt.norm();
  std::printf("neutralised: FXLMS last 10 %% %.5e against Wiener %.5e; weights rel. error %.3e\n", r.power_last, jmin,
              werr);
  EXPECT_LT(r.power_last / jmin - 1, 0.1);  // measured 0.049 (the same as without the outputs in the reference)
  EXPECT_LT(werr, 0.05);                    // measured 0.021
}

TEST(Fxlms, WrongSignModelDiverges) {
  const Problem p = make_problem(kSamples / 4, kSeed);
  FxlmsOptions o;
  o.taps = N;
  o.step_size = 0.05;
  Fxlms fx(fir_model(-1.0), nullptr, o);
  const RunResult r = run(p, fx, kSamples / 4);
  std::printf("wrong-sign model: finite %d, error power first 10 %% %.3e, last %.3e\n", int(r.finite), r.power_first,
              r.power_last);
  EXPECT_TRUE(!r.finite || r.power_last > 100 * r.power_first);
}

TEST(Fxlms, StepAboveTheBoundDiverges) {
  const Problem p = make_problem(kSamples / 4, kSeed);
  FxlmsOptions o;
  o.taps = N;
  o.step_size = 3.0;  // above step_bound (1.05 for delta = 2.7 samples) and the delay-free NLMS bound 2
  Fxlms fx(fir_model(1.0), nullptr, o);
  const RunResult r = run(p, fx, kSamples / 4);
  std::printf("step 3.0 (bound %.3f): finite %d, error power first 10 %% %.3e, last %.3e\n",
              step_bound(N, path_timing(fir_model(1.0), 64).delay), int(r.finite), r.power_first, r.power_last);
  EXPECT_TRUE(!r.finite || r.power_last > 100 * r.power_first);
}

TEST(Fxlms, RestoredStateContinuesBitIdentically) {
  const long ns = 4000;
  const Problem p = make_problem(ns, kSeed);
  FxlmsOptions o;
  o.taps = N;
  o.step_size = 0.05;
  o.leakage = 1e-4;
  const DiscreteStateSpace f = neutral_model();
  Fxlms a(fir_model(1.0), &f, o), b(fir_model(1.0), &f, o), c(fir_model(1.0), &f, o);
  const RunResult straight = run(p, a, ns, true);
  const RunResult restarted = run(p, b, ns, true, ns / 2, &c);
  EXPECT_EQ((straight.w - restarted.w).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(straight.power_last, restarted.power_last);
  EXPECT_GT(straight.w.norm(), 0.0);
}

TEST(Fxlms, BadInputIsAnInputError) {
  FxlmsOptions o;
  o.taps = 0;
  EXPECT_THROW(Fxlms(fir_model(1.0), nullptr, o), InputError);
  o.taps = 4;
  o.leakage = 1.0;
  EXPECT_THROW(Fxlms(fir_model(1.0), nullptr, o), InputError);
  o.leakage = 0;
  Fxlms fx(fir_model(1.0), nullptr, o);
  EXPECT_THROW(fx.step(0.0, Eigen::VectorXd::Zero(3), true), InputError);
  DiscreteStateSpace f = neutral_model();
  f.B = Eigen::MatrixXd::Zero(f.states(), 3);
  f.D = Eigen::MatrixXd::Zero(1, 3);
  EXPECT_THROW(Fxlms(fir_model(1.0), &f, o), InputError);
  FxlmsState s = fx.state();
  s.w.resize(M, 5);
  EXPECT_THROW(fx.check_state(s, "checkpoint"), InputError);
}
