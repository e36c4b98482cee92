// Mass balance of the proportional law (33) with its net mass flux, as printed (issue 10, item 1).
//
// The law v_w = -k tau on a sharp window [x_s, x_e] injects (k < 0 at high shear: blows; here the
// printed sign k > 0, below its stability threshold, so that the run is stable) a net volume flux
// Q_inj = int_window v_w dx through the lower wall. Through the whole simulation driver (implicit
// coupling, wall values closed in the fringe), at two instants:
//   1. the flow rate Q(x) = int u' dy (Clenshaw–Curtis quadrature of the u' field written to
//      fields.h5) rises across the window by Q_inj computed from the law and the wall shear written
//      to simulation.h5 (trapezoidal rule, the law's own rule): the injected mass is in the flow;
//   2. Q(x) is constant from x_e to the outflow x = L (no other source), and returns to its inlet
//      value Q(0) inside the fringe, where the wall takes the injected mass out again; the solver's
//      wall velocity integrates to zero over the period (everything injected leaves).
// 1-2 hold to the error of the Fourier representation of the wall value (the solver imposes its
// 2/3-rule truncation), which falls with the grid: spectrally for a tapered window, slowly for the
// sharp window as printed (the jump of v_w at its ends is not representable); the period integral
// is zero to round-off. Three grids (192, 384, 768 points over 24 pi), both windows.
// Deterministic (no random input).
#include <gtest/gtest.h>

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
  double rise = 0, plateau = 0, back = 0, wall_total = 0;  // each relative to the injection, worst of two instants
};

// Runs the law on nx x 25 points (16 pi + 8 pi fringe) and measures the balances 1-2 at t = 10 and 20.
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
  const auto sim = cfd::read_simulation_config(cfg);
  cfg.check_unknown({"cfd"}, {"cfd"});
  cfd::RunOptions opt;
  opt.out_dir = dir.string();
  opt.progress = false;
  const auto res = cfd::run_simulation(sim, opt, cfg.resolved_toml());
  EXPECT_FALSE(res.diverged) << res.message;

  io::H5Reader s((dir / "simulation.h5").string()), f((dir / "fields.h5").string());
  const auto x = s.read("/wall/x"), y = f.read("/y");
  const auto shear = s.read("/wall/shear"), vw = s.read("/wall/v");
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
    double wall_total = 0, plateau = 0;
    for (int i = 0; i < n; ++i) wall_total += dx * vw[std::size_t(snap) * n + i];
    for (int i = ia; i <= iL; ++i) plateau = std::max(plateau, std::abs(Q(i) - Q(ia)));
    const double rise = Q(ia) - Q(ib), back = Q(n - 1) - Q(0);
    std::printf("nx = %d, taper %.2f, t = %s: injected by the law %.6e; flow-rate rise across the window %.6e "
                "(rel. diff %.2e); max |Q(x) - Q(x_e)| on [x_e, L] %.2e; Q(Lx - dx) - Q(0) = %.2e; wall velocity "
                "integral over the period %.2e (all relative to the injection)\n",
                n, taper, snap ? "20" : "10", qinj, rise, std::abs(rise / qinj - 1), plateau / std::abs(qinj),
                back / std::abs(qinj), wall_total / std::abs(qinj));
    EXPECT_GT(std::abs(qinj), 1e-9);  // a real net flux
    b.rise = std::max(b.rise, std::abs(rise / qinj - 1));
    b.plateau = std::max(b.plateau, plateau / std::abs(qinj));
    b.back = std::max(b.back, std::abs(back / qinj));
    b.wall_total = std::max(b.wall_total, std::abs(wall_total / qinj));
  }
  std::filesystem::remove_all(dir);
  return b;
}

}  // namespace

TEST(MassBalance, NetFluxOfTheProportionalLawLeavesThroughTheFringe) {
  Balance sharp[3], smooth[3];
  const int grids[3] = {192, 384, 768};
  for (int g = 0; g < 3; ++g) sharp[g] = run(grids[g], 0.0), smooth[g] = run(grids[g], kPi / 2);
  for (int g = 0; g < 3; ++g) {
    // Everything injected leaves through the fringe: the applied wall velocity integrates to zero over
    // the period (measured <= 3.8e-15 of the injection).
    EXPECT_LT(sharp[g].wall_total, 3e-14);
    EXPECT_LT(smooth[g].wall_total, 3e-14);
  }
  // The law's injection is in the flow to the error of the wall value's Fourier representation (the
  // solver imposes its 2/3-rule truncation), which falls with the grid: spectrally for the tapered
  // window (plateau ripple measured 1.2e-2, 7.9e-4, 2.2e-5), slowly for the sharp one, whose jump of
  // v_w at the window ends is not representable (measured 9.4e-3, 6.6e-3, 3.7e-3).
  EXPECT_LT(smooth[1].plateau, 0.2 * smooth[0].plateau);
  EXPECT_LT(smooth[2].plateau, 0.2 * smooth[1].plateau);
  EXPECT_LT(smooth[2].rise, 3e-4);     // measured 3.0e-5
  EXPECT_LT(smooth[2].plateau, 2e-4);  // measured 2.2e-5
  EXPECT_LT(smooth[2].back, 1.3e-4);   // measured 1.3e-5
  EXPECT_LT(sharp[2].plateau, sharp[1].plateau);
  EXPECT_LT(sharp[1].plateau, sharp[0].plateau);
  EXPECT_LT(sharp[2].plateau, 3e-2);  // measured 3.7e-3
}
