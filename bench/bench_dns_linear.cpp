// bench_dns_linear — the linear model against the nonlinear solver, in magnitude and phase, at the
// design's sensors and probes, for each actuator pair alone, across the growth band.
//
// The open-loop channel of examples/cfd_controller.toml (Re = 1e4, 60 pi + 8 pi fringe, the four
// actuator pairs of the design, sensors [5, 1..4] and two probes 10 pi and 20 pi past sensor 4),
// no inlet mode. Each run drives the four pairs at once with small sinusoids q_j = a sin(w_j t),
// a = 1e-6 (linear: the shear perturbation stays below 1e-4 of the mean), each pair at another of
// five frequencies across the growth band; five runs rotate the assignment, so that every pair is
// driven at every frequency. The complex response of each point to each pair is the least-squares
// amplitude at that pair's frequency over t in [450, 600] (the start-up transient has passed the
// last probe), divided by the input's; the linear model's is G_uz(j w, x - x0_j) of the
// frequency-response engine (examples/paper.toml's model) with its pump divided out.
// Prints, per point, the worst |H_dns / H_model| - 1 and arg(H_dns / H_model) in degrees over the
// pairs and frequencies whose response there is within a factor 10 of the largest (a pair far
// downstream of a point reaches it by evanescent upstream influence only), the worst complex error
// relative to that largest response over all pairs, and the run times.
// Usage: build/bench/bench_dns_linear [NX NY [EDGE]]   (default 1536 65 0: the paper's grid, sharp
//        panels; EDGE > 0: both models with the smoothed panel profile, channel.panel_edge_width =
//        cfd.actuators.edge_width = EDGE; about 5 x 100 s on one core)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <vector>

#include "hinflow/cfd/actuation.hpp"
#include "hinflow/cfd/solver.hpp"
#include "hinflow/channel/freqresp.hpp"
#include "hinflow/channel/model.hpp"

using namespace hinflow;
using cd = std::complex<double>;
constexpr double kPi = std::numbers::pi;

int main(int argc, char** argv) {
  const int nx = argc > 2 ? std::atoi(argv[1]) : 1536, ny = argc > 2 ? std::atoi(argv[2]) : 65;
  const double edge = argc > 3 ? std::atof(argv[3]) : 0.0;
  const std::vector<double> omega = {0.17, 0.195, 0.22, 0.245, 0.27};
  const std::vector<double> pairs = {71.83627878423159, 78.11946409141117, 84.40264939859077, 90.68583470577035};
  const std::vector<double> points = {66.4956, 79.0620, 85.3452, 91.6284, 97.9115, 129.3274, 160.7434};
  const char* names[] = {"sensor 5 (upstream)", "sensor 1", "sensor 2", "sensor 3", "sensor 4", "sensor 4 + 10 pi", "sensor 4 + 20 pi"};
  const int np = int(points.size()), nw = int(omega.size()), na = int(pairs.size());

  // the linear model: G_uz(j w, x - x0) at the engine's output points, the pump divided out
  channel::ModelParameters mp;  // examples/paper.toml: M = 40, delta = pi/50, x0 = 9 pi, data to 100 pi
  mp.panel_edge_width = edge;
  channel::ChannelModel model(mp);
  channel::FreqRespOptions fo;
  fo.progress = false;
  const auto fr = channel::frequency_response(model, omega, fo);
  auto linear = [&](int q, double xi) {
    long best = 0;
    for (long c = 0; c < long(fr.x.size()); ++c)
      if (std::abs(fr.x[std::size_t(c)] - xi) < std::abs(fr.x[std::size_t(best)] - xi)) best = c;
    if (std::abs(fr.x[std::size_t(best)] - xi) > 1e-3) std::fprintf(stderr, "offset %.4f not on the model's grid\n", xi), std::exit(1);
    return fr.G(q, best) / (100.0 / cd(1.0, omega[std::size_t(q)]));
  };

  cfd::DnsOptions o;
  o.re = 1e4, o.dt = 0.025, o.length = 60 * kPi, o.nx = nx, o.ny = ny;
  std::vector<double> wm(np, 0.0), wp(np, 0.0), wa(np, 0.0);
  const double amp = 1e-6, t_from = 450, t_end = 600;
  double seconds = 0;
  for (int run = 0; run < nw; ++run) {
    const auto t0 = std::chrono::steady_clock::now();
    cfd::ChannelDns dns(o);
    std::vector<Eigen::VectorXd> shapes;
    std::vector<double> wj;
    for (int j = 0; j < na; ++j) {
      cfd::PanelPairGeometry g;
      g.x0 = pairs[std::size_t(j)];
      g.edge_width = edge;
      shapes.push_back(cfd::panel_pair_shape(dns, g));
      wj.push_back(omega[std::size_t((j + run) % nw)]);
    }
    const auto probe = dns.wall_probe(points);
    // normal equations of the fit [1, cos w_j t, sin w_j t]_j over t in [t_from, t_end]
    const int nb = 1 + 2 * na;
    Eigen::MatrixXd N = Eigen::MatrixXd::Zero(nb, nb), rhs = Eigen::MatrixXd::Zero(nb, np);
    while (dns.time() < t_end - 1e-9) {
      Eigen::VectorXd wall = Eigen::VectorXd::Zero(dns.nx());
      for (int j = 0; j < na; ++j) wall += amp * std::sin(wj[std::size_t(j)] * (dns.time() + o.dt)) * shapes[std::size_t(j)];
      dns.set_lower_wall(wall);
      dns.step();
      if (dns.time() < t_from - 1e-9) continue;
      Eigen::VectorXd b(nb);
      b(0) = 1;
      for (int j = 0; j < na; ++j) b(1 + 2 * j) = std::cos(wj[std::size_t(j)] * dns.time()), b(2 + 2 * j) = std::sin(wj[std::size_t(j)] * dns.time());
      N += b * b.transpose();
      rhs += b * dns.wall_shear_at(probe).transpose();
    }
    if (!dns.finite()) std::fprintf(stderr, "the run diverged\n"), std::exit(1);
    const Eigen::MatrixXd c = N.ldlt().solve(rhs);
    for (int i = 0; i < np; ++i) {
      // the responses of this point that matter: within a factor 10 of the largest over the pairs
      // (the upstream influence of a pair on a point far upstream of it is evanescent, 1e-6 of it)
      double hmax = 0;
      for (int j = 0; j < na; ++j) hmax = std::max(hmax, std::abs(linear((j + run) % nw, points[std::size_t(i)] - pairs[std::size_t(j)])));
      for (int j = 0; j < na; ++j) {
        const int q = (j + run) % nw;
        // q = a sin(w t) has q_hat = -j a; tau = Re[H q_hat e^{jwt}] = a (Im H cos + Re H sin)
        const cd h(c(2 + 2 * j, i) / amp, c(1 + 2 * j, i) / amp);
        const cd ref = linear(q, points[std::size_t(i)] - pairs[std::size_t(j)]);
        wa[std::size_t(i)] = std::max(wa[std::size_t(i)], std::abs(h - ref) / hmax);
        if (std::abs(ref) < 0.1 * hmax) continue;
        const cd r = h / ref;
        const double dm = std::abs(r) - 1, dp = std::arg(r) * 180 / kPi;
        if (std::abs(dm) > std::abs(wm[std::size_t(i)])) wm[std::size_t(i)] = dm;
        if (std::abs(dp) > std::abs(wp[std::size_t(i)])) wp[std::size_t(i)] = dp;
      }
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    seconds += s;
    std::printf("run %d of %d (pairs at omega %.3f %.3f %.3f %.3f): %.0f s\n", run + 1, nw, wj[0], wj[1], wj[2], wj[3], s);
    std::fflush(stdout);
  }
  std::printf("\n%d x %d grid, dt %.3f, panel edge width %.3f; every pair at omega 0.17 .. 0.27; worst over pairs and "
              "frequencies:\n", nx, ny, o.dt, edge);
  std::printf("(magnitude and phase over the responses within a factor 10 of the point's largest; the complex error\n"
              " |H - H_lin| over all four pairs, relative to that largest response)\n");
  std::printf("%-22s %9s %14s %12s %16s\n", "point", "x", "|H|/|H_lin|-1", "phase (deg)", "|H-H_lin|/max");
  for (int i = 0; i < np; ++i)
    std::printf("%-22s %9.4f %+14.4f %+12.3f %16.4f\n", names[i], points[std::size_t(i)], wm[std::size_t(i)], wp[std::size_t(i)],
                wa[std::size_t(i)]);
  std::printf("total %.0f s (%.1f s per run)\n", seconds, seconds / nw);
  return 0;
}
