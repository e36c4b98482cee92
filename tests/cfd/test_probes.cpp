// The measured side of the one measure (cfd/probes.hpp): the amplitudes at the forcing
// frequencies, fitted by least squares over the last quarter, against signals built with known
// amplitudes; the reduction against a reference run paired by sensor position, and its refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "hinflow/cfd/probes.hpp"
#include "hinflow/io/error.hpp"

using namespace hinflow;

TEST(ForcedAmplitudes, SeparateFrequenciesCloserThanTheWindowResolves) {
  // The wave packet's five modes, 0.02 apart, over a window of 150 (the shortened runs' last
  // quarter): 2 pi / 150 = 0.042, so a DFT of the window mixes neighbours; the fit does not.
  const unsigned seed = 20261223;
  std::printf("seed %u\n", seed);
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::vector<double> w = {0.19, 0.21, 0.23, 0.25, 0.27};
  const int ns = 3;
  Eigen::MatrixXd amp(ns, 5), phase(ns, 5);
  for (int s = 0; s < ns; ++s)
    for (int f = 0; f < 5; ++f) amp(s, f) = 1e-4 * (0.1 + u(gen)), phase(s, f) = 2 * M_PI * u(gen);
  std::vector<double> t, y;
  for (int i = 0; i < 2400; ++i) {  // t in [0, 600), samples every 0.25; the fit uses the last quarter
    t.push_back(0.25 * i);
    for (int s = 0; s < ns; ++s) {
      double v = 3e-5;  // a mean offset, fitted too
      for (int f = 0; f < 5; ++f) v += amp(s, f) * std::cos(w[f] * t.back() + phase(s, f));
      y.push_back(i < 1800 ? 1.0 : v);  // the first three quarters are garbage: must not be used
    }
  }
  const Eigen::MatrixXd a = cfd::forced_amplitudes(t, y, ns, w, 1800);
  const double err = (a - amp).cwiseAbs().maxCoeff() / amp.maxCoeff();
  std::printf("max relative error of the fitted amplitudes: %.2e\n", err);
  EXPECT_LT(err, 2e-13);  // measured 1.7e-14 (rounding only: the signal is exactly in the basis)
}

namespace {
io::Json summary(std::vector<double> x, std::vector<double> rms, std::vector<std::vector<double>> amp,
                 std::vector<double> w, std::vector<bool> fed = {}) {
  io::Json j = {{"sensor_x", x}, {"sensor_rms_last_quarter", rms}, {"sensor_amplitude_last_quarter", amp}, {"forcing_omega", w}};
  if (!fed.empty()) j["sensor_fed_back"] = fed;
  return j;
}
}  // namespace

TEST(MeasuredReduction, PairsSensorsByPositionAndRefusesAnotherDisturbance) {
  const auto ref = summary({1.0, 2.0, 3.0}, {4.0, 6.0, 8.0}, {{1, 2}, {3, 4}, {5, 6}}, {0.2, 0.25});
  const auto run = summary({3.0, 2.0, 9.0}, {2.0, 0.5, 1.0}, {{0.5, 3}, {1, 0.25}, {1, 1}}, {0.2, 0.25}, {true, false, false});
  const auto m = cfd::measured_reduction(ref, run, "test");
  ASSERT_EQ(m.x.size(), 2u);  // x = 2 and 3 in both; x = 1 and 9 in one only
  EXPECT_EQ(m.x[0], 2.0);
  EXPECT_EQ(m.rms[0], 6.0 / 0.5);
  EXPECT_FALSE(m.fed_back[0]);
  EXPECT_EQ(m.per_omega[0][1], 4.0 / 0.25);
  EXPECT_EQ(m.x[1], 3.0);
  EXPECT_TRUE(m.fed_back[1]);
  EXPECT_EQ(m.per_omega[1][0], 5.0 / 0.5);
  const auto other = summary({2.0}, {1.0}, {{1, 1}}, {0.2, 0.26});
  try {
    cfd::measured_reduction(ref, other, "cfd.output.reference");
    ADD_FAILURE() << "another disturbance accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cfd.output.reference"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("other frequencies"), std::string::npos) << e.what();
  }
  EXPECT_THROW(cfd::measured_reduction(ref, summary({5.0}, {1.0}, {{1, 1}}, {0.2, 0.25}), "x"), InputError);
}
