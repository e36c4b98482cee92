// bench_synth — gamma-optimal H-infinity synthesis at the paper's size.
//
// What it shows: hinf_synthesis (bracketed geometric bisection, upper end lowered to
// the achieved closed-loop norm, every accepted gamma verified) against a plain
// bisection baseline (arithmetic midpoint on [0, gamma_hi], SB10FD + the same
// verification at every step), on the same random plant, in the same run.
// Plant shape as in Baramov, Tutty & Rogers (2004), section IV: order 142, 4 controls,
// 5 measurements, 10 exogenous inputs, 8 error outputs (6 of them performance/
// uncertainty channels, the controls weighted in D12).
// A third line runs hinf_synthesis with HinfOptions::defer_norm_check (AB13DD only on
// the final candidate, with fallback).
// Usage: bench_synth [order] [seed]   (defaults 142, 20040101)
// Output: wall time of each scheme, the gamma found, SB10FD/AB13DD counts, the ratio.
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <random>

#include <Eigen/QR>

#include "hinflow/control/hinf.hpp"
#include "hinflow/control/interconnect.hpp"
#include "hinflow/control/norms.hpp"
#include "hinflow/control/random.hpp"

using namespace hinflow::control;
using Eigen::MatrixXd;

namespace {

// A lightly damped random plant: complex pole pairs with Re in [-2, 0.05] (a few
// unstable), |Im| in [0, 3], in a random orthogonal basis.
StateSpace random_plant(int n, int nw, int nz, int nu, int ny, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  MatrixXd J = MatrixXd::Zero(n, n);
  int i = 0;
  while (i < n) {
    const double re = -2.0 + 2.05 * U(rng);
    if (i + 1 < n) {
      const double im = 3.0 * U(rng);
      J(i, i) = re;
      J(i + 1, i + 1) = re;
      J(i, i + 1) = im;
      J(i + 1, i) = -im;
      i += 2;
    } else {
      J(i, i) = re;
      i += 1;
    }
  }
  const MatrixXd Q = Eigen::HouseholderQR<MatrixXd>(randn(n, n, rng)).householderQ();
  const MatrixXd A = Q * J * Q.transpose();
  MatrixXd B(n, nw + nu), C(nz + ny, n), D = MatrixXd::Zero(nz + ny, nw + nu);
  B << randn(n, nw, rng), randn(n, nu, rng);
  C << randn(nz, n, rng), randn(ny, n, rng);
  C /= std::sqrt(static_cast<double>(n));
  // D12 = [0; I] (controls penalised), D21 = [0 I] (sensor noise).
  D.block(nz - nu, nw, nu, nu) = MatrixXd::Identity(nu, nu);
  D.block(nz, nw - ny, ny, ny) = MatrixXd::Identity(ny, ny);
  return StateSpace(A, B, C, D);
}

// Baseline: plain (arithmetic) bisection, SB10FD + verification at each midpoint.
struct Baseline {
  double gamma = 0;
  int calls = 0;
};
Baseline plain_bisection(const StateSpace& p, int nmeas, int ncon, double tol, double gamma_max) {
  HinfOptions o;
  o.check_assumptions = false;
  Baseline b;
  double lo = 0.0, hi = gamma_max;
  auto first = hinf_controller(p, nmeas, ncon, hi, o);
  ++b.calls;
  if (!first.feasible) return b;
  while ((hi - lo) > tol * hi && b.calls < 400) {
    const double mid = 0.5 * (lo + hi);
    auto a = hinf_controller(p, nmeas, ncon, mid, o);
    ++b.calls;
    (a.feasible ? hi : lo) = mid;
  }
  b.gamma = hi;
  return b;
}
}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 142;
  const unsigned long long seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 20040101ULL;
  std::mt19937_64 rng(seed);
  const int nw = 10, nz = 8, nu = 4, ny = 5;
  const StateSpace p = random_plant(n, nw, nz, nu, ny, rng);
  std::printf("bench_synth: plant order %d, w %d, z %d, u %d, y %d, seed %llu\n", n, nw, nz, nu, ny, seed);
  using clk = std::chrono::steady_clock;

  HinfOptions o;
  o.gamma_tolerance = 1e-4;
  auto t0 = clk::now();
  std::clock_t c0 = std::clock();
  const HinfResult r = hinf_synthesis(p, ny, nu, o);
  const double t_new = std::chrono::duration<double>(clk::now() - t0).count();
  const double c_new = double(std::clock() - c0) / CLOCKS_PER_SEC;
  std::printf("hinf_synthesis : gamma = %.6f (rejected %.6f), ||Tzw|| = %.6f, stable %d, "
              "%d SB10FD + %d AB13DD, wall %.2f s, cpu %.2f s\n",
              r.gamma, r.gamma_lower, r.closed_loop_norm, r.closed_loop_stable, r.iterations, r.norm_evaluations,
              t_new, c_new);

  HinfOptions od = o;
  od.defer_norm_check = true;
  t0 = clk::now();
  c0 = std::clock();
  const HinfResult rd = hinf_synthesis(p, ny, nu, od);
  const double t_def = std::chrono::duration<double>(clk::now() - t0).count();
  const double c_def = double(std::clock() - c0) / CLOCKS_PER_SEC;
  std::printf("hinf_synthesis, deferred norm check: gamma = %.6f (rejected %.6f), ||Tzw|| = %.6f, "
              "%d SB10FD + %d AB13DD, wall %.2f s, cpu %.2f s\n",
              rd.gamma, rd.gamma_lower, rd.closed_loop_norm, rd.iterations, rd.norm_evaluations, t_def, c_def);

  t0 = clk::now();
  c0 = std::clock();
  const Baseline b = plain_bisection(p, ny, nu, 1e-4, o.gamma_max);
  const double t_base = std::chrono::duration<double>(clk::now() - t0).count();
  const double c_base = double(std::clock() - c0) / CLOCKS_PER_SEC;
  std::printf("plain bisection: gamma = %.6f, %d SB10FD calls (each verified), wall %.2f s, cpu %.2f s\n", b.gamma,
              b.calls, t_base, c_base);
  std::printf("ratio baseline/hinf_synthesis: wall %.2f, cpu %.2f (goal: hinf_synthesis <= 5 s wall)\n",
              t_base / t_new, c_base / c_new);
  std::printf("ratio baseline/deferred: wall %.2f, cpu %.2f\n", t_base / t_def, c_base / c_def);
  return 0;
}
