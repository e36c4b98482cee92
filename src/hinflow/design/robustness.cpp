// Robustness of a design to the Reynolds number (issue: one controller for Re in [8000, 12000]):
// the nu-gap between the nominal model and the channel's data at another Re against the
// generalised stability margin b(P, K) (a certificate of closed-loop stability there), and the
// linear downstream reduction factor at that Re (Section III-B analysis with that Re's data).
#include <cmath>

#include "hinflow/control/robustness.hpp"
#include "hinflow/design/design.hpp"
#include "hinflow/io/interrupt.hpp"

namespace hinflow::design {

control::FrequencyResponse measured_data(const ChannelData& d, double shear_scale) {
  control::FrequencyResponse r;
  r.omega = d.G.omega;
  const auto& g = d.geometry;
  const int k = static_cast<int>(g.sensors.size()), m = static_cast<int>(g.pairs.size());
  for (std::size_t q = 0; q < r.omega.size(); ++q) {
    Eigen::MatrixXcd y(k + 1, m);
    for (int j = 0; j < m; ++j) {
      y(0, j) = d.pair.at(static_cast<int>(q), g.upstream - g.pairs[static_cast<std::size_t>(j)]) / shear_scale;
      for (int i = 0; i < k; ++i) y(i + 1, j) = d.G.data[q](i, j) / shear_scale;
    }
    r.data.push_back(y);
  }
  return r;
}

io::Json reynolds_robustness(const channel::ModelParameters& chan, const DesignParameters& p,
                             const control::StateSpace& plant, const control::StateSpace& controller, int nmeas,
                             int ncon, double shear_scale, const std::vector<double>& omega, bool progress,
                             const UncertaintyModel& unc, const Weights& w, bool guaranteed) {
  // nominal measured plant P22 (design units): [upstream; sensors] <- pump inputs
  const control::StateSpace P22(plant.A, plant.B.rightCols(ncon), plant.C.bottomRows(nmeas),
                                plant.D.bottomRightCorner(nmeas, ncon));
  const double b = control::stability_margin(P22, controller);
  const control::StateSpace Kphys = to_physical_controller(controller, shear_scale);
  io::Json rows = io::Json::array();
  double cert_lo = 0, cert_hi = 0;
  bool nominal_inside = false;
  for (double re : p.robustness_re) {
    io::throw_if_stop_requested("design");
    channel::ModelParameters c = chan;
    c.re = re;
    const ChannelData d = channel_data(c, p, omega, progress);
    const auto gap = control::nu_gap(P22, measured_data(d, shear_scale));
    control::FrequencyResponse g = d.G;
    for (auto& m : g.data) m /= shear_scale;
    const double ratio = model_set_worst_ratio(g, unc, w);
    const bool inside = ratio <= 1 + kModelSetRatioTolerance;
    const bool in_set = guaranteed && inside;
    const bool certified = in_set || gap.gap < b;
    io::Json row = {{"re", re},
                    {"model_set_worst_ratio", ratio},
                    {"in_model_set", inside},
                    {"nu_gap", gap.gap},
                    {"chordal_max", gap.chordal_max},
                    {"chordal_peak_omega", gap.peak_omega},
                    {"winding", gap.winding},
                    {"certified_stable", certified}};
    try {
      const DisturbanceModel dm = disturbance_model(d.pair, p, omega);
      const PairResponse pa = analysis_response(c, d.geometry, p, progress);
      const auto a = closed_loop_analysis(pa, d.geometry, p, Kphys, dm.band(), false);
      row["reduction_factor_at_0.22"] = a.reduction_022;
      row["probes"] = a.report["probes"];
      row["reduction_factor_at_growth_peak"] = a.reduction_peak;
      row["growth_peak_omega"] = dm.peak_omega;
      row["reduction_factor_min_in_growth_band"] = a.reduction_min;
    } catch (const InputError& e) {
      row["analysis_error"] = e.what();
    }
    rows.push_back(row);
    if (std::abs(re - chan.re) < 1e-9 * chan.re) nominal_inside = certified;
  }
  // the certified interval: the run of certified Reynolds numbers around the design's (sorted list)
  std::vector<std::pair<double, bool>> cs;
  for (const auto& r : rows) cs.emplace_back(r["re"].get<double>(), r["certified_stable"].get<bool>());
  std::sort(cs.begin(), cs.end());
  int i0 = -1;
  for (int i = 0; i < static_cast<int>(cs.size()); ++i)
    if (cs[static_cast<std::size_t>(i)].second &&
        (i0 < 0 || std::abs(cs[static_cast<std::size_t>(i)].first - chan.re) < std::abs(cs[static_cast<std::size_t>(i0)].first - chan.re)))
      i0 = i;
  if (i0 >= 0) {
    int lo = i0, hi = i0;
    while (lo > 0 && cs[static_cast<std::size_t>(lo - 1)].second) --lo;
    while (hi + 1 < static_cast<int>(cs.size()) && cs[static_cast<std::size_t>(hi + 1)].second) ++hi;
    cert_lo = cs[static_cast<std::size_t>(lo)].first;
    cert_hi = cs[static_cast<std::size_t>(hi)].first;
  }
  return {{"stability_margin_b", b},
          {"rule", "stable at Re (on the data) if the model set (22) covers the data at Re (Theorem 1 ratio <= 1 + 1e-6, "
                   "with gamma < 1) or nu-gap(nominal model, data at Re) < b(P, K)"},
          {"reynolds", rows},
          {"certified_interval", i0 >= 0 ? io::Json({cert_lo, cert_hi}) : io::Json(nullptr)},
          {"nominal_certified", nominal_inside}};
}

}  // namespace hinflow::design
