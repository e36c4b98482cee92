// design_numbers(): the study table's numbers of a design, from the typed result. Checked on
// hand-made results: each number from its field, the reduced controllers labelled by method
// (the primary method's by order alone), the status from the design's own verdict.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "hinflow/study/study.hpp"

using namespace hinflow;
using control::ReductionMethod;

namespace {

design::ReducedController reduced(int order, ReductionMethod m, bool primary, double gamma, bool smallest = false) {
  design::ReducedController r;
  r.order = order;
  r.method = m;
  r.primary = primary;
  r.smallest = smallest;
  r.norms.total = gamma;
  r.norms.stable = std::isfinite(gamma);
  return r;
}

design::DesignResult result(double gamma, bool stable) {
  design::DesignResult r;
  auto& perf = r.performance;
  perf.hinf.gamma = gamma;
  perf.hinf.closed_loop_stable = stable;
  perf.hinf.closed_loop_abscissa = -0.006;
  perf.hinf.controller.A = Eigen::MatrixXd::Zero(142, 142);
  perf.plant.A = Eigen::MatrixXd::Zero(142, 142);
  perf.rho = 0.021;
  perf.norms.robust_stability = 0.72;
  r.guaranteed = stable && gamma < 1;
  r.status = r.guaranteed ? "ok" : "no robust-stability guarantee: gamma = " + number_text(gamma, 5) + " >= 1";
  r.fits.fit.model.A = Eigen::MatrixXd::Zero(46, 46);
  r.fits.fit.rows.resize(4);
  r.fits.fit.rows[1].converged = r.fits.fit.rows[2].converged = true;
  r.penalty.uncertainty.validation.worst_norm_ratio = 0.9999999;
  r.analysis.reduction_022 = 43.5;
  r.analysis.reduction_min = 9.0;
  r.analysis.reduction_max = 80.0;
  r.analysis.reduction_peak = 61.0;
  r.analysis.growth_peak_omega = 0.236;
  r.analysis.peak_effort = 0.0236;
  r.analysis.probes = {{"sensor 4", 0, true, {}, 6.4, 0.2, 30.0}, {"last sensor + 20 pi", 0, false, {}, 5.8, 0.18, 44.0}};
  r.reduced = {reduced(32, ReductionMethod::Performance, true, 0.95), reduced(32, ReductionMethod::ClosedLoop, false, 1.096),
               reduced(32, ReductionMethod::Hankel, false, 56.8),
               reduced(24, ReductionMethod::Performance, true, std::numeric_limits<double>::infinity()),
               reduced(32, ReductionMethod::Performance, true, 0.985, true)};
  r.reduced.push_back(reduced(16, ReductionMethod::Hankel, false, 0));
  r.reduced.back().error = "TB01KD failed";
  r.warnings = {"first", "second"};
  r.seconds_total = 12.5;
  return r;
}

}  // namespace

TEST(StudyAdapter, EveryNumberFromItsField) {
  const auto n = study::design_numbers(result(0.9454, true));
  EXPECT_EQ(n.status, "ok");
  EXPECT_TRUE(n.note.empty());
  EXPECT_EQ(n.gamma, 0.9454);
  EXPECT_EQ(n.rho, 0.021);
  EXPECT_EQ(n.rs_norm, 0.72);
  EXPECT_EQ(n.peak_control, 0.0236);
  EXPECT_EQ(n.reduction_022, 43.5);
  EXPECT_EQ(n.reduction_band_min, 9.0);
  EXPECT_EQ(n.reduction_band_max, 80.0);
  EXPECT_EQ(n.reduction_peak, 61.0);
  EXPECT_EQ(n.growth_peak_omega, 0.236);
  EXPECT_EQ(n.far_reduction_band_min, 5.8);  // the most downstream probe, not the first
  EXPECT_EQ(n.far_reduction_band_rms, 44.0);
  EXPECT_EQ(n.theorem1_ratio, 0.9999999);
  EXPECT_EQ(n.model_order, 46);
  EXPECT_EQ(n.plant_order, 142);
  EXPECT_EQ(n.controller_order, 142);
  EXPECT_EQ(n.fits_converged, 2);
  EXPECT_EQ(n.reduced_orders, "32 32:closed_loop 32:hankel 24 32:performance_smallest 16:hankel");
  EXPECT_EQ(n.reduced_gamma, "0.95 1.096 56.8 inf 0.985 error");
  EXPECT_EQ(n.warnings, "first; second");
  EXPECT_EQ(n.seconds, 12.5);
  EXPECT_TRUE(n.closed_loop_stable);
  EXPECT_EQ(n.closed_loop_abscissa, -0.006);
}

TEST(StudyAdapter, NoGuaranteeCarriesTheDesignsReason) {
  const auto a = study::design_numbers(result(1.0065, true));
  EXPECT_EQ(a.status, "no_guarantee");
  EXPECT_NE(a.note.find("1.0065"), std::string::npos) << a.note;
  auto r = result(0.9, true);
  r.guaranteed = false;
  r.status = "no rho in [rho_min, rho_max] reaches gamma <= gamma_target";
  const auto b = study::design_numbers(r);
  EXPECT_EQ(b.status, "no_guarantee");
  EXPECT_EQ(b.note, r.status);
  const auto e = study::design_numbers(design::DesignResult{});
  EXPECT_EQ(e.status, "no_guarantee");
  EXPECT_TRUE(std::isnan(e.far_reduction_band_min));  // no probes
  EXPECT_TRUE(e.reduced_orders.empty());
}

TEST(StudyAdapter, AmplificationDownstreamIsItsOwnStatusUnlessOnlyWarned) {
  auto r = result(0.9, true);
  r.amplifies = true;
  r.warnings = {"the controller amplifies the shear past pair 1 ..."};
  r.status = "the design fails downstream: " + r.warnings.front();
  const auto a = study::design_numbers(r);
  EXPECT_EQ(a.status, "amplifies");
  EXPECT_EQ(a.note, r.status);
  r.parameters.amplification_fails = false;  // design.analysis.amplification = "warn"
  r.status = "ok";
  const auto b = study::design_numbers(r);
  EXPECT_EQ(b.status, "ok");
  EXPECT_EQ(b.warnings, r.warnings.front());
}
