// bench_cfd — cost of the nonlinear channel solver at the paper's setting (issue 4).
//
// Channel 60 pi + 8 pi fringe, Nx = 1536 Fourier points (dx = 0.139, 45 per TS wavelength),
// Ny = 65 Chebyshev points, dt = 0.025 (the paper's), a single inlet TS mode.
// Measured in the same run:
//   * precomputed per-mode solution operators (the solver's default), 1 and 2 OpenMP threads;
//   * the BASELINE "sparse direct solve per step": the same discretisation with all modes'
//     implicit systems in one sparse matrix, factorised once by a general sparse LU (Eigen
//     SparseLU, COLAMD), one substitution per step (cfd.implicit_solve = "sparse_lu");
//     2 threads for the rest of the step.
// Prints set-up time, ms per step, the projected wall time of t = 0..2000 (80 000 steps), the
// speed-up against the baseline and the largest difference of the two solutions (same steps).
// Run: build/bench/bench_cfd [steps=200] [baseline_steps=40]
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

namespace {

struct Timing {
  double setup_s = 0, ms_per_step = 0, cpu_ms = 0;
  Eigen::MatrixXcd psih;
  bool finite = true;
};

Timing run(const cfd::DnsOptions& o, const stability::OsMode& mode, int steps) {
  Timing r;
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
  r.cpu_ms = 1e3 * double(c2 - c1) / CLOCKS_PER_SEC / steps;
  r.setup_s = std::chrono::duration<double>(t1 - t0).count();
  r.ms_per_step = 1e3 * std::chrono::duration<double>(t2 - t1).count() / steps;
  r.psih = dns.psi_hat();
  r.finite = dns.finite();
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  const int steps = argc > 1 ? std::atoi(argv[1]) : 200;
  const int base_steps = argc > 2 ? std::atoi(argv[2]) : 40;
  cfd::DnsOptions o;
  o.re = 1e4;
  o.dt = 0.025;
  o.length = 60 * std::numbers::pi;
  o.fringe.length = 8 * std::numbers::pi;
  o.nx = 1536;
  o.ny = 65;
  stability::OrrSommerfeld os(1e4);
  const auto mode = os.spatial_mode_for_alpha_r(1.0);
  std::printf("grid %d x %d (%d points; %d complex implicit unknowns per step), dt = %g\n", o.nx, o.ny, o.nx * o.ny,
              2 * o.ny * (o.nx / 3 + 1), o.dt);
  double ms2 = 0;
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    const Timing r = run(o, mode, steps);
    if (threads == 2) ms2 = r.ms_per_step;
    std::printf("precomputed, threads %d: set-up %.2f s, %.3f ms/step, t = 0..2000 (80000 steps): %.1f min; "
                "CPU %.3f ms/step (all threads; load from other processes inflates wall time)%s\n",
                threads, r.setup_s, r.ms_per_step, r.ms_per_step * 80000 / 6e4, r.cpu_ms, r.finite ? "" : " (NOT FINITE)");
  }
  // Baseline and a same-steps comparison of the two solutions.
  omp_set_num_threads(2);
  cfd::DnsOptions ob = o;
  ob.implicit = cfd::ImplicitSolve::SparseLu;
  const Timing b = run(ob, mode, base_steps);
  const Timing p = run(o, mode, base_steps);
  const double diff = (b.psih - p.psih).cwiseAbs().maxCoeff() / p.psih.cwiseAbs().maxCoeff();
  std::printf("baseline sparse LU, threads 2: set-up (incl. factorisation) %.2f s, %.3f ms/step, t = 0..2000: %.1f min%s\n",
              b.setup_s, b.ms_per_step, b.ms_per_step * 80000 / 6e4, b.finite ? "" : " (NOT FINITE)");
  std::printf("speed-up of the precomputed operators over the sparse-LU baseline (2 threads, same run): %.2fx; "
              "max |psi_hat difference| after %d steps: %.2e (relative)\n",
              b.ms_per_step / ms2, base_steps, diff);
  return 0;
}
