// The paper's frequency grid (Section II-B: 320 points, 240 of them in [0.1, 1]) as the design
// stages use it: its counts, its order, and each point against the closed form it is built from.
#include <gtest/gtest.h>

#include <cmath>

#include "hinflow/channel/freqresp.hpp"

TEST(PaperFrequencies, CountsOrderAndClosedForm) {
  const auto w = hinflow::channel::paper_frequencies();
  ASSERT_EQ(w.size(), 320u);
  int in_band = 0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    if (i > 0) EXPECT_GT(w[i], w[i - 1]) << i;
    in_band += w[i] >= 0.1 && w[i] <= 1.0 ? 1 : 0;
  }
  EXPECT_EQ(in_band, 240);
  for (int i = 0; i < 40; ++i) EXPECT_EQ(w[static_cast<std::size_t>(i)], std::pow(10.0, -3.0 + 2.0 * i / 40.0));
  for (int i = 0; i < 240; ++i) EXPECT_EQ(w[static_cast<std::size_t>(40 + i)], 0.1 + 0.9 * i / 239.0);
  for (int i = 1; i <= 40; ++i) EXPECT_EQ(w[static_cast<std::size_t>(279 + i)], std::pow(10.0, 1.0 * i / 40.0));
}
