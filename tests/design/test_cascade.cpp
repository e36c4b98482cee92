// Verification of the cascade of control blocks (design/cascade.hpp) on the paper's channel
// (Re = 1e4, the paper's block geometry: upstream sensor, 4 pairs, 4 sensors).
//
// Independent references: the single-block loop of stage 9 (closed_loop_analysis, its own
// loops) for one block and for each block alone at its shifted place; the product of those
// single-block reductions for blocks far apart (linearity and the decay of the interaction with
// the spacing); the validation's messages.
//
// The controller is hand-made (tuned_feedforward: upstream sensor -> pair 1, a first-order filter
// whose gain and phase cancel the wave at omega = 0.22), with the right channel counts. The
// product property is about linearity and spacing, not about K's quality; a designed controller
// needs the whole synthesis (minutes), which `hinflow cascade` on a design's controller.mat uses.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <algorithm>

#include "hinflow/design/cascade.hpp"
#include "hinflow/io/config.hpp"
#include "hinflow/io/error.hpp"

using namespace hinflow;
using control::StateSpace;
using Eigen::MatrixXcd;
using cd = std::complex<double>;

namespace {

struct Fixture {
  channel::ModelParameters chan;
  design::DesignParameters p;
  design::Geometry g;
  design::PairResponse pa;  ///< covers two blocks 60 pi apart up to x_end
  double x_end = 0;
  StateSpace K1, K2;
};

/// A feedforward from the upstream sensor to pair 1 tuned at omega = 0.22: K_11(s) = k1 + k2 / (s + a)
/// with k1, k2 real such that, at 0.22, the pair cancels the disturbance's shear at the block's
/// last sensor + analysis_downstream (its loop through the upstream sensor neglected). A controller
/// that acts strongly near 0.22 and little elsewhere.
StateSpace tuned_feedforward(const Fixture& f) {
  const auto& w = f.pa.data.omega;
  const int q = static_cast<int>(std::min_element(w.begin(), w.end(), [](double a, double b) {
                                   return std::abs(a - design::kReferenceOmega) < std::abs(b - design::kReferenceOmega);
                                 }) - w.begin());
  const double xf = f.g.sensors.back() + f.p.analysis_downstream, w0 = w[static_cast<std::size_t>(q)], a = 0.22;
  const cd T = -f.pa.at(q, xf - f.p.disturbance_pair) /
               (f.pa.at(q, f.g.upstream - f.p.disturbance_pair) * f.pa.at(q, xf - f.g.pairs[0]));
  const double k2 = -T.imag() * (a * a + w0 * w0) / w0, k1 = T.real() - k2 * a / (a * a + w0 * w0);
  const int ny = static_cast<int>(f.g.sensors.size()) + 1, m = static_cast<int>(f.g.pairs.size());
  Eigen::MatrixXd A = Eigen::MatrixXd::Constant(1, 1, -a), B = Eigen::MatrixXd::Zero(1, ny);
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(m, 1), D = Eigen::MatrixXd::Zero(m, ny);
  B(0, 0) = 1;
  C(0, 0) = k2;
  D(0, 0) = k1;
  return {A, B, C, D};
}

const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture r;
    r.p.analysis_points = 21;  // 0.1 .. 0.35 (and 0.22): enough for the reductions, quick
    r.g = design::design_geometry(r.p);
    r.x_end = 60 * M_PI + r.g.sensors.back() + r.p.analysis_downstream;
    std::vector<design::CascadeBlock> span = {{0.0, StateSpace::gain(Eigen::MatrixXd::Zero(4, 5)), "a"},
                                              {60 * M_PI, StateSpace::gain(Eigen::MatrixXd::Zero(4, 5)), "b"}};
    r.pa = design::cascade_response(r.chan, r.g, r.p, span, r.x_end, false);
    r.K1 = tuned_feedforward(r);
    r.K2 = r.K1;  // translation invariance: the same controller suits every block
    return r;
  }();
  return f;
}

design::Geometry shifted(const design::Geometry& g, double s, double lo, double hi) {
  design::Geometry o = g;
  o.upstream += s;
  for (auto& x : o.sensors) x += s;
  for (auto& x : o.pairs) x += s;
  o.analysis_lo = lo;
  o.analysis_hi = hi;
  return o;
}

double max_relative_difference(const MatrixXcd& a, const MatrixXcd& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

}  // namespace

// One block through the coupled solve equals stage 9's single-block loop (closed_loop_analysis),
// field for field, on the same pair response and x grid. Reached: 0 for Zu (the same samples)
// and 5.4e-16 of max |Zc| for Zc (the cascade sums the pairs' fields by a matrix-vector product,
// stage 9 pair by pair); the reduction at 0.22 to the last bit or two.
TEST(Cascade, OneBlockIsTheSingleBlockLoop) {
  const auto& f = fixture();
  const double x_end = f.g.analysis_hi;
  // the tuned feedforward plus a dense static feedback from every sensor to every pair (every
  // entry of K G_y in play)
  StateSpace K = f.K1;
  for (Eigen::Index j = 0; j < K.D.rows(); ++j)
    for (Eigen::Index i = 0; i < K.D.cols(); ++i) K.D(j, i) += 0.02 * std::abs(f.K1.D(0, 0)) * std::cos(1.0 + i + 3.0 * j);
  const auto cas = design::cascade_analysis(f.pa, f.chan, f.g, f.p, {{0.0, K, "K"}}, {}, x_end);
  const auto one = design::closed_loop_analysis(f.pa, f.g, f.p, K, {});
  ASSERT_EQ(cas.x.size(), one.x.size());
  for (std::size_t i = 0; i < one.x.size(); ++i) ASSERT_EQ(cas.x[i], one.x[i]);
  const double du = max_relative_difference(cas.Zu, one.Zu), dc = max_relative_difference(cas.Zc, one.Zc);
  std::printf("one block: |Zu - Zu_stage9| %.2e, |Zc - Zc_stage9| %.2e (of max |Z|); reductions at 0.22 %.6g / %.6g\n",
              du, dc, cas.blocks[0].downstream.at_reference, one.reduction_022);
  EXPECT_EQ(du, 0.0);
  EXPECT_LE(dc, 5e-15);
  EXPECT_NEAR(cas.blocks[0].downstream.at_reference / one.reduction_022, 1.0, 2e-15);
  // alone and in the (one-block) cascade: the same loop
  EXPECT_LE(std::abs(cas.Zc_alone_end(0, 0) - cas.Zc(0, cas.Zc.cols() - 1)), 2e-15 * cas.Zc.cwiseAbs().maxCoeff());
  EXPECT_NEAR(cas.coupling.max_log10, 0.0, 1e-15);
}

// Two blocks 20 pi and 60 pi apart, x_end the same (the second block's last sensor + 20 pi at
// 60 pi): the cascade's reduction at x_end is the product of the two blocks' reductions alone,
// each computed independently by stage 9 with the block's geometry shifted, to within the
// coupling the analysis reports, and that coupling shrinks as the spacing grows.
TEST(Cascade, FarApartTheReductionsMultiply) {
  const auto& f = fixture();
  double coupling[2] = {0, 0};
  const double spacing[2] = {20 * M_PI, 60 * M_PI};
  for (int s = 0; s < 2; ++s) {
    const std::vector<design::CascadeBlock> blocks = {{0.0, f.K1, "K1"}, {spacing[s], f.K2, "K2"}};
    const auto cas = design::cascade_analysis(f.pa, f.chan, f.g, f.p, blocks, {}, f.x_end);
    // each block alone, by stage 9, on the cascade's x grid
    const auto a1 = design::closed_loop_analysis(f.pa, shifted(f.g, 0.0, f.g.analysis_lo, f.x_end), f.p, f.K1, {});
    const auto a2 = design::closed_loop_analysis(f.pa, shifted(f.g, spacing[s], f.g.analysis_lo, f.x_end), f.p, f.K2, {});
    ASSERT_EQ(a1.x.size(), cas.x.size());
    const auto ie = static_cast<Eigen::Index>(cas.x.size() - 1);
    double worst_dev = 0, worst_vs_reported = 0, worst_excess = 0;
    for (std::size_t q = 0; q < cas.omega.size(); ++q) {
      const auto iq = static_cast<Eigen::Index>(q);
      const double rc = std::abs(cas.Zu(iq, ie)) / std::abs(cas.Zc(iq, ie));
      const double r1 = std::abs(a1.Zu(iq, ie)) / std::abs(a1.Zc(iq, ie));
      const double r2 = std::abs(a2.Zu(iq, ie)) / std::abs(a2.Zc(iq, ie));
      const double dev = std::abs(std::log10(rc / (r1 * r2)));
      worst_vs_reported = std::max(worst_vs_reported, std::abs(rc / (r1 * r2) / cas.coupling.ratio[q] - 1));
      if (cas.omega[q] < cas.band.lo || cas.omega[q] > cas.band.hi) continue;
      worst_dev = std::max(worst_dev, dev);
      // the product holds to within the coupling the analysis computes, at every omega of the band
      worst_excess = std::max(worst_excess, dev - cas.coupling.max_log10);
    }
    coupling[s] = cas.coupling.max_log10;
    std::printf("spacing %.0f pi: R_cascade(0.22) %.6g = R1 %.6g x R2 %.6g x coupling %.6g; max |log10 coupling| in "
                "the band %.3e (stage 9 product: %.3e, excess %.1e); reported vs stage 9 ratio %.2e\n",
                spacing[s] / M_PI, cas.total.at_reference, cas.blocks[0].alone_at_end.at_reference,
                cas.blocks[1].alone_at_end.at_reference, cas.coupling.at_reference, cas.coupling.max_log10, worst_dev,
                worst_excess, worst_vs_reported);
    // The coupling the analysis reports is the deviation from the stage 9 product: the ratio to
    // 2.2e-16 (reached), its worst |log10| over the band to the last bit (reached 0).
    EXPECT_LE(worst_vs_reported, 2e-15);
    EXPECT_NEAR(worst_dev, cas.coupling.max_log10, 1e-15);
    EXPECT_LE(worst_excess, 1e-15);
    // the controllers act (38x each at 0.22), so the product is not met trivially: 1308x (20 pi), 1476x (60 pi)
    EXPECT_GT(cas.total.at_reference, 1000.0);
  }
  // The interaction decays with the spacing: max |log10 coupling| in the band 5.3e-2 at 20 pi
  // (11 % at 0.22), 3.5e-4 at 60 pi (0.08 %): the product holds to 0.1 % far apart.
  EXPECT_LT(coupling[1], coupling[0] / 10);
  EXPECT_LT(coupling[1], 1e-3);
}

// The validation: each message names the key and the block.
TEST(Cascade, BadInputNamesTheBlock) {
  const auto& f = fixture();
  auto message = [&](const std::vector<design::CascadeBlock>& blocks, double x_end) {
    try {
      design::check_cascade(f.chan, f.g, f.p, blocks, x_end);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const double far = 60 * M_PI + f.g.sensors.back() + f.p.analysis_downstream;
  // the paper's block spans 10 pi (upstream sensor at -1.7 pi to sensor 4 at 8.3 pi): 10 pi apart they touch
  const std::string overlap = message({{0.0, f.K1, "K1"}, {10 * M_PI, f.K2, "K2"}}, far);
  std::printf("%s\n", overlap.c_str());
  EXPECT_EQ(overlap.rfind("cascade.shifts: block 2 (shift 10pi) overlaps block 1: ", 0), 0u) << overlap;
  EXPECT_EQ(message({{0.0, f.K1, "K1"}, {10.1 * M_PI, f.K2, "K2"}}, far), "");
  const std::string order = message({{20 * M_PI, f.K1, "K1"}, {0.0, f.K2, "K2"}}, far);
  EXPECT_EQ(order.rfind("cascade.shifts: block 2 (shift 0pi) is not downstream of block 1", 0), 0u) << order;
  const std::string grid = message({{0.0, f.K1, "K1"}, {20.05 * M_PI, f.K2, "K2"}}, far);
  EXPECT_EQ(grid.rfind("cascade.shifts: block 2 (shift 20.05pi) is not a multiple of the output step", 0), 0u) << grid;
  const std::string upstream = message({{-85 * M_PI, f.K1, "K1"}}, far);
  EXPECT_EQ(upstream.rfind("cascade.shifts: block 1 (shift -85pi) begins at x - x0 = -86.7pi, not downstream of the "
                           "disturbing pair (design.analysis.disturbance_pair = -80pi",
                           0),
            0u)
      << upstream;
  const StateSpace wrong = StateSpace::gain(Eigen::MatrixXd::Zero(4, 4));  // k inputs, not k + 1
  const std::string counts = message({{0.0, f.K1, "K1"}, {20 * M_PI, wrong, "wrong.mat"}}, far);
  std::printf("%s\n", counts.c_str());
  EXPECT_EQ(counts.rfind("cascade.controllers: block 2 (shift 20pi), controller 'wrong.mat': 4 inputs and 4 outputs", 0), 0u)
      << counts;
  const std::string end = message({{0.0, f.K1, "K1"}, {20 * M_PI, f.K2, "K2"}}, 25 * M_PI);
  std::printf("%s\n", end.c_str());
  EXPECT_EQ(end, "cascade.x_end: 25pi is not past the last block: block 2 (shift 20pi) ends at x - x0 = 28.3pi");
  // the same through the configuration reader ([cascade] keys)
  auto read = [&](const std::string& toml) {
    io::Config cfg = io::Config::from_string(toml);
    try {
      design::read_cascade_parameters(cfg, f.chan, f.p);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(read("[cascade]\nshifts = [\"0\", \"5pi\"]\n").rfind("cascade.shifts: block 2 (shift 5pi) overlaps block 1", 0), 0u);
  EXPECT_NE(read("[cascade]\nshifts = [\"0\", \"20pi\", \"40pi\"]\ncontrollers = [\"a.mat\", \"b.mat\"]\n")
                .find("cascade.controllers: one file for every block or one per block (3 shifts), got 2"),
            std::string::npos);
  EXPECT_EQ(read("[cascade]\nshifts = [\"0\", \"20pi\"]\nx_end = \"28pi\"\n").rfind("cascade.x_end: 28pi", 0), 0u);
  // the default x_end: the last block's last sensor + design.analysis.downstream
  io::Config cfg = io::Config::from_string("[cascade]\nshifts = [\"0\", \"40pi\"]\n");
  const auto c = design::read_cascade_parameters(cfg, f.chan, f.p);
  EXPECT_DOUBLE_EQ(c.x_end, 40 * M_PI + f.g.sensors.back() + f.p.analysis_downstream);
  EXPECT_EQ(c.controller(1), "results/design/controller.mat");
}
