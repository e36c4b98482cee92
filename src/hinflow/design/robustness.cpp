// Robustness of a design to the Reynolds number:
// the nu-gap between the nominal model and the channel's data at another Re against the
// generalised stability margin b(P, K) (a certificate of closed-loop stability there), and the
// linear downstream reduction factor at that Re (Section III-B analysis with that Re's data).
#include <algorithm>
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

ReynoldsRobustness reynolds_robustness(const channel::ModelParameters& chan, const DesignParameters& p,
                                       const control::StateSpace& plant, const control::StateSpace& controller,
                                       int nmeas, int ncon, double shear_scale, const std::vector<double>& omega,
                                       bool progress, const UncertaintyModel& unc, const Weights& w, bool guaranteed) {
  // nominal measured plant P22 (design units): [upstream; sensors] <- pump inputs
  const control::StateSpace P22(plant.A, plant.B.rightCols(ncon), plant.C.bottomRows(nmeas),
                                plant.D.bottomRightCorner(nmeas, ncon));
  ReynoldsRobustness out;
  out.stability_margin_b = control::stability_margin(P22, controller);
  const control::StateSpace Kphys = to_physical_controller(controller, shear_scale);
  for (double re : p.analyse_re) {
    io::throw_if_stop_requested("design");
    channel::ModelParameters c = chan;
    c.re = re;
    const ChannelData d = channel_data(c, p, omega, progress);
    ReynoldsPoint pt;
    pt.re = re;
    pt.gap = control::nu_gap(P22, measured_data(d, shear_scale));
    control::FrequencyResponse g = d.G;
    for (auto& m : g.data) m /= shear_scale;
    pt.model_set_worst_ratio = model_set_worst_ratio(g, unc, w);
    pt.in_model_set = pt.model_set_worst_ratio <= 1 + kModelSetRatioTolerance;
    pt.certified_stable = (guaranteed && pt.in_model_set) || pt.gap.gap < out.stability_margin_b;
    try {
      const DisturbanceModel dm = disturbance_model(d.pair, p, omega);
      const PairResponse pa = analysis_response(c, d.geometry, p, progress);
      pt.analysis = closed_loop_analysis(pa, d.geometry, p, Kphys, dm.band(), false);
      pt.growth_peak_omega = dm.peak_omega;
    } catch (const InputError& e) {
      pt.analysis_error = e.what();
    }
    if (std::abs(re - chan.re) < 1e-9 * chan.re) out.nominal_certified = pt.certified_stable;
    out.points.push_back(std::move(pt));
  }
  // the certified interval: the run of certified Reynolds numbers around the design's (sorted list)
  std::vector<std::pair<double, bool>> cs;
  for (const auto& r : out.points) cs.emplace_back(r.re, r.certified_stable);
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
    out.has_interval = true;
    out.certified_lo = cs[static_cast<std::size_t>(lo)].first;
    out.certified_hi = cs[static_cast<std::size_t>(hi)].first;
  }
  return out;
}

}  // namespace hinflow::design
