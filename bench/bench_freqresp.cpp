// bench_freqresp — the full Fig. 3 dataset at the paper's resolution.
//
// M = 40, delta = pi/50, 300 pi channel, 320 frequencies, outputs every 5 delta over
// [0, 100 pi]. Times the default method (fast) on all 320 frequencies and, in the same run,
// the baselines `direct` and `star` on a subset of frequencies spread over the list (their
// per-frequency cost hardly depends on omega), reporting per-frequency times, the
// extrapolated 320-frequency times and the ratios; also the agreement of the methods on the
// subset and the peak memory (max RSS).
//
//   build/bench/bench_freqresp [subset=4]
#include <sys/resource.h>

#include <chrono>
#include <functional>
#include <cstdio>
#include <cstdlib>

#include "hinflow/channel/freqresp.hpp"

using namespace hinflow::channel;

static double seconds_of(const std::function<void()>& f) {
  auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int main(int argc, char** argv) {
  const int subset = argc > 1 ? std::atoi(argv[1]) : 4;
  ModelParameters p;  // the paper's configuration
  ChannelModel model(p);
  const auto omega = paper_frequencies();
  std::vector<double> sub;
  for (int i = 0; i < subset; ++i) sub.push_back(omega[static_cast<std::size_t>(40 + (240 * i) / subset)]);
  FreqRespOptions o;
  o.progress = false;
  std::printf("paper resolution: M = %d, delta = pi/50, %d grid points, %d output points\n",
              p.chebyshev_order, model.grid().points, model.grid().samples);

  FrequencyResponseData fast, star, direct, fast_sub;
  o.method = FreqRespMethod::Fast;
  double t_fast = seconds_of([&] { fast = frequency_response(model, omega, o); });
  fast_sub = frequency_response(model, sub, o);
  o.method = FreqRespMethod::Star;
  double t_star = seconds_of([&] { star = frequency_response(model, sub, o); });
  o.method = FreqRespMethod::Direct;
  double t_direct = seconds_of([&] { direct = frequency_response(model, sub, o); });

  auto rel = [&](const Eigen::MatrixXcd& A, const Eigen::MatrixXcd& B) {
    double w = 0;
    for (int k = 0; k < B.rows(); ++k) w = std::max(w, (A.row(k) - B.row(k)).cwiseAbs().maxCoeff() / B.row(k).cwiseAbs().maxCoeff());
    return w;
  };
  const double n = static_cast<double>(omega.size());
  const double per_fast = t_fast / n, per_star = t_star / subset, per_direct = t_direct / subset;
  std::printf("fast   : %8.3f s for %zu frequencies (%.4f s per frequency)\n", t_fast, omega.size(), per_fast);
  std::printf("star   : %8.3f s for %d frequencies (%.3f s per frequency, %.1f s extrapolated to 320)\n", t_star,
              subset, per_star, per_star * n);
  std::printf("direct : %8.3f s for %d frequencies (%.3f s per frequency, %.1f s extrapolated to 320)\n", t_direct,
              subset, per_direct, per_direct * n);
  std::printf("ratio direct/fast per frequency: %.1f x   star/fast: %.1f x   direct/star: %.2f x\n",
              per_direct / per_fast, per_star / per_fast, per_direct / per_star);
  std::printf("agreement on the subset: fast vs direct %.2e, star vs direct %.2e (max |dG| / max |G| per omega)\n",
              rel(fast_sub.G, direct.G), rel(star.G, direct.G));
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  std::printf("peak memory (max RSS, whole run): %.1f MiB\n", ru.ru_maxrss / 1024.0);
  return 0;
}
