// bench_reduction — how far the paper design's controller reduces while it keeps the closed-loop
// H-infinity level (targets gamma_32 <= 1.02 gamma_full and gamma_24 < 1).
//
// On a design's generalised plant and controller (hinflow design writes both; physical units, the
// closed loop is unit-invariant), each closed-loop gamma verified with AB13DD after a pole check:
//   * the weighted Hankel singular values of ClosedLoopReduction (the first-order error of
//     truncating state i is of the order of sigma_i against gamma);
//   * closed-loop weighted balanced truncation to 48 ... 24 states;
//   * repeated reduction, the weights recomputed for every intermediate controller
//     (142 -> 80 -> 60 -> 48 -> 42 -> 36 -> 32);
//   * suboptimal central controllers (gamma = 0.96, 1.0, 1.05 on the same plant) reduced to 32, as
//     the ratio gamma_32 / gamma_full (near-optimal controllers are said to reduce badly);
//   * the performance-preserving reduction (PerformanceLadder, the design's primary method) at
//     every level of its ladder, orders 40 ... 24, and the fixed-order refinement
//     (refine_controller) of its 31-state controller (the default 6 rounds x 80 iterations) and
//     of its 24-state one (12 x 80; with a third argument "long", 24 x 80, and the refinement of
//     the closed-loop 32-state truncation too).
// Run: build/bench/bench_reduction results/design/plant.mat results/design/controller.mat [long]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "hinflow/control/controller_reduction.hpp"
#include "hinflow/control/hinf.hpp"
#include "hinflow/control/interconnect.hpp"
#include "hinflow/control/norms.hpp"
#include "hinflow/io/matfile.hpp"

using namespace hinflow;
using control::StateSpace;

namespace {

double closed_loop_gamma(const StateSpace& p, const StateSpace& k, int nmeas, int ncon) {
  return control::closed_loop_hinf_norm(p, k, nmeas, ncon, 1e-9);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s PLANT.mat CONTROLLER.mat [long]\n", argv[0]);
    return 2;
  }
  const StateSpace P = control::read_statespace(argv[1]), K = control::read_statespace(argv[2]);
  const io::MatReader pr(argv[1]);
  const int nmeas = static_cast<int>(pr.scalar("nmeas")), ncon = static_cast<int>(pr.scalar("ncon"));
  const bool long_refine = argc > 3 && std::strcmp(argv[3], "long") == 0;
  const double g_full = closed_loop_gamma(P, K, nmeas, ncon);
  std::printf("plant order %d, controller order %d, closed-loop gamma %.5f\n", P.states(), K.states(), g_full);

  const control::ClosedLoopReduction cl(P, nmeas, ncon, K);
  const auto& hsv = cl.weighted_hsv();
  std::printf("weighted Hankel singular values: sigma_1 %.3g, sigma_25 %.3g, sigma_33 %.3g, sigma_41 %.3g\n", hsv(0),
              hsv(24), hsv(32), hsv(40));
  std::printf("closed-loop weighted balanced truncation:");
  for (int r : {48, 40, 36, 32, 28, 24}) std::printf("  %d: %.4f", r, closed_loop_gamma(P, cl.reduce(r).controller, nmeas, ncon));
  std::printf("\n");

  std::printf("repeated reduction (weights recomputed each time):");
  StateSpace k = K;
  for (int r : {80, 60, 48, 42, 36, 32}) {
    const double g = closed_loop_gamma(P, k, nmeas, ncon);
    if (!std::isfinite(g)) break;
    k = control::ClosedLoopReduction(P, nmeas, ncon, k).reduce(r).controller;
    std::printf("  %d: %.4f", r, closed_loop_gamma(P, k, nmeas, ncon));
  }
  std::printf("\n");

  std::printf("suboptimal central controllers reduced to 32 (gamma_32 / gamma_full):");
  for (double g : {0.96, 1.0, 1.05}) {
    const auto a = control::hinf_controller(P, nmeas, ncon, g);
    if (!a.feasible) {
      std::printf("  gamma %.2f: infeasible", g);
      continue;
    }
    const double g32 = closed_loop_gamma(P, control::ClosedLoopReduction(P, nmeas, ncon, a.controller).reduce(32).controller,
                                         nmeas, ncon);
    std::printf("  gamma %.2f: %.4f / %.4f = %.3f", g, g32, a.closed_loop_norm, g32 / a.closed_loop_norm);
  }
  std::printf("\n");

  // the performance-preserving method (the design's primary one): every level of the ladder at
  // each order, and the refinement of its 24-state controller
  {
    const auto t0 = std::chrono::steady_clock::now();
    const control::PerformanceLadder ladder(P, nmeas, ncon, g_full, {1.005, 1.01, 1.02, 1.05, 1.1});
    std::printf("performance-preserving reduction (gamma_p = 1.005 / 1.01 / 1.02 / 1.05 / 1.1 gamma_full), set-up %.1f s:\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    control::StateSpace k24, k31;
    for (int r : {40, 36, 33, 32, 31, 30, 28, 26, 24}) {
      const auto c = ladder.best(r);
      std::printf("  %d:", r);
      for (const auto& [gp, g] : c.levels) std::printf(" %.4f", g);
      std::printf("  -> best %.4f = %.4f gamma_full\n", c.gamma, c.gamma / g_full);
      if (r == 24) k24 = c.controller;
      if (r == 31) k31 = c.controller;
    }
    for (auto [k, rounds] : {std::pair{&k31, 6}, std::pair{&k24, long_refine ? 24 : 12}}) {
      if (!std::isfinite(closed_loop_gamma(P, *k, nmeas, ncon))) continue;
      control::RefineOptions o;
      o.rounds = rounds;
      const auto t1 = std::chrono::steady_clock::now();
      const auto res = control::refine_controller(P, nmeas, ncon, *k, o);
      std::printf("  refinement of its %d-state controller, %d x %d iterations: %.4f -> %.4f = %.4f gamma_full "
                  "(%d peak searches, %.1f s)\n", k->states(), o.rounds, o.iterations, res.gamma_start, res.gamma,
                  res.gamma / g_full, res.evaluations,
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count());
      std::fflush(stdout);
    }
  }

  if (long_refine) {
    control::RefineOptions o;
    const auto t0 = std::chrono::steady_clock::now();
    const auto res = control::refine_controller(P, nmeas, ncon, cl.reduce(32).controller, o);
    std::printf("refinement of the 32-state truncation, %d x %d iterations: %.4f -> %.4f (%.1f s); target 1.02 gamma_full = %.4f\n",
                o.rounds, o.iterations, res.gamma_start, res.gamma,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.02 * g_full);
  }
  return 0;
}
