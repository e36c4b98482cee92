// Stage 9 of the design: the closed-loop frequency analysis of Section III-B (Figs. 9-11). See
// stages.hpp.
#include <algorithm>
#include <cmath>
#include <limits>

#include "hinflow/io/error.hpp"

#include "hinflow/design/design.hpp"
#include "hinflow/numerics/grid.hpp"

namespace hinflow::design {

using Eigen::MatrixXcd;
using cd = std::complex<double>;

double band_integral(const std::vector<double>& w, const std::vector<double>& f, double lo, double hi) {
  double acc = 0;
  for (std::size_t q = 0; q + 1 < w.size(); ++q) {
    const double a = std::max(lo, w[q]), b = std::min(hi, w[q + 1]);
    if (!(b > a)) continue;
    auto at = [&](double v) { return f[q] + (f[q + 1] - f[q]) * (v - w[q]) / (w[q + 1] - w[q]); };
    acc += 0.5 * (at(a) + at(b)) * (b - a);
  }
  return acc;
}

namespace {

/// The sensors [upstream, 1..k] and the unmeasured probes p.analysis_probes past the last sensor,
/// each on the analysis grid r.x.
std::vector<ProbeReduction> probe_reductions(const ClosedLoopAnalysis& r, const Geometry& g, const DesignParameters& p,
                                             const GrowthBand& band) {
  std::vector<ProbeReduction> out;
  const auto ys = g.measured();
  for (std::size_t i = 0; i < ys.size(); ++i)
    out.push_back({i == 0 ? "upstream sensor" : "sensor " + std::to_string(i), ys[i], true, {}, 0, 0, 0});
  for (double d : p.analysis_probes)
    out.push_back({"last sensor + " + number_text(d / M_PI, 4) + " pi", g.sensors.back() + d, false, {}, 0, 0, 0});
  for (auto& pr : out) {
    const auto it = std::min_element(r.x.begin(), r.x.end(), [&](double a, double b) {
      return std::abs(a - pr.x) < std::abs(b - pr.x);
    });
    const auto i = static_cast<Eigen::Index>(it - r.x.begin());
    if (it == r.x.end() || std::abs(*it - pr.x) > 1e-6)
      throw InputError("design.analysis.probes: the probe at x - x0 = " + number_text(pr.x, 6) +
                       " is not on the analysis grid (multiples of 5 channel.delta from the sensors)");
    const BandReduction b = band_reduction(r.omega, r.Zu.col(i), r.Zc.col(i), band);
    pr.reduction = b.per_omega;
    pr.min_in_band = b.worst;
    pr.omega_of_min = b.worst_omega;
    pr.band_rms = b.band_rms;
  }
  return out;
}

}  // namespace

BandReduction band_reduction(const std::vector<double>& omega, const Eigen::VectorXcd& zu, const Eigen::VectorXcd& zc,
                             const GrowthBand& band) {
  BandReduction b;
  b.worst = std::numeric_limits<double>::infinity();
  std::vector<double> eu, ec;
  for (std::size_t q = 0; q < omega.size(); ++q) {
    const double au = std::abs(zu(static_cast<Eigen::Index>(q))), ac = std::abs(zc(static_cast<Eigen::Index>(q)));
    b.per_omega.push_back(au / ac);
    eu.push_back(au * au);
    ec.push_back(ac * ac);
    if (omega[q] >= band.lo && omega[q] <= band.hi && au / ac < b.worst) {
      b.worst = au / ac;
      b.worst_omega = omega[q];
    }
  }
  b.band_rms = std::sqrt(band_integral(omega, eu, band.lo, band.hi) / band_integral(omega, ec, band.lo, band.hi));
  return b;
}

PairResponse analysis_response(const channel::ModelParameters& chan, const Geometry& g, const DesignParameters& p,
                               bool progress) {
  std::vector<double> wa = numerics::linear_grid(p.analysis_lo, p.analysis_hi, p.analysis_points);
  if (std::none_of(wa.begin(), wa.end(), [](double v) { return std::abs(v - kReferenceOmega) < 1e-12; }))
    wa.push_back(kReferenceOmega);
  std::sort(wa.begin(), wa.end());
  return pair_response(chan, g.xi_lo, g.xi_hi, wa, progress);
}

ClosedLoopAnalysis closed_loop_analysis(const PairResponse& pa, const Geometry& g, const DesignParameters& p,
                                        const control::StateSpace& K, const GrowthBand& band, bool keep_fields) {
  ClosedLoopAnalysis r;
  const auto& wa = pa.data.omega;
  const int m = static_cast<int>(g.pairs.size()), k = static_cast<int>(g.sensors.size());
  for (double x = std::ceil(g.analysis_lo / pa.step) * pa.step; x <= g.analysis_hi + 1e-9; x += pa.step) r.x.push_back(x);
  const int nx = static_cast<int>(r.x.size()), nw = static_cast<int>(wa.size());
  r.omega = wa;
  r.Zu.resize(nw, nx);
  r.Zc.resize(nw, nx);
  r.U.resize(nw, m);
  const auto ysens = g.measured();
  // Shear along x with the controller (physical units): u = (I - K G_y)^{-1} K d_y at each omega,
  // with the "true" (data) responses G_y from the pairs to the sensors [upstream, 1..k].
  for (int q = 0; q < nw; ++q) {
    MatrixXcd Gy(k + 1, m);
    Eigen::VectorXcd dy(k + 1);
    for (int i = 0; i <= k; ++i) {
      dy(i) = pa.at(q, ysens[static_cast<std::size_t>(i)] - p.disturbance_pair);
      for (int j = 0; j < m; ++j) Gy(i, j) = pa.at(q, ysens[static_cast<std::size_t>(i)] - g.pairs[static_cast<std::size_t>(j)]);
    }
    MatrixXcd Kj = K.eval({0.0, wa[static_cast<std::size_t>(q)]});
    Eigen::VectorXcd u = (MatrixXcd::Identity(m, m) - Kj * Gy).partialPivLu().solve(Kj * dy);
    r.U.row(q) = u.transpose();
    // control effort: transpiration |v_w| = |q| (|dl/dx| = 1 on a panel) per unit upstream shear
    const cd pump = pa.pump.transfer({0.0, wa[static_cast<std::size_t>(q)]});
    r.peak_effort = std::max(r.peak_effort, (u * pump).cwiseAbs().maxCoeff() / std::abs(dy(0)));
    for (int i = 0; i < nx; ++i) {
      const cd d = pa.at(q, r.x[static_cast<std::size_t>(i)] - p.disturbance_pair);
      cd z = d;
      for (int j = 0; j < m; ++j) z += pa.at(q, r.x[static_cast<std::size_t>(i)] - g.pairs[static_cast<std::size_t>(j)]) * u(j);
      r.Zu(q, i) = d;
      r.Zc(q, i) = z;
    }
  }
  // downstream reduction factor (Fig. 11)
  const double xd = g.sensors.back() + p.analysis_downstream;
  int id = 0, i22 = 0, ipk = 0;
  for (int i = 0; i < nx; ++i)
    if (std::abs(r.x[static_cast<std::size_t>(i)] - xd) < std::abs(r.x[static_cast<std::size_t>(id)] - xd)) id = i;
  for (int q = 0; q < nw; ++q)
  {
    if (std::abs(wa[static_cast<std::size_t>(q)] - kReferenceOmega) <
        std::abs(wa[static_cast<std::size_t>(i22)] - kReferenceOmega))
      i22 = q;
    if (std::abs(wa[static_cast<std::size_t>(q)] - band.peak) < std::abs(wa[static_cast<std::size_t>(ipk)] - band.peak)) ipk = q;
  }
  r.downstream_x = r.x[static_cast<std::size_t>(id)];
  r.reduction_022 = std::abs(r.Zu(i22, id)) / std::abs(r.Zc(i22, id));
  r.reduction_peak = std::abs(r.Zu(ipk, id)) / std::abs(r.Zc(ipk, id));
  r.reduction_min = 1e300;
  for (int q = 0; q < nw; ++q) {
    if (wa[static_cast<std::size_t>(q)] < band.lo || wa[static_cast<std::size_t>(q)] > band.hi) continue;
    const double f = std::abs(r.Zu(q, id)) / std::abs(r.Zc(q, id));
    if (f < r.reduction_min) r.reduction_min = f, r.reduction_min_omega = wa[static_cast<std::size_t>(q)];
    r.reduction_max = std::max(r.reduction_max, f);
  }
  r.probes = probe_reductions(r, g, p, band);
  r.listed_lo = std::max(wa.front(), band.lo - 0.5 * (band.hi - band.lo));
  r.listed_hi = std::min(wa.back(), band.hi + 0.5 * (band.hi - band.lo));
  r.band = band;
  r.growth_peak_omega = wa[static_cast<std::size_t>(ipk)];
  r.disturbance_pair = p.disturbance_pair;
  if (!keep_fields) {
    r.Zu.resize(0, 0);
    r.Zc.resize(0, 0);
  }
  return r;
}

}  // namespace hinflow::design
