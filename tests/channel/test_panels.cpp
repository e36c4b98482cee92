// The smoothed panel profile (channel.panel_edge_width, cfd.actuators.edge_width): the wall
// streamfunction l(x) of a panel [a, b] of slope 1 with each edge of dl/dx spread over a width e,
// against its closed form properties: the flux l(far) = b - a and the panel's centre (first
// moment of dl/dx) do not depend on e; dl/dx (by central differences) rises from 0 to 1 across
// [a - e/2, a + e/2] and is the top hat outside; e = 0 is eq. (20) exactly; and the far-field
// response of the linear model changes by O(e^2) (the smoothing is a convolution with a kernel of
// second moment ~ e^2).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "hinflow/channel/freqresp.hpp"
#include "hinflow/channel/model.hpp"

using namespace hinflow;

namespace {
double l(double x, double a, double b, double e) {
  return channel::panel_ramp_integral(x, a, e) - channel::panel_ramp_integral(x, b, e);
}
}  // namespace

TEST(PanelProfile, SmoothedEdgesKeepFluxAndCentre) {
  const double a = 1.0, b = 1.0 + M_PI / 2;
  for (double e : {0.0, 0.1, 0.4, M_PI / 2}) {
    EXPECT_NEAR(l(b + e, a, b, e), b - a, 1e-14) << e;  // the flux, past the panel
    EXPECT_EQ(l(a - e / 2 - 1e-9, a, b, e), 0.0) << e;
    // centre: int x dl/dx dx = [x l] - int l dx over a range that holds the panel (midpoint rule, h = 1e-4)
    const double lo = a - 1, hi = b + 1;
    const int n = 40000;
    const double h = (hi - lo) / n;
    double il = 0;
    for (int i = 0; i < n; ++i) il += l(lo + (i + 0.5) * h, a, b, e) * h;
    const double centre = (hi * l(hi, a, b, e) - il) / (b - a);
    std::printf("e = %.3f: flux %.15f, centre - (a + b)/2 = %.2e\n", e, l(b + e, a, b, e), centre - 0.5 * (a + b));
    EXPECT_NEAR(centre, 0.5 * (a + b), 2e-12) << e;  // measured <= 2.8e-13 (the midpoint rule is exact for the linear parts)
  }
  // dl/dx across an edge: 0 before, 1/2 at the edge, 1 after (the C2 step)
  const double e = 0.4, d = 1e-6;
  auto slope = [&](double x) { return (l(x + d, a, b, e) - l(x - d, a, b, e)) / (2 * d); };
  EXPECT_NEAR(slope(a - e / 2), 0.0, 1e-8);
  EXPECT_NEAR(slope(a), 0.5, 1e-8);
  EXPECT_NEAR(slope(a + e / 2), 1.0, 1e-8);
  EXPECT_NEAR(slope(0.5 * (a + b)), 1.0, 1e-8);
  EXPECT_NEAR(slope(b), 0.5, 1e-8);
  // e = 0: eq. (20)
  for (double x : {0.0, a, 1.7, b, 4.0}) EXPECT_EQ(l(x, a, b, 0.0), std::clamp(x, a, b) - a);
}

TEST(PanelProfile, FarFieldResponseChangesAsTheSquareOfTheWidth) {
  auto far = [](double e) {
    channel::ModelParameters p;  // the paper's model
    p.data_end = 60 * M_PI;
    p.panel_edge_width = e;
    channel::ChannelModel model(p);
    channel::FreqRespOptions fo;
    fo.progress = false;
    const auto fr = channel::frequency_response(model, {0.22}, fo);
    long c = 0;  // the output point 40 pi past x0
    for (long i = 0; i < long(fr.x.size()); ++i)
      if (std::abs(fr.x[std::size_t(i)] - 40 * M_PI) < std::abs(fr.x[std::size_t(c)] - 40 * M_PI)) c = i;
    return fr.G(0, c);
  };
  // Once the model's grid (delta = pi/50) resolves the ramps, G(e) = G_s + c e^2: the sharp
  // profile sampled on that grid differs from the e -> 0 limit by a constant (3e-4 here, measured),
  // so the test takes differences from e = 0.2: (G(0.8) - G(0.2)) / (G(0.4) - G(0.2)) = (0.64 - 0.04)
  // / (0.16 - 0.04) = 5.
  const auto g0 = far(0.0), g2 = far(0.2), g4 = far(0.4), g8 = far(0.8);
  const double ratio = std::abs((g8 - g2) / (g4 - g2));
  std::printf("far field (40 pi past x0, omega 0.22): |G(e)/G(0) - 1| = %.3e, %.3e, %.3e (e = 0.2, 0.4, 0.8); "
              "(G(0.8) - G(0.2)) / (G(0.4) - G(0.2)) = %.3f (e^2: 5)\n",
              std::abs(g2 / g0 - 1.0), std::abs(g4 / g0 - 1.0), std::abs(g8 / g0 - 1.0), ratio);
  EXPECT_NEAR(ratio, 5.0, 0.1);                  // measured 4.98
  EXPECT_LT(std::abs(g4 / g0 - 1.0), 3e-3);      // measured 2.6e-3 at the width the main job's runs use
}
