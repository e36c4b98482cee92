// design_numbers(): the adapter from design.json to the study table. The rules (status from the
// design's own verdict, else gamma < 1 with a stable loop; missing entries give NaN, never a
// wrong number) on hand-made reports in the layout design::run_design writes.
#include <gtest/gtest.h>

#include <cmath>

#include "hinflow/study/study.hpp"

using namespace hinflow;

namespace {
io::Json report_today(double gamma, bool stable) {
  // The layout written by design::run_design in this revision (entries the adapter reads).
  return io::Json::parse(R"({
    "fit": {"model_order": 46, "rows": [{"converged": false}, {"converged": true}, {"converged": true}, {"converged": false}]},
    "validation": {"final_worst_norm_ratio": 0.9999999},
    "plant": {"order": 142},
    "synthesis": {"gamma": )" + std::to_string(gamma) + R"(, "rho": 0.021, "closed_loop_stable": )" + (stable ? "true" : "false") +
                         R"(, "closed_loop_abscissa": -0.006, "controller_order": 142, "robust_stability_norm": 0.72},
    "robust_stability_guaranteed": )" + (gamma < 1 && stable ? "true" : "false") + R"(,
    "reduction": [{"order": 32, "method": "performance", "primary": true, "gamma": 0.95},
                  {"order": 32, "method": "closed_loop", "primary": false, "gamma": 1.096},
                  {"order": 32, "method": "hankel", "primary": false, "gamma": 56.8},
                  {"order": 24, "method": "performance", "primary": true, "gamma": "inf"},
                  {"order": 32, "method": "performance_smallest", "primary": true, "gamma": 0.985}],
    "closed_loop_analysis": {"reduction_factor_at_0.22": 43.5, "reduction_factor_min_in_growth_band": 9.0,
                             "reduction_factor_max_in_growth_band": 80.0, "peak_control_effort": 0.0236,
                             "probes": {"points": [{"name": "sensor 4", "reduction_min_in_growth_band": 6.4},
                                                   {"name": "last sensor + 20 pi", "reduction_min_in_growth_band": 5.8,
                                                    "reduction_band_rms_flat_spectrum": 44.0}]}},
    "seconds_total": 12.5})");
}
}  // namespace

TEST(StudyAdapter, ReadsTodaysDesignJson) {
  const auto n = study::design_numbers(report_today(0.9454, true));
  EXPECT_EQ(n.status, "ok");
  EXPECT_TRUE(n.note.empty());
  EXPECT_NEAR(n.gamma, 0.9454, 1e-12);
  EXPECT_EQ(n.rho, 0.021);
  EXPECT_EQ(n.rs_norm, 0.72);
  EXPECT_EQ(n.peak_control, 0.0236);
  EXPECT_EQ(n.reduction_022, 43.5);
  EXPECT_EQ(n.reduction_band_min, 9.0);
  EXPECT_EQ(n.reduction_band_max, 80.0);
  EXPECT_EQ(n.far_reduction_band_min, 5.8);  // the most downstream probe, not the first point
  EXPECT_EQ(n.far_reduction_band_rms, 44.0);
  EXPECT_EQ(n.theorem1_ratio, 0.9999999);
  EXPECT_EQ(n.model_order, 46);
  EXPECT_EQ(n.plant_order, 142);
  EXPECT_EQ(n.controller_order, 142);
  EXPECT_EQ(n.fits_converged, 2);
  EXPECT_EQ(n.reduced_orders, "32 32:closed_loop 32:hankel 24 32:performance_smallest");
  EXPECT_EQ(n.reduced_gamma, "0.95 1.096 56.8 inf 0.985");
  EXPECT_EQ(n.seconds, 12.5);
  EXPECT_TRUE(n.closed_loop_stable);
  EXPECT_EQ(n.closed_loop_abscissa, -0.006);
}

TEST(StudyAdapter, ReadsDesignJsonWrittenBeforeThePrimaryFlag) {
  // design.json of studies run before the performance method: closed_loop was the primary method
  const auto j = io::Json::parse(R"({"synthesis": {"gamma": 0.95},
    "reduction": [{"order": 32, "method": "closed_loop", "gamma": 1.096}, {"order": 32, "method": "hankel", "gamma": 56.8},
                  {"order": 39, "method": "closed_loop_smallest", "gamma": 0.985}]})");
  const auto n = study::design_numbers(j);
  EXPECT_EQ(n.reduced_orders, "32 32:hankel 39:closed_loop_smallest");
  EXPECT_EQ(n.reduced_gamma, "1.096 56.8 0.985");
}

TEST(StudyAdapter, NoGuaranteeWhenGammaAtLeastOneOrUnstable) {
  auto a = study::design_numbers(report_today(1.0065, true));
  EXPECT_EQ(a.status, "no_guarantee");
  EXPECT_NE(a.note.find("1.0065"), std::string::npos) << a.note;
  auto b = study::design_numbers(report_today(0.5, false));
  EXPECT_EQ(b.status, "no_guarantee");
  EXPECT_NE(b.note.find("not stable"), std::string::npos) << b.note;
  // Without the design's own flag the rule gamma < 1 and stable decides.
  auto j = report_today(0.99, true);
  j.erase("robust_stability_guaranteed");
  EXPECT_EQ(study::design_numbers(j).status, "ok");
  j["synthesis"]["gamma"] = 1.0;
  EXPECT_EQ(study::design_numbers(j).status, "no_guarantee");
}

TEST(StudyAdapter, DesignStatusAndMissingEntries) {
  auto j = report_today(0.9, true);
  // the design's own status wins: "ok" or the reason there is no guarantee
  j["status"] = "no rho in [rho_min, rho_max] reaches gamma <= gamma_target";
  const auto n = study::design_numbers(j);
  EXPECT_EQ(n.status, "no_guarantee");
  EXPECT_EQ(n.note, "no rho in [rho_min, rho_max] reaches gamma <= gamma_target");
  const auto e = study::design_numbers(io::Json::object());
  EXPECT_TRUE(std::isnan(e.gamma));
  EXPECT_TRUE(std::isnan(e.reduction_022));
  EXPECT_EQ(e.status, "no_guarantee");  // nothing says the loop is stable
  EXPECT_TRUE(e.reduced_orders.empty());
}
