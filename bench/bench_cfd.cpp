// bench_cfd — cost of the nonlinear channel solver at the paper's setting (issue 4).
//
// Channel 60 pi + 8 pi fringe, Nx = 1536 Fourier points (dx = 0.139, 45 per TS wavelength),
// Ny = 65 Chebyshev points, dt = 0.025 (the paper's), a single inlet TS mode.
// Prints: set-up time, ms per step (1 and 2 OpenMP threads) and the projected wall time of
// t = 0..2000 (80 000 steps). NOT measured yet: the sparse-direct-LU baseline of a 2-D
// finite-difference discretisation asked for in issue 4 (see the closing note).
// Run: build/bench/bench_cfd [steps=200]
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <numbers>

#include <omp.h>

#include "hinflow/cfd/disturbance.hpp"
#include "hinflow/cfd/solver.hpp"
#include "hinflow/stability/orr_sommerfeld.hpp"

using namespace hinflow;

int main(int argc, char** argv) {
  const int steps = argc > 1 ? std::atoi(argv[1]) : 200;
  cfd::DnsOptions o;
  o.re = 1e4;
  o.dt = 0.025;
  o.length = 60 * std::numbers::pi;
  o.fringe.length = 8 * std::numbers::pi;
  o.nx = 1536;
  o.ny = 65;
  stability::OrrSommerfeld os(1e4);
  const auto mode = os.spatial_mode_for_alpha_r(1.0);
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    const auto t0 = std::chrono::steady_clock::now();
    cfd::ChannelDns dns(o);
    std::vector<cfd::InflowMode> modes{cfd::inflow_mode(mode, dns.y(), 1e-4)};
    dns.set_inflow(modes);
    dns.set_state(cfd::mode_field(dns, modes, 0.0), 0.0);
    const auto t1 = std::chrono::steady_clock::now();
    const std::clock_t c1 = std::clock();
    for (int n = 0; n < steps; ++n) dns.step();
    const std::clock_t c2 = std::clock();
    const auto t2 = std::chrono::steady_clock::now();
    const double cpu_ms = 1e3 * double(c2 - c1) / CLOCKS_PER_SEC / steps;
    const double setup = std::chrono::duration<double>(t1 - t0).count();
    const double ms = 1e3 * std::chrono::duration<double>(t2 - t1).count() / steps;
    std::printf("threads %d: grid %d x %d (%d unknowns), set-up %.2f s, %.3f ms/step, t = 0..2000 (80000 steps): "
                "%.1f min; CPU time %.3f ms/step (all threads; load from other processes inflates wall time)%s\n",
                threads, o.nx, o.ny, o.nx * o.ny, setup, ms, ms * 80000 / 6e4, cpu_ms,
                dns.finite() ? "" : " (NOT FINITE)");
  }
  return 0;
}
