// bench_cfd — cost of the nonlinear channel solver at the paper's setting.
//
// Channel 60 pi + 8 pi fringe, Nx = 1536 Fourier points (dx = 0.139, 45 per TS wavelength),
// Ny = 65 Chebyshev points, dt = 0.025 (the paper's), a single inlet TS mode (amplitude 1e-4).
// Measured in the same run, each configuration `repeats` times in turn (the machine is shared, so
// single timings vary by 2x; the minimum is the least disturbed one, the median the typical one):
//   * reference: the first step kernel (StepKernel::Reference: Eigen's FFT, Eigen GEMMs), the
//     baseline, with 1 and 2 OpenMP threads;
//   * fast: StepKernel::Fast (FFTW, BLAS, fused per-line transforms; src/hinflow/cfd/solver_fast.cpp),
//     1 and 2 threads, and two independent runs side by side with 1 thread each (what the main job
//     does with two simulations);
//   * optionally the older baseline, one sparse direct LU of all implicit systems
//     (cfd.implicit_solve = "sparse_lu"), 2 threads.
// Prints ms per step (wall; CPU time of the process beside it), the projected wall time of
// t = 0..2000 (80 000 steps), the speed-ups fast / reference, the thread efficiency
// t(1 thread) / (2 t(2 threads)) (also from paired timings, 1 and 2 threads alternating in
// chunks of 20 steps), the throughput of two 1-thread runs against one 2-thread run,
// and the largest difference of the fast and reference solutions after 100 steps from the same
// start (relative to max |psi_hat|).
// Run: build/bench/bench_cfd [steps=200] [repeats=3] [sparse_lu_steps=0]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <numbers>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <omp.h>

#include "hinflow/cfd/disturbance.hpp"
#include "hinflow/cfd/solver.hpp"
#include "hinflow/stability/orr_sommerfeld.hpp"

using namespace hinflow;

namespace {

double cpu_seconds(clockid_t clock) {
  timespec t;
  clock_gettime(clock, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

struct Timing {
  double setup_s = 0, ms_per_step = 0, cpu_ms = 0;
  Eigen::MatrixXcd psih;
  bool finite = true;
};

// A solver at o with `threads` threads, the single inlet TS mode (amplitude 1e-4) as inflow and
// initial field, after its SBDF1 start-up step (not timed).
std::unique_ptr<cfd::ChannelDns> started_solver(cfd::DnsOptions o, const stability::OsMode& mode, int threads) {
  o.threads = threads;
  auto dns = std::make_unique<cfd::ChannelDns>(o);
  std::vector<cfd::InflowMode> modes{cfd::inflow_mode(mode, dns->y(), 1e-4)};
  dns->set_inflow(modes);
  dns->set_state(cfd::mode_field(*dns, modes, 0.0), 0.0);
  dns->step();
  return dns;
}

Timing run(const cfd::DnsOptions& o, const stability::OsMode& mode, int steps, int threads) {
  Timing r;
  const auto t0 = std::chrono::steady_clock::now();
  const auto solver = started_solver(o, mode, threads);
  cfd::ChannelDns& dns = *solver;
  const auto t1 = std::chrono::steady_clock::now();
  // the side-by-side runs: the CPU time of this thread; otherwise of the process (all threads)
  const clockid_t clock = omp_in_parallel() ? CLOCK_THREAD_CPUTIME_ID : CLOCK_PROCESS_CPUTIME_ID;
  const double c1 = cpu_seconds(clock);
  for (int n = 1; n < steps; ++n) dns.step();
  const double c2 = cpu_seconds(clock);
  const auto t2 = std::chrono::steady_clock::now();
  r.cpu_ms = 1e3 * (c2 - c1) / (steps - 1);
  r.setup_s = std::chrono::duration<double>(t1 - t0).count();
  r.ms_per_step = 1e3 * std::chrono::duration<double>(t2 - t1).count() / (steps - 1);
  r.psih = dns.psi_hat();
  r.finite = dns.finite();
  return r;
}

struct Series {
  explicit Series(std::string n) : name(std::move(n)) {}
  std::string name;
  std::vector<double> wall, cpu;
  double min() const { return *std::min_element(wall.begin(), wall.end()); }
  double median() const {
    auto v = wall;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  }
  double cpu_median() const {
    auto v = cpu;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  }
};

}  // namespace

int main(int argc, char** argv) {
  const int steps = argc > 1 ? std::max(10, std::atoi(argv[1])) : 200;
  const int repeats = argc > 2 ? std::max(1, std::atoi(argv[2])) : 3;
  const int sparse_steps = argc > 3 ? std::atoi(argv[3]) : 0;
  cfd::DnsOptions o;
  o.re = 1e4;
  o.dt = 0.025;
  o.length = 60 * std::numbers::pi;
  o.fringe.length = 8 * std::numbers::pi;
  o.nx = 1536;
  o.ny = 65;
  cfd::DnsOptions oref = o, ofast = o;
  oref.kernel = cfd::StepKernel::Reference;
  ofast.kernel = cfd::StepKernel::Fast;
  stability::OrrSommerfeld os(1e4);
  const auto mode = os.spatial_mode_for_alpha_r(1.0);
  std::printf("grid %d x %d (%d points; %d complex implicit unknowns per step), dt = %g; %d steps per timing, %d repeats\n",
              o.nx, o.ny, o.nx * o.ny, 2 * o.ny * (o.nx / 3 + 1), o.dt, steps, repeats);
  omp_set_max_active_levels(1);  // the side-by-side runs: each solver's own region runs on 1 thread

  Series ref1("reference (8d211fc), 1 thread"), fast1("fast, 1 thread"), ref2("reference (8d211fc), 2 threads"),
      fast2("fast, 2 threads"), pair("fast, 2 runs side by side, 1 thread each (ms per step of each run)");
  const int ref_steps = std::max(10, steps / 3);  // the reference is ~5x slower
  for (int rep = 0; rep < repeats; ++rep) {
    for (auto [s, opt, th, n] : {std::tuple{&ref1, &oref, 1, ref_steps}, {&fast1, &ofast, 1, steps},
                                 {&ref2, &oref, 2, ref_steps}, {&fast2, &ofast, 2, steps}}) {
      const Timing t = run(*opt, mode, n, th);
      s->wall.push_back(t.ms_per_step);
      s->cpu.push_back(t.cpu_ms / th);
      std::printf("  repeat %d, %-32s set-up %.2f s, %7.3f ms/step (CPU %.3f ms per thread-step)%s\n", rep + 1,
                  s->name.c_str(), t.setup_s, t.ms_per_step, t.cpu_ms / th, t.finite ? "" : " NOT FINITE");
    }
    double wall[2] = {0, 0}, cpu[2] = {0, 0};
#pragma omp parallel num_threads(2)
    {
      const Timing t = run(ofast, mode, steps, 1);
      wall[omp_get_thread_num()] = t.ms_per_step;
      cpu[omp_get_thread_num()] = t.cpu_ms;
    }
    pair.wall.push_back(std::max(wall[0], wall[1]));
    pair.cpu.push_back(0.5 * (cpu[0] + cpu[1]));
    std::printf("  repeat %d, fast, 2 runs side by side, 1 thread each: %.3f and %.3f ms/step\n", rep + 1, wall[0], wall[1]);
    std::fflush(stdout);
  }

  std::printf("\nsummary (min / median over %d repeats; wall time per step):\n", repeats);
  for (const Series* s : {&ref1, &fast1, &ref2, &fast2, &pair})
    std::printf("  %-70s %7.3f / %7.3f ms  (t = 0..2000: %5.1f / %5.1f min; CPU median %.3f ms)\n", s->name.c_str(),
                s->min(), s->median(), s->min() * 8e4 / 6e4, s->median() * 8e4 / 6e4, s->cpu_median());
  std::printf("speed-up fast / reference, 1 thread:  %.2fx (min)  %.2fx (median)\n", ref1.min() / fast1.min(),
              ref1.median() / fast1.median());
  std::printf("speed-up fast / reference, 2 threads: %.2fx (min)  %.2fx (median)\n", ref2.min() / fast2.min(),
              ref2.median() / fast2.median());
  std::printf("thread efficiency of the fast step on 2 threads, t1 / (2 t2): %.0f %% (min)  %.0f %% (median)\n",
              100 * fast1.min() / (2 * fast2.min()), 100 * fast1.median() / (2 * fast2.median()));
  std::printf("two 1-thread runs side by side: %.3f ms per step of the pair / 2 = %.3f ms per step, against %.3f ms for "
              "one 2-thread run (median): side by side is %.2fx the throughput\n",
              pair.median(), pair.median() / 2, fast2.median(), fast2.median() / (pair.median() / 2));

  // Thread efficiency from paired timings: a 1-thread and a 2-thread fast solver, both built
  // first, advance in alternating chunks of 20 steps, so that both see the same state of the
  // shared machine (the separate series above drift with it: their 1-thread times vary by 40 %
  // from repeat to repeat). Efficiency of the means and median over the rounds.
  {
    const std::unique_ptr<cfd::ChannelDns> d[2] = {started_solver(ofast, mode, 1), started_solver(ofast, mode, 2)};
    const int chunk = 20, rounds = std::max(10, steps / 10);
    double total[2] = {0, 0};
    std::vector<double> eff;
    for (int r = 0; r < rounds; ++r) {
      double t[2];
      for (int k = 0; k < 2; ++k) {
        const auto t0 = std::chrono::steady_clock::now();
        for (int n = 0; n < chunk; ++n) d[k]->step();
        t[k] = 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / chunk;
        total[k] += t[k];
      }
      eff.push_back(t[0] / (2 * t[1]));
    }
    std::sort(eff.begin(), eff.end());
    std::printf("paired (%d rounds of %d steps, 1 and 2 threads alternating): %.3f and %.3f ms per step; thread "
                "efficiency %.0f %% (of the means), %.0f %% (median round), %.0f-%.0f %% (range)\n",
                rounds, chunk, total[0] / rounds, total[1] / rounds, 100 * total[0] / (2 * total[1]),
                100 * eff[eff.size() / 2], 100 * eff.front(), 100 * eff.back());
  }

  // Same answers: 100 steps from the same start.
  const Timing a = run(oref, mode, 101, 2), b = run(ofast, mode, 101, 2);
  const double diff = (a.psih - b.psih).cwiseAbs().maxCoeff() / a.psih.cwiseAbs().maxCoeff();
  std::printf("fast vs reference after 100 steps (same start): max |psi_hat difference| / max |psi_hat| = %.2e\n", diff);

  if (sparse_steps > 0) {
    cfd::DnsOptions ob = o;
    ob.implicit = cfd::ImplicitSolve::SparseLu;
    const Timing s = run(ob, mode, sparse_steps, 2);
    std::printf("older baseline, sparse LU, 2 threads: set-up (incl. factorisation) %.2f s, %.3f ms/step, "
                "t = 0..2000: %.1f min; fast (2 threads) is %.1fx faster\n",
                s.setup_s, s.ms_per_step, s.ms_per_step * 8e4 / 6e4, s.ms_per_step / fast2.median());
  }
  return 0;
}
