// The sample grids (src/hinflow/numerics/grid.hpp) against their closed forms: the ends exact, the
// steps equal (in value or in log), and the formulas the stages' grids were written with before
// the helper existed reproduced to the last bit.
#include <gtest/gtest.h>

#include <cmath>

#include "hinflow/numerics/grid.hpp"

using namespace hinflow::numerics;

TEST(Grid, LinearEndsAndEqualSteps) {
  const auto w = linear_grid(0.1, 0.35, 101);
  ASSERT_EQ(w.size(), 101u);
  EXPECT_EQ(w.front(), 0.1);
  EXPECT_EQ(w.back(), 0.35);
  for (std::size_t i = 1; i < w.size(); ++i) EXPECT_NEAR(w[i] - w[i - 1], 0.0025, 5e-16);  // reached 5.8e-17
  for (int i = 0; i < 240; ++i) EXPECT_EQ(linear_grid(0.1, 1.0, 240)[i], 0.1 + 0.9 * i / 239.0);
}

TEST(Grid, DecadesAndLogEqualRatios) {
  const auto d = decade_grid(-3, 1, 400);
  ASSERT_EQ(d.size(), 400u);
  EXPECT_EQ(d.front(), 1e-3);
  EXPECT_EQ(d.back(), 10.0);
  for (int i = 0; i < 400; ++i) EXPECT_EQ(d[i], std::pow(10.0, -3 + 4.0 * i / 399));
  const auto g = log_grid(1e-3, 1e3, 61);
  EXPECT_EQ(g.front(), 1e-3);
  EXPECT_DOUBLE_EQ(g.back(), 1e3);  // reached: exact
  for (std::size_t i = 1; i < g.size(); ++i) EXPECT_NEAR(g[i] / g[i - 1], std::pow(10.0, 0.1), 1e-14);  // reached 1.1e-15
}
