// Verification of the channel stage (paper Section II-A, Figs. 3–5).
//
// Independent references: the three solvers against each other (star and fast against the
// banded direct solve of the same finite channel), the Orr–Sommerfeld solver of the
// stability stage (a different discretisation: Chebyshev collocation, no x-grid), and the
// paper's physical statements (growth 1.08 per 2 pi at omega = 0.22, growth band ~[0.17, 0.27]).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "hinflow/channel/freqresp.hpp"
#include "hinflow/channel/modes.hpp"
#include "hinflow/stability/orr_sommerfeld.hpp"

using namespace hinflow::channel;

namespace {

ModelParameters small(double padding_pi, const std::string& actuator = "pair") {
  ModelParameters p;
  p.chebyshev_order = 16;
  p.delta = M_PI / 50;
  p.padding = padding_pi * M_PI;
  p.data_begin = 0;
  p.data_end = 30 * M_PI;
  p.actuator = actuator;
  return p;
}

FrequencyResponseData run(const ChannelModel& m, const std::vector<double>& w, FreqRespMethod method) {
  FreqRespOptions o;
  o.method = method;
  o.progress = false;
  return frequency_response(m, w, o);
}

// max_p |A(k,p) - B(k,p)| / max_p |B(k,p)|, worst over k.
double rel_error(const Eigen::MatrixXcd& A, const Eigen::MatrixXcd& B) {
  double worst = 0;
  for (int k = 0; k < B.rows(); ++k)
    worst = std::max(worst, (A.row(k) - B.row(k)).cwiseAbs().maxCoeff() / B.row(k).cwiseAbs().maxCoeff());
  return worst;
}

// Growth per 2 pi and wavenumber of row k along x (relative to x0) in [a, b].
DownstreamFit downstream_fit(const FrequencyResponseData& d, int k, double a, double b) {
  std::vector<std::complex<double>> g(d.x.size());
  for (std::size_t p = 0; p < d.x.size(); ++p) g[p] = d.G(k, static_cast<Eigen::Index>(p));
  return fit_downstream(d.x, g, a, b);
}

}  // namespace

TEST(ChannelSolvers, StarMatchesDirect) {
  for (const char* act : {"pair", "single"}) {
    ChannelModel m(small(20, act));
    std::vector<double> w = {0.05, 0.22, 0.5, 1.5};
    auto S = run(m, w, FreqRespMethod::Star), D = run(m, w, FreqRespMethod::Direct);
    double e = rel_error(S.G, D.G);
    std::printf("[%s] star vs direct: max relative difference %.3e\n", act, e);
    EXPECT_LT(e, 1e-9);  // measured 3.6e-10 (pair), 2.6e-10 (single)
  }
}

TEST(ChannelSolvers, FastMatchesDirectAndDifferenceShrinksWithPadding) {
  std::vector<double> w = {0.05, 0.22, 0.5, 1.5};
  for (const char* act : {"pair", "single"}) {
    double prev = 1e300;
    for (double pad : {20.0, 40.0, 60.0}) {
      ChannelModel m(small(pad, act));
      auto F = run(m, w, FreqRespMethod::Fast), D = run(m, w, FreqRespMethod::Direct);
      double e = rel_error(F.G, D.G);
      std::printf("[%s] padding %.0f pi: fast vs direct max relative difference %.3e\n", act, pad, e);
      // The fast method is exact for an infinite channel; the finite channel differs by the
      // reflections from its far ends, which decay with the padding.
      EXPECT_LT(e, prev);
      prev = e;
      // measured (pair, single): 5.3e-5, 4.2e-5 at 20 pi; 1.5e-7, 1.3e-7 at 40 pi; 4.2e-10, 3.6e-10 at 60 pi
      EXPECT_LT(e, pad < 30 ? 5e-4 : pad < 50 ? 1e-6 : 3e-9);
    }
  }
}

TEST(ChannelSolvers, FastMatchesDirectAtPaperResolutionPointwise) {
  // Full M = 40, delta = pi/50 model on a shortened channel (cost of the direct solve).
  ModelParameters p;
  p.padding = 40 * M_PI;
  p.data_end = 40 * M_PI;
  ChannelModel m(p);
  std::vector<double> w = {0.22};
  auto F = run(m, w, FreqRespMethod::Fast), D = run(m, w, FreqRespMethod::Direct);
  double worst = 0, scale = D.G.cwiseAbs().maxCoeff();
  for (Eigen::Index i = 0; i < D.G.cols(); ++i) worst = std::max(worst, std::abs(F.G(0, i) - D.G(0, i)) / scale);
  std::printf("M=40, delta=pi/50, padding 40 pi: fast vs direct %.3e (relative to max |G|)\n", worst);
  EXPECT_LT(worst, 5e-9);  // measured 8.1e-10
}

TEST(ChannelPhysics, DownstreamGrowthAndWavenumberAtOmega022) {
  // The fast method builds G from the discrete spatial modes, so it is checked here against
  // methods that do not use them: the paper's star products of the same finite channel, and
  // the Orr–Sommerfeld TS mode of the stability stage (Chebyshev collocation, no x-grid; the
  // model's central differences (10) differ from it by O(delta^2)).
  ModelParameters p;  // the paper's configuration
  ChannelModel m(p);
  auto d = run(m, {0.22}, FreqRespMethod::Fast);
  auto s = run(m, {0.22}, FreqRespMethod::Star);
  auto fit = downstream_fit(d, 0, 40 * M_PI, 90 * M_PI);
  auto fit_star = downstream_fit(s, 0, 40 * M_PI, 90 * M_PI);
  const auto os = hinflow::stability::OrrSommerfeld(1e4).spatial_mode({0.22, 0.0});
  std::printf("omega = 0.22: fast: growth %.7f per 2 pi, alpha_r %.8f; star: %.7f, %.8f; Orr-Sommerfeld: %.7f, %.8f\n",
              fit.growth_per_2pi, fit.alpha_r, fit_star.growth_per_2pi, fit_star.alpha_r, os.growth_per_2pi(),
              os.alpha.real());
  std::printf("  fast - star: %.2e, %.2e; fast - Orr-Sommerfeld: %.2e, %.2e\n", fit.growth_per_2pi - fit_star.growth_per_2pi,
              fit.alpha_r - fit_star.alpha_r, fit.growth_per_2pi - os.growth_per_2pi(), fit.alpha_r - os.alpha.real());
  EXPECT_NEAR(fit.growth_per_2pi, 1.08, 0.005);  // the paper: "about 1.08 per 2 pi" (two decimals); measured 1.08018
  EXPECT_NEAR(fit.growth_per_2pi, fit_star.growth_per_2pi, 5e-10);  // measured 5.1e-11
  EXPECT_NEAR(fit.alpha_r, fit_star.alpha_r, 5e-11);                 // measured 7.8e-12
  EXPECT_NEAR(fit.growth_per_2pi, os.growth_per_2pi(), 2e-4);        // measured 2.5e-5 (O(delta^2))
  EXPECT_NEAR(fit.alpha_r, os.alpha.real(), 2e-3);                   // measured 3.8e-4 (O(delta^2))
  // Phase change over x = 170 (the paper quotes about 9240 degrees from Orr–Sommerfeld).
  std::printf("phase change over x = 170: %.0f degrees\n", fit.alpha_r * 170 * 180 / M_PI);
}

TEST(ChannelPhysics, BandOfDownstreamGrowth) {
  ModelParameters p;
  ChannelModel m(p);
  auto growth = [&](double w) {
    auto d = run(m, {w}, FreqRespMethod::Fast);
    return downstream_fit(d, 0, 40 * M_PI, 90 * M_PI).growth_per_2pi;
  };
  auto edge = [&](double lo, double hi) {  // bisection on growth = 1
    bool lo_grows = growth(lo) > 1;
    for (int i = 0; i < 14; ++i) {
      double mid = 0.5 * (lo + hi);
      if ((growth(mid) > 1) == lo_grows) lo = mid;
      else hi = mid;
    }
    return 0.5 * (lo + hi);
  };
  ASSERT_GT(growth(0.22), 1.0);
  ASSERT_LT(growth(0.12), 1.0);
  ASSERT_LT(growth(0.35), 1.0);
  double a = edge(0.12, 0.22), b = edge(0.22, 0.35);
  std::printf("band of downstream growth: [%.4f, %.4f]\n", a, b);
  // the paper gives two digits (rounding 0.005); measured 0.1696, 0.2698
  EXPECT_NEAR(a, 0.170, 0.005);
  EXPECT_NEAR(b, 0.270, 0.005);
}

TEST(ChannelPhysics, UpstreamOfThePanelsTheResponseDecays) {
  ModelParameters p;
  ChannelModel m(p);
  auto d = run(m, {0.1, 0.22, 0.5}, FreqRespMethod::Fast);
  for (Eigen::Index k = 0; k < d.G.rows(); ++k) {
    auto window_max = [&](double b) {  // max |G| over x - x0 in [b - 2 pi, b]
      double v = 0;
      for (std::size_t i = 0; i < d.x.size(); ++i)
        if (d.x[i] >= b - 2 * M_PI && d.x[i] <= b) v = std::max(v, std::abs(d.G(k, static_cast<Eigen::Index>(i))));
      return v;
    };
    double m1 = window_max(-1 * M_PI), m2 = window_max(-5 * M_PI), m3 = window_max(-9 * M_PI);
    std::printf("omega %.2f: max |G| upstream of the panels over 2 pi windows ending at x0 - pi, -5 pi, -9 pi: %.3e %.3e %.3e\n",
                d.omega[static_cast<std::size_t>(k)], m1, m2, m3);
    EXPECT_LT(m2, 0.1 * m1);
    EXPECT_LT(m3, 0.1 * m2);
  }
}

TEST(ChannelModelTest, DiscreteTsWavenumberConvergesAtSecondOrderInDelta) {
  hinflow::stability::OrrSommerfeld os(1e4);
  const auto ref = os.spatial_mode({0.22, 0.0}).alpha;
  std::vector<double> err;
  for (double n : {12.5, 25.0, 50.0, 100.0}) {
    ModelParameters p;
    p.delta = M_PI / n;
    p.padding = 10 * M_PI;
    p.data_end = 10 * M_PI;
    ChannelModel m(p);
    SpatialModes modes(m, 0, {0.0, 0.22});
    auto a = modes.alpha(modes.least_stable_downstream());
    err.push_back(std::abs(a - ref));
    std::printf("delta = pi/%.1f: alpha_TS = %.8f%+.8fi, |error| vs Orr-Sommerfeld %.3e\n", n, a.real(), a.imag(), err.back());
  }
  for (std::size_t i = 1; i < err.size(); ++i) {
    double order = std::log2(err[i - 1] / err[i]);
    std::printf("observed order %.3f\n", order);
    EXPECT_NEAR(order, 2.0, 0.1);
  }
}

// Briggs–Bers by brute force: follow every eigenvalue from Re s = 0.05 (all downstream modes inside
// the unit circle) to Re s = 0 in small steps and count the modes SpatialModes classifies otherwise.
int continuation_mismatches(const ChannelModel& m, double w) {
  SpatialModes ref(m, 0, {0.0, w});
  const int n = ref.count();
  SpatialModes start(m, 0, {0.05, w});
  Eigen::VectorXcd track = start.lambda();
  std::vector<bool> down(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) down[static_cast<std::size_t>(j)] = std::abs(track(j)) < 1;
  for (int step = 1; step <= 200; ++step) {
    double sigma = 0.05 * (1 - step / 200.0);
    SpatialModes cur(m, 0, {sigma, w});
    Eigen::VectorXcd next(n);
    std::vector<bool> used(static_cast<std::size_t>(n), false);
    for (int j = 0; j < n; ++j) {  // nearest-neighbour matching
      int best = -1;
      for (int i = 0; i < n; ++i)
        if (!used[static_cast<std::size_t>(i)] && (best < 0 || std::abs(cur.lambda()(i) - track(j)) < std::abs(cur.lambda()(best) - track(j)))) best = i;
      used[static_cast<std::size_t>(best)] = true;
      next(j) = cur.lambda()(best);
    }
    track = next;
  }
  int mismatches = 0;
  for (int j = 0; j < n; ++j) {
    int best = 0;
    for (int i = 0; i < n; ++i)
      if (std::abs(ref.lambda()(i) - track(j)) < std::abs(ref.lambda()(best) - track(j))) best = i;
    if (ref.downstream(best) != down[static_cast<std::size_t>(j)]) ++mismatches;
  }
  std::printf("Re %.0f, omega %.6f: %d of %d modes classified differently from the continuation\n",
              m.parameters().re, w, mismatches, n);
  return mismatches;
}

TEST(ChannelModelTest, CausalSplitMatchesContinuationFromLargeGrowthRate) {
  ModelParameters p;
  p.chebyshev_order = 16;
  ChannelModel m(p);
  for (double w : {0.22, 0.43}) EXPECT_EQ(continuation_mismatches(m, w), 0);
}

// At Re = 9250, omega = 0.228033 (a design's analysis point on the 17-point Re grid) two saw-tooth
// modes (alpha ~ pi / delta) nearly coincide just outside the unit circle; the eigenvector formula
// gave one of them a small inward drift, so the split counted 43 downstream modes instead of 42
// and the design stopped. The paper's resolution, against the continuation.
TEST(ChannelModelTest, CausalSplitHoldsWhereSawToothModesNearlyCoincide) {
  ModelParameters p;  // chebyshev_order 40, delta = pi / 50: the paper's
  p.re = 9250;
  ChannelModel m(p);
  EXPECT_EQ(continuation_mismatches(m, 0.228033), 0);
}

TEST(ChannelModelTest, ResponseDoesNotDependOnTheLifting) {
  // The physical shear does not depend on the lifting f(y); discretely the two liftings give
  // the same Galerkin space for Phi + q l f, up to the x-differencing of l.
  ModelParameters a = small(40), b = small(40);
  b.lifting = "quartic";
  auto A = run(ChannelModel(a), {0.22, 0.5}, FreqRespMethod::Fast);
  auto B = run(ChannelModel(b), {0.22, 0.5}, FreqRespMethod::Fast);
  // Compare downstream of the panels (away from the panel edges, where l is singular).
  double worst = 0, scale = A.G.cwiseAbs().maxCoeff();
  for (std::size_t i = 0; i < A.x.size(); ++i)
    if (A.x[i] > 5 * M_PI)
      for (int k = 0; k < 2; ++k) worst = std::max(worst, std::abs(A.G(k, static_cast<Eigen::Index>(i)) - B.G(k, static_cast<Eigen::Index>(i))) / scale);
  std::printf("cubic vs quartic lifting downstream: %.3e\n", worst);
  EXPECT_LT(worst, 2e-12);  // measured 1.9e-13
}
