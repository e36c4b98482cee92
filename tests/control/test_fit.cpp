// Vector-fitting tests: known rational functions recovered, non-rational data
// converge with order, weights honoured, bad input rejected.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <random>
#include <vector>

#include "hinflow/control/fit.hpp"
#include "hinflow/io/error.hpp"

using namespace hinflow;
using namespace hinflow::control;
using cd = std::complex<double>;

namespace {

std::vector<double> logspace(double a, double b, int n) {
  std::vector<double> w(n);
  for (int i = 0; i < n; ++i) w[i] = a * std::pow(b / a, static_cast<double>(i) / (n - 1));
  return w;
}

struct Rational {
  std::vector<cd> poles;   // canonical: pairs (p, conj p)
  Eigen::MatrixXcd res;    // N x m
  Eigen::RowVectorXd d;
  cd eval(double w, int j) const {
    cd v = d(j);
    for (std::size_t i = 0; i < poles.size(); ++i) v += res(i, j) / (cd(0, w) - poles[i]);
    return v;
  }
};

// npairs complex pairs with Im in [0.02, 5], damping 2-20 %, plus nreal real poles; m inputs.
Rational random_rational(int npairs, int nreal, int m, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Rational r;
  for (int i = 0; i < npairs; ++i) {
    const double im = 0.02 * std::pow(250.0, (i + 0.5 * u(gen)) / npairs);
    const double re = -im * (0.02 + 0.18 * u(gen));
    r.poles.emplace_back(re, im);
    r.poles.emplace_back(re, -im);
  }
  for (int i = 0; i < nreal; ++i) r.poles.emplace_back(-0.05 * std::pow(40.0, (i + u(gen)) / std::max(1, nreal)), 0.0);
  const int N = static_cast<int>(r.poles.size());
  r.res.resize(N, m);
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < m; ++j) {
      const double scale = std::abs(r.poles[i].real());  // peaks of order one
      if (r.poles[i].imag() == 0.0) {
        r.res(i, j) = scale * (2 * u(gen) - 1);
      } else if (r.poles[i].imag() > 0.0) {
        r.res(i, j) = scale * cd(2 * u(gen) - 1, 2 * u(gen) - 1);
      } else {
        r.res(i, j) = std::conj(r.res(i - 1, j));
      }
    }
  }
  r.d = Eigen::RowVectorXd::Zero(m);
  for (int j = 0; j < m; ++j) r.d(j) = 0.1 * (2 * u(gen) - 1);
  return r;
}

double max_rel_pole_error(const std::vector<cd>& truth, const std::vector<cd>& got) {
  double e = 0;
  for (const cd& p : truth) {
    double best = 1e300;
    for (const cd& q : got) best = std::min(best, std::abs(p - q) / std::abs(p));
    e = std::max(e, best);
  }
  return e;
}

void known_answer(int npairs, int nreal, int m, unsigned seed) {
  std::printf("seed = %u\n", seed);
  const Rational r = random_rational(npairs, nreal, m, seed);
  const int N = static_cast<int>(r.poles.size());
  const auto w = logspace(1e-3, 30.0, 320);
  Eigen::MatrixXcd F(320, m);
  for (int k = 0; k < 320; ++k)
    for (int j = 0; j < m; ++j) F(k, j) = r.eval(w[k], j);
  const RowFit fit = fit_row(w, F, std::vector<double>(320, 1.0), N);
  const double pe = max_rel_pole_error(r.poles, fit.poles);
  double re = 0;
  for (int k = 0; k < 320; ++k) {
    const Eigen::MatrixXcd g = fit.model.eval({0.0, w[k]});
    re = std::max(re, (g.row(0) - F.row(k)).norm() / F.row(k).norm());
  }
  std::printf("order %d, %d inputs: %d iterations, max relative pole error %.3e, max relative response error "
              "(state space) %.3e, weighted rms %.3e\n",
              N, m, fit.iterations, pe, re, fit.weighted_rms_error);
  EXPECT_LT(pe, 3e-14);  // measured at most 2.7e-15
  EXPECT_LT(re, 1e-13);  // measured at most 1.3e-14
  EXPECT_EQ(fit.model.states(), N);
  EXPECT_EQ(fit.model.inputs(), m);
  EXPECT_EQ(fit.model.outputs(), 1);
  for (const cd& p : fit.poles) EXPECT_LT(p.real(), 0.0);
  EXPECT_TRUE(fit.negligible_residues.empty());
  // D recovered
  EXPECT_LT((fit.d - r.d).norm(), 5e-15);  // measured at most 6.0e-16
}

}  // namespace

TEST(Fit, RecoversOrder10ThreeInputs) { known_answer(5, 0, 3, 1001u); }
TEST(Fit, RecoversOrder16WithRealPoles) { known_answer(7, 2, 4, 2002u); }

TEST(Fit, RealisationIsRealAndMatchesPoleResidueForm) {
  const unsigned seed = 3003u;
  std::printf("seed = %u\n", seed);
  const Rational r = random_rational(3, 1, 2, seed);
  const auto w = logspace(1e-3, 30.0, 200);
  Eigen::MatrixXcd F(200, 2);
  for (int k = 0; k < 200; ++k)
    for (int j = 0; j < 2; ++j) F(k, j) = r.eval(w[k], j);
  const RowFit fit = fit_row(w, F, std::vector<double>(200, 1.0), 7);
  // the fitted values stored come from the pole-residue form; compare with the realisation
  double e = 0;
  for (int k = 0; k < 200; ++k) e = std::max(e, (fit.model.eval({0.0, w[k]}).row(0) - fit.fitted.row(k)).norm());
  EXPECT_LT(e, 1e-14);  // measured 1.0e-15
  // eigenvalues of the real A are the poles
  Eigen::EigenSolver<Eigen::MatrixXd> es(fit.model.A);
  EXPECT_LT(max_rel_pole_error(fit.poles, std::vector<cd>(es.eigenvalues().data(), es.eigenvalues().data() + 7)),
            2e-16);  // measured 1.8e-17
}

TEST(Fit, DelayConvergesWithOrder) {
  // e^{-s tau}/(s + 1), tau = 1, on [0.01, 10]: not rational; error must fall with order.
  const auto w = logspace(0.01, 10.0, 320);
  Eigen::MatrixXcd F(320, 1);
  for (int k = 0; k < 320; ++k) F(k, 0) = std::exp(cd(0, -w[k])) / (cd(0, w[k]) + 1.0);
  std::vector<double> prev_err;
  double last = 1e300;
  for (int N : {2, 4, 8, 12, 16}) {
    const RowFit fit = fit_row(w, F, std::vector<double>(320, 1.0), N);
    std::printf("delay fit order %2d: relative error %.3e (%d iterations)\n", N, fit.relative_error, fit.iterations);
    for (const cd& p : fit.poles) EXPECT_LT(p.real(), 0.0);
    EXPECT_LT(fit.relative_error, last);
    last = fit.relative_error;
  }
  EXPECT_LT(last, 5e-13);  // measured 5.3e-14: the exact order recovers the data
}

TEST(Fit, WeightEmphasisesItsBand) {
  // Low-order fit of the delay; the band with the large weight is fitted better.
  const auto w = logspace(0.01, 10.0, 320);
  Eigen::MatrixXcd F(320, 1);
  for (int k = 0; k < 320; ++k) F(k, 0) = std::exp(cd(0, -w[k])) / (cd(0, w[k]) + 1.0);
  std::vector<double> wlow(320), whigh(320);
  for (int k = 0; k < 320; ++k) {
    wlow[k] = (w[k] >= 0.1 && w[k] <= 1.0) ? 100.0 : 1.0;
    whigh[k] = (w[k] >= 2.0 && w[k] <= 6.0) ? 100.0 : 1.0;
  }
  const RowFit a = fit_row(w, F, wlow, 4), b = fit_row(w, F, whigh, 4);
  const double a_low = a.relative_error_in(0.1, 1.0), a_high = a.relative_error_in(2.0, 6.0);
  const double b_low = b.relative_error_in(0.1, 1.0), b_high = b.relative_error_in(2.0, 6.0);
  std::printf("weight on [0.1,1]: err there %.3e, on [2,6] %.3e; weight on [2,6]: err [0.1,1] %.3e, [2,6] %.3e\n",
              a_low, a_high, b_low, b_high);
  EXPECT_LT(a_low, b_low);
  EXPECT_LT(b_high, a_high);
  EXPECT_LT(a_low, 0.1 * a_high);
}

TEST(Fit, PaperWeightMagnitude) {
  // |(30 j w + 1)/(2.5 j w + 1)^2| realised as a state-space weight.
  // (30 s + 1)/(6.25 s^2 + 5 s + 1): controllable canonical form.
  Eigen::MatrixXd A(2, 2), B(2, 1), C(1, 2), D(1, 1);
  A << 0, 1, -1 / 6.25, -5 / 6.25;
  B << 0, 1;
  C << 1 / 6.25, 30 / 6.25;
  D << 0;
  const auto w = logspace(1e-3, 10, 50);
  const auto v = magnitude_weight(StateSpace(A, B, C, D), w);
  for (int k = 0; k < 50; ++k) {
    const cd s(0, w[k]);
    EXPECT_NEAR(v[k], std::abs((30.0 * s + 1.0) / ((2.5 * s + 1.0) * (2.5 * s + 1.0))), 5e-15 * v[k]);  // measured at most 1.8e-15 (absolute, v up to ~2.4)
  }
}

TEST(Fit, SisoIntervalFitIgnoresOutsideData) {
  // Inside [0.15, 0.3] the data are an exact 4th-order rational function; outside
  // they are garbage. The interval fit must recover the rational function.
  const unsigned seed = 4004u;
  std::printf("seed = %u\n", seed);
  std::mt19937 gen(seed);
  std::normal_distribution<double> nrm;
  const std::vector<cd> p = {{-0.03, 0.2}, {-0.03, -0.2}, {-0.1, 0.35}, {-0.1, -0.35}};
  const std::vector<cd> r = {{0.02, 0.01}, {0.02, -0.01}, {-0.05, 0.03}, {-0.05, -0.03}};
  const auto w = logspace(0.01, 3.0, 320);
  std::vector<cd> f(320);
  int inside = 0;
  for (int k = 0; k < 320; ++k) {
    cd v = 0.3;
    for (int i = 0; i < 4; ++i) v += r[i] / (cd(0, w[k]) - p[i]);
    if (w[k] >= 0.15 && w[k] <= 0.3)
      ++inside;
    else
      v = cd(nrm(gen), nrm(gen));
    f[k] = v;
  }
  const RowFit fit = fit_siso(w, f, std::vector<double>(320, 1.0), 4, 0.15, 0.3);
  std::printf("%d points inside; relative error inside %.3e, pole error %.3e\n", inside,
              fit.relative_error_in(0.15, 0.3), max_rel_pole_error(p, fit.poles));
  EXPECT_EQ(fit.fitted_points, inside);
  EXPECT_LT(fit.relative_error_in(0.15, 0.3), 5e-15);  // measured 5.2e-16
  EXPECT_LT(max_rel_pole_error(p, fit.poles), 5e-15);  // measured 4.7e-16
}

TEST(Fit, MimoStacksRows) {
  const unsigned seed = 5005u;
  std::printf("seed = %u\n", seed);
  const auto w = logspace(1e-3, 30.0, 320);
  const std::vector<int> orders = {4, 6, 5};
  std::vector<Rational> rows;
  for (int i = 0; i < 3; ++i) rows.push_back(random_rational(orders[i] / 2, orders[i] % 2, 2, seed + i));
  FrequencyResponse fr;
  fr.omega = w;
  for (double x : w) {
    Eigen::MatrixXcd g(3, 2);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 2; ++j) g(i, j) = rows[i].eval(x, j);
    fr.data.push_back(g);
  }
  const MimoFit fit = fit_mimo(fr, orders, std::vector<double>(320, 1.0));
  EXPECT_EQ(fit.model.states(), 15);
  EXPECT_EQ(fit.model.outputs(), 3);
  EXPECT_EQ(fit.model.inputs(), 2);
  double e = 0;
  for (std::size_t k = 0; k < w.size(); ++k)
    e = std::max(e, (fit.model.eval({0.0, w[k]}) - fr.data[k]).norm() / fr.data[k].norm());
  std::printf("stacked 15-state model: max relative error %.3e, overall relative error %.3e\n", e,
              fit.relative_error);
  EXPECT_LT(e, 2e-14);  // measured 2.6e-15
  EXPECT_LT(fit.relative_error, 1e-14);  // measured 9.8e-16
}

TEST(Fit, StrictlyProperOption) {
  const auto w = logspace(1e-2, 10.0, 100);
  Eigen::MatrixXcd F(100, 1);
  for (int k = 0; k < 100; ++k) F(k, 0) = 1.0 / (cd(0, w[k]) + 0.5) + 2.0 / (cd(0, w[k]) + 3.0);
  FitOptions o;
  o.strictly_proper = true;
  const RowFit fit = fit_row(w, F, std::vector<double>(100, 1.0), 2, o);
  EXPECT_EQ(fit.model.D(0, 0), 0.0);
  EXPECT_LT(fit.relative_error, 4e-15);  // measured 3.6e-16
}

TEST(Fit, BadInputIsReported) {
  const auto w = logspace(1e-2, 10.0, 40);
  Eigen::MatrixXcd F = Eigen::MatrixXcd::Ones(40, 1);
  const std::vector<double> one(40, 1.0);
  auto msg = [&](auto&& f) {
    try {
      f();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(msg([&] { fit_row(w, F, one, 0); }).find("fit order 0"), std::string::npos);
  EXPECT_NE(msg([&] { fit_row(w, F, one, 60); }).find("fit order 60 needs at least 61 frequencies"),
            std::string::npos);
  EXPECT_NE(msg([&] { fit_row(w, F, {}, 4); }).find("weight is empty"), std::string::npos);
  Eigen::MatrixXcd G = F;
  G(7, 0) = cd(std::nan(""), 0);
  EXPECT_NE(msg([&] { fit_row(w, G, one, 4); }).find("omega[7]"), std::string::npos);
  EXPECT_NE(msg([&] { fit_row(w, F, std::vector<double>(39, 1.0), 4); }).find("39 values for 40"),
            std::string::npos);
  FrequencyResponse fr;
  fr.omega = w;
  for (int k = 0; k < 40; ++k) fr.data.push_back(Eigen::MatrixXcd::Ones(2, 1));
  EXPECT_NE(msg([&] { fit_mimo(fr, {4}, one); }).find("1 row orders for 2"), std::string::npos);
  EXPECT_NE(msg([&] { fit_mimo(fr, {4, 60}, one); }).find("row 2"), std::string::npos);
}

TEST(Fit, NoisyRationalDataConverge) {
  // order-10 rational data with 1e-4 relative complex noise: the fit error settles at
  // the noise level and the poles are found to about the noise level.
  const unsigned seed = 6006u;
  std::printf("seed = %u\n", seed);
  const Rational r = random_rational(5, 0, 2, seed);
  std::mt19937 gen(seed + 1);
  std::normal_distribution<double> nd;
  const auto w = logspace(1e-3, 30.0, 320);
  Eigen::MatrixXcd F(320, 2), F0(320, 2);
  for (int k = 0; k < 320; ++k)
    for (int j = 0; j < 2; ++j) {
      F0(k, j) = r.eval(w[k], j);
      F(k, j) = F0(k, j) * (1.0 + 1e-4 * cd(nd(gen), nd(gen)) / std::sqrt(2.0));
    }
  for (bool relaxed : {true, false}) {
    FitOptions o;
    o.relaxed = relaxed;
    const RowFit fit = fit_row(w, F, std::vector<double>(320, 1.0), 10, o);
    double e0 = 0, n0 = 0;
    for (int k = 0; k < 320; ++k) {
      e0 += (fit.fitted.row(k) - F0.row(k)).squaredNorm();
      n0 += F0.row(k).squaredNorm();
    }
    const double pe = max_rel_pole_error(r.poles, fit.poles);
    std::printf("%s VF: relative error to noisy data %.3e, to clean data %.3e, pole error %.3e, %d iterations\n",
                relaxed ? "relaxed" : "classic", fit.relative_error, std::sqrt(e0 / n0), pe, fit.iterations);
    EXPECT_LT(fit.relative_error, 1.5e-4);
    EXPECT_LT(std::sqrt(e0 / n0), 1e-4);
    EXPECT_LT(pe, 5e-5);  // measured at most 8.9e-6
    for (const cd& p : fit.poles) EXPECT_LT(p.real(), 0.0);
  }
}

TEST(Fit, PaperLikeRowsAndGrid) {
  // Four rows of delayed band-pass responses, like spatially convected shear
  // (g_ij = e^{-s tau_ij} 0.2 s/(s^2 + 0.1 s + 0.05), tau_ij = 2 + 3 (i - j + 3)),
  // on the paper's grid (320 points, 240 in [0.1, 1]), paper weight
  // |(30 j w + 1)/(2.5 j w + 1)^2| and row orders 8, 10, 12, 16.
  std::vector<double> w;
  for (double x : logspace(1e-3, 0.1, 41)) if (x < 0.1) w.push_back(x);
  for (double x : logspace(0.1, 1.0, 240)) w.push_back(x);
  for (double x : logspace(1.0, 10.0, 41)) if (x > 1.0) w.push_back(x);
  ASSERT_EQ(w.size(), 320u);
  std::vector<double> wt;
  for (double x : w) {
    const cd s(0, x);
    wt.push_back(std::abs((30.0 * s + 1.0) / ((2.5 * s + 1.0) * (2.5 * s + 1.0))));
  }
  FrequencyResponse fr;
  fr.omega = w;
  for (double x : w) {
    const cd s(0, x);
    Eigen::MatrixXcd g(4, 4);
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j)
        g(i, j) = std::exp(-s * (2.0 + 3.0 * (i - j + 3))) * 0.2 * s / (s * s + 0.1 * s + 0.05);
    fr.data.push_back(g);
  }
  const MimoFit fit = fit_mimo(fr, {8, 10, 12, 16}, wt);
  EXPECT_EQ(fit.model.states(), 46);
  Eigen::EigenSolver<Eigen::MatrixXd> es(fit.model.A, false);
  EXPECT_LT(es.eigenvalues().real().maxCoeff(), 0.0);
  for (int i = 0; i < 4; ++i)
    std::printf("row %d order %2d: weighted relative error %.3e, relative error on [0.1, 1] %.3e, %d iterations\n",
                i + 1, fit.rows[i].model.states(), fit.rows[i].relative_error,
                fit.rows[i].relative_error_in(0.1, 1.0), fit.rows[i].iterations);
  std::printf("total: weighted relative error %.3e\n", fit.relative_error);
  EXPECT_LT(fit.relative_error, 0.05);
}

TEST(Fit, OverfitReportsNegligibleResidues) {
  // 4th-order data fitted with order 6: the fit stays stable and exact, and the two
  // surplus poles carry negligible residues, which are reported.
  const auto w = logspace(1e-2, 10.0, 200);
  Eigen::MatrixXcd F(200, 1);
  for (int k = 0; k < 200; ++k) {
    const cd s(0, w[k]);
    F(k, 0) = 1.0 / (s * s + 0.2 * s + 1.0) + 0.5 / (s * s + 0.05 * s + 0.04);
  }
  const RowFit fit = fit_row(w, F, std::vector<double>(200, 1.0), 6);
  std::printf("relative error %.3e, negligible residues:", fit.relative_error);
  for (int i : fit.negligible_residues) std::printf(" p = %.4g%+.4gj", fit.poles[i].real(), fit.poles[i].imag());
  std::printf("\n");
  for (const cd& p : fit.poles) EXPECT_LT(p.real(), 0.0);
  EXPECT_LT(fit.relative_error, 1e-14);  // measured 1.2e-15
  EXPECT_EQ(fit.negligible_residues.size(), 2u);
}
