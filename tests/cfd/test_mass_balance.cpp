// Mass balance of the wall transpiration: the channel's flow
// rate Q(x) = int u' dy (Clenshaw–Curtis quadrature of the u' field written to fields.h5, i.e. of the
// solver's velocity) at every grid point x must equal the volume flux injected through the lower wall
// upstream of x, computed independently of the solver's wall data:
//   1. the proportional law (33) with its net mass flux, as printed: v_w = -k tau on a window
//      [x_s, x_e] (k > 0, the printed sign, below its stability threshold, so that the run is stable);
//      the reference is the law applied to the wall shear written to simulation.h5 and integrated by
//      its own trapezoidal rule, I(x) = int_0^x v_w dx. Q(x) - Q(0) follows I(x) through the window
//      (profile error), rises across it by Q_inj = I(x_e) (rise), stays constant from x_e to the
//      outflow x = L (inside the profile error), and returns to its inlet value Q(0) inside the fringe
//      (back): the injected volume leaves through the fringe, where the wall takes it out again.
//   2. a zero-net-flux panel pair (eq. (20)) driven open loop with q(t) = A sin(omega t) (the upstream
//      disturbance pair): the reference is analytic, Q(x) - Q(0) = -q(t) l(x), l of eq. (20)
//      (dl/dx = +1 on the first panel, -1 on the second): each panel's flux, with its sign, and nothing
//      left downstream of the pair.
// Both hold to the error of the Fourier representation of the wall value (the solver imposes its
// 2/3-rule truncation), which falls with the grid: spectrally for a tapered window, slowly for the
// sharp window as printed and for the pair's sharp panels (the kinks of l and the jumps of v_w are not
// representable). Law: three grids (192, 384, 768 points over 24 pi), both windows; pair: 384 and 768.
// Deterministic (no random input).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

#include <fmt/format.h>

#include "hinflow/cfd/simulate.hpp"
#include "hinflow/io/config.hpp"
#include "hinflow/io/h5.hpp"
#include "hinflow/numerics/chebyshev.hpp"

using namespace hinflow;
constexpr double kPi = std::numbers::pi;

namespace {

// Clenshaw–Curtis weights on the Chebyshev–Lobatto nodes y_j = cos(pi j / N): int p dy exactly for
// polynomials of degree <= N (the solver's representation in y).
Eigen::VectorXd clenshaw_curtis(const Eigen::VectorXd& y) {
  const int n = int(y.size());
  Eigen::MatrixXd V(n, n);  // V(j, m) = T_m(y_j)
  for (int j = 0; j < n; ++j)
    for (int m = 0; m < n; ++m) V(j, m) = numerics::chebyshev_T(m, y(j));
  Eigen::VectorXd iT(n);  // int_{-1}^{1} T_m dy
  for (int m = 0; m < n; ++m) iT(m) = (m % 2 == 1) ? 0.0 : 2.0 / (1.0 - double(m) * m);
  return V.transpose().partialPivLu().solve(iT);
}

struct Balance {
  double rise = 0, profile = 0, back = 0;  // each relative to the injection, worst of two instants
};

// Runs the law on nx x 25 points (16 pi + 8 pi fringe) and measures the balance 1 at t = 10 and 20.
// Runs the [cfd] configuration into dir (every key known, no divergence expected).
void simulate_in(const std::filesystem::path& dir, io::Config& cfg) {
  const auto sim = cfd::read_simulation_config(cfg);
  cfg.check_unknown({"cfd"}, {"cfd"});
  cfd::RunOptions opt;
  opt.out_dir = dir.string();
  opt.progress = false;
  const auto res = cfd::run_simulation(sim, opt, cfg.resolved_toml());
  EXPECT_FALSE(res.diverged) << res.message;
}

Balance run(int nx, double taper) {
  const auto dir = std::filesystem::temp_directory_path() / ("hinflow_cfd_test_mass_balance_" + std::to_string(nx));
  std::filesystem::remove_all(dir);
  const double xs = 3 * kPi, xe = 11 * kPi, k = 0.001;
  auto cfg = io::Config::from_string(
      "[cfd]\nre = 1e4\ndt = 0.05\nt_end = 20.0\nlength = " + std::to_string(16 * kPi) +
      "\nthreads = 1\n[cfd.grid]\nnx = " + std::to_string(nx) + "\nny = 25\n[cfd.fringe]\nlength = " + std::to_string(8 * kPi) +
      "\n[cfd.inflow]\nalpha_r = [1.0]\namplitude = [1e-3]\nos_n = 60\n"
      "[cfd.control]\ntype = \"proportional\"\nk = " + std::to_string(k) + "\nx_start = " + std::to_string(xs) +
      "\nx_end = " + std::to_string(xe) + "\ntaper = " + std::to_string(taper) + "\nzero_mass_flux = false\n"
      "[cfd.output]\nseries_every = 1\nwall_times = [10.0, 20.0]\nfield_times = [10.0, 20.0]\n");
  simulate_in(dir, cfg);

  io::H5Reader s((dir / "simulation.h5").string()), f((dir / "fields.h5").string());
  const auto x = s.read("/wall/x"), y = f.read("/y");
  const auto shear = s.read("/wall/shear");
  const int n = int(x.size()), ny = int(y.size());
  const double dx = x[1] - x[0], L = 16 * kPi;
  const Eigen::VectorXd w = clenshaw_curtis(Eigen::Map<const Eigen::VectorXd>(y.data(), ny));
  auto ramp = [](double a) { return a <= 0 ? 0.0 : a >= 1 ? 1.0 : 1.0 / (1.0 + std::exp(1.0 / (a - 1.0) + 1.0 / a)); };
  Balance b;
  for (int snap = 0; snap < 2; ++snap) {
    // the law's injection from the written shear (its own trapezoidal rule; v_w = 0 off the window)
    auto v = [&](int j) {
      if (x[j] < xs || x[j] > xe) return 0.0;
      const double wt = taper > 0 ? ramp((x[j] - xs) / taper) * ramp((xe - x[j]) / taper) : 1.0;
      return -k * wt * shear[std::size_t(snap) * n + j];
    };
    double qinj = 0;
    for (int i = 1; i < n; ++i) qinj += 0.5 * dx * (v(i - 1) + v(i));
    // flow rate from the u' field (stored (ny, nx) row-major)
    const auto u = f.read(fmt::format("/snap{:04d}/u_pert", snap));
    auto Q = [&](int i) {
      double q = 0;
      for (int j = 0; j < ny; ++j) q += w(j) * u[std::size_t(j) * n + i];
      return q;
    };
    int ib = 0, ia = 0, iL = 0;
    for (int i = 0; i < n; ++i) {
      if (x[i] < xs) ib = i;
      if (x[i] <= xe) ia = i + 1;
      if (x[i] < L) iL = i;
    }
    // Q(x) - Q(0) against the injected flux I(x) upstream of x, at every grid point of [0, L]
    double profile = 0, inj = 0;
    for (int i = 1; i <= iL; ++i) {
      inj += 0.5 * dx * (v(i - 1) + v(i));
      profile = std::max(profile, std::abs(Q(i) - Q(0) - inj));
    }
    const double rise = Q(ia) - Q(ib), back = Q(n - 1) - Q(0);
    std::printf("nx = %d, taper %.2f, t = %s: injected by the law %.6e; flow-rate rise across the window %.6e "
                "(rel. diff %.2e); max |Q(x) - Q(0) - I(x)| on [0, L] %.2e; Q(Lx - dx) - Q(0) = %.2e "
                "(all relative to the injection)\n",
                n, taper, snap ? "20" : "10", qinj, rise, std::abs(rise / qinj - 1), profile / std::abs(qinj),
                back / std::abs(qinj));
    EXPECT_GT(std::abs(qinj), 1e-9);  // a real net flux
    b.rise = std::max(b.rise, std::abs(rise / qinj - 1));
    b.profile = std::max(b.profile, profile / std::abs(qinj));
    b.back = std::max(b.back, std::abs(back / qinj));
  }
  std::filesystem::remove_all(dir);
  return b;
}

}  // namespace

TEST(MassBalance, NetFluxOfTheProportionalLawLeavesThroughTheFringe) {
  Balance sharp[3], smooth[3];
  const int grids[3] = {192, 384, 768};
  for (int g = 0; g < 3; ++g) sharp[g] = run(grids[g], 0.0), smooth[g] = run(grids[g], kPi / 2);
  // The law's injection is in the flow, at every x, to the error of the wall value's Fourier
  // representation (the solver imposes its 2/3-rule truncation), which falls with the grid:
  // spectrally for the tapered window (profile error measured 7.7e-3,
  // 9.4e-4, 4.5e-5), slowly for the sharp
  // one, whose jump of v_w at the window ends is not representable (measured 8.8e-3, 4.9e-3, 2.7e-3).
  EXPECT_LT(smooth[1].profile, 0.2 * smooth[0].profile);
  EXPECT_LT(smooth[2].profile, 0.2 * smooth[1].profile);
  EXPECT_LT(smooth[2].rise, 3e-4);     // measured 3.0e-5
  EXPECT_LT(smooth[2].profile, 2e-4);  // measured 4.5e-5
  EXPECT_LT(smooth[2].back, 1.3e-4);   // measured 1.3e-5
  EXPECT_LT(sharp[2].profile, sharp[1].profile);
  EXPECT_LT(sharp[1].profile, sharp[0].profile);
  EXPECT_LT(sharp[2].profile, 2.5e-2);  // measured 2.7e-3
}

namespace {

// The disturbance pair (x0 = 6 pi, panels pi/2 long, pi apart) driven with q = A sin(omega t), no inlet
// modes, on nx x 25 points; max over x in [0, L] and over t = 10, 20 of |Q(x) - Q(0) + q(t) l(x)|,
// relative to |q(t)| * panel length (the flux through one panel at that instant).
double pair_balance(int nx) {
  const auto dir = std::filesystem::temp_directory_path() / ("hinflow_cfd_test_mass_balance_pair_" + std::to_string(nx));
  std::filesystem::remove_all(dir);
  const double x0 = 6 * kPi, lp = kPi / 2, spacing = kPi, amp = 1e-4, omega = 0.25, L = 16 * kPi;
  auto cfg = io::Config::from_string(
      "[cfd]\nre = 1e4\ndt = 0.05\nt_end = 20.0\nlength = " + std::to_string(L) + "\nthreads = 1\n[cfd.grid]\nnx = " +
      std::to_string(nx) + "\nny = 25\n[cfd.fringe]\nlength = " + std::to_string(8 * kPi) +
      "\n[cfd.inflow]\nalpha_r = []\namplitude = []\n"
      "[cfd.disturbance_pair]\nenabled = true\nx0 = " + fmt::format("{:.17g}", x0) + "\npanel_length = " +
      fmt::format("{:.17g}", lp) + "\nspacing = " + fmt::format("{:.17g}", spacing) + "\nomega = " +
      fmt::format("{:.17g}", omega) + "\namplitude = " + fmt::format("{:.17g}", amp) +
      "\n[cfd.output]\nseries_every = 1\nwall_times = [10.0, 20.0]\nfield_times = [10.0, 20.0]\n");
  simulate_in(dir, cfg);
  io::H5Reader f((dir / "fields.h5").string());
  const auto y = f.read("/y");
  const int ny = int(y.size());
  const Eigen::VectorXd w = clenshaw_curtis(Eigen::Map<const Eigen::VectorXd>(y.data(), ny));
  // l(x) of eq. (20): up by 1 per unit length on [x0 - lp, x0], down on [x0 - lp + spacing, x0 + spacing]
  auto l = [&](double x) {
    const double a = x0 - lp, b = a + spacing;
    return std::clamp(x - a, 0.0, lp) - std::clamp(x - b, 0.0, lp);
  };
  double worst = 0, qmax = 0;
  for (int snap = 0; snap < 2; ++snap) {
    const double t = 10.0 * (snap + 1), q = amp * std::sin(omega * t);
    const auto u = f.read(fmt::format("/snap{:04d}/u_pert", snap));
    auto Q = [&](int i) {
      double s = 0;
      for (int j = 0; j < ny; ++j) s += w(j) * u[std::size_t(j) * nx + i];
      return s;
    };
    double err = 0;
    for (int i = 0; i < nx; ++i) {
      const double xi = i * (L + 8 * kPi) / nx;
      if (xi > L) break;
      err = std::max(err, std::abs(Q(i) - Q(0) + q * l(xi)));
      qmax = std::max(qmax, std::abs(Q(i) - Q(0)));
    }
    std::printf("pair, nx = %d, t = %.0f: q = %.4e, max |Q(x) - Q(0) + q l(x)| on [0, L] = %.2e of |q| * panel length; "
                "max |Q(x) - Q(0)| = %.4e\n", nx, t, q, err / std::abs(q * lp), qmax);
    worst = std::max(worst, err / std::abs(q * lp));
  }
  EXPECT_GT(qmax, 0.5 * amp * lp);  // the pair moves fluid (|q(10)| = 0.60 A, |q(20)| = 0.96 A)
  std::filesystem::remove_all(dir);
  return worst;
}

}  // namespace

TEST(MassBalance, ZeroNetFluxPairMovesTheFluxOfEachPanel) {
  const double coarse = pair_balance(384), fine = pair_balance(768);
  // The kinks of l(x) (jumps of v_w at the panel ends) are not representable: the error falls
  // slowly with the grid (measured 1.19e-2 on 384 points, 5.75e-3 on 768, the same
  // at both instants: the wall value's representation, not the flow).
  EXPECT_LT(fine, 0.6 * coarse);  // measured 0.48
  EXPECT_LT(fine, 3e-2);          // measured 5.75e-3
}
