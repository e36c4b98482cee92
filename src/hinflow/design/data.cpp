// Stages 1-4 of the design: channel data (eq. (21)), disturbance model (eqs. (25)-(26)),
// row fits (Section II-B) and the weight shapes (Section III-A). See stages.hpp.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "hinflow/control/interconnect.hpp"
#include "hinflow/design/design.hpp"
#include "hinflow/io/error.hpp"

namespace hinflow::design {
namespace {

using control::StateSpace;
using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using cd = std::complex<double>;

// The disturbance model F(s) of eq. (26): a cascade of SISO stages (stages[0] first, from the
// upstream sensor down) with a tap after each of the given stage counts (increasing or not): row
// r is the shear after taps[r] stages.
StateSpace cascade_taps(const std::vector<StateSpace>& stages, const std::vector<int>& taps) {
  const int ns = *std::max_element(taps.begin(), taps.end());
  int n = 0;
  for (int i = 0; i < ns; ++i) n += stages[static_cast<std::size_t>(i)].states();
  const int nt = static_cast<int>(taps.size());
  MatrixXd A = MatrixXd::Zero(n, n), B = MatrixXd::Zero(n, 1);
  MatrixXd C = MatrixXd::Zero(nt, n), D = MatrixXd::Zero(nt, 1);
  MatrixXd Cs = MatrixXd::Zero(1, n);  // the shear after the stages so far: Cs x + Ds w
  double Ds = 1.0;
  for (int i = 0, o = 0; i < ns; ++i) {
    const StateSpace& f = stages[static_cast<std::size_t>(i)];
    const int ni = f.states();
    const double d = f.D(0, 0);
    A.block(o, o, ni, ni) += f.A;
    A.middleRows(o, ni) += f.B * Cs;
    B.middleRows(o, ni) += f.B * Ds;
    MatrixXd Cn = d * Cs;
    Cn.block(0, o, 1, ni) += f.C;
    Cs = Cn;
    Ds *= d;
    o += ni;
    for (int r = 0; r < nt; ++r)
      if (taps[static_cast<std::size_t>(r)] == i + 1) {
        C.row(r) = Cs;
        D(r, 0) = Ds;
      }
  }
  return {A, B, C, D};
}

double round_to_grid(double x, double step) { return std::round(x / step) * step; }

}  // namespace

std::vector<double> Geometry::measured() const {
  std::vector<double> v = {upstream};
  v.insert(v.end(), sensors.begin(), sensors.end());
  return v;
}

Geometry design_geometry(const DesignParameters& p) {
  Geometry g;
  for (int i = 0; i < p.sensors; ++i) g.sensors.push_back(p.first_sensor + i * p.sensor_spacing);
  for (int j = 0; j < p.pairs; ++j) g.pairs.push_back(j * p.pair_spacing);
  g.upstream = p.first_sensor - p.upstream_sensor;
  const double last = g.sensors.back();
  g.analysis_lo = std::min(g.upstream, 0.0) - 4 * M_PI;
  g.analysis_hi = std::max(last, g.pairs.back()) + p.analysis_downstream + 10 * M_PI;
  const double far = g.pairs.back();
  g.xi_lo = std::min({g.upstream - far, g.sensors.front() - far, g.analysis_lo - far, p.disturbance_x});
  g.xi_hi = std::max({last, p.disturbance_x + 2 * M_PI, g.analysis_hi - p.disturbance_pair});
  if (p.objective == Objective::Downstream)  // the far points of rule (e), from pair 1
    for (double d : p.objective_points) g.xi_hi = std::max(g.xi_hi, last + d);
  return g;
}

cd PairResponse::at(int q, double xi) const {
  const double pos = (xi - data.x.front()) / step;
  const long i = std::lround(pos);
  if (i < 0 || i >= static_cast<long>(data.x.size()) || std::abs(pos - static_cast<double>(i)) > 1e-6)
    throw InputError("design: offset " + std::to_string(xi / M_PI) +
                     " pi is not on the output grid (sensor and pair positions must be multiples of 5 channel.delta)");
  return data.G(q, i);
}

PairResponse pair_response(const channel::ModelParameters& base, double xi_lo, double xi_hi,
                           const std::vector<double>& omega, bool progress) {
  channel::ModelParameters p = base;
  const double step = p.delta * p.sample_every;
  const double lo = std::floor(xi_lo / step - 1e-9) - 1, hi = std::ceil(xi_hi / step + 1e-9) + 1;
  p.data_begin = p.x0 + lo * step;
  p.data_end = p.x0 + hi * step;
  channel::ChannelModel model(p);
  channel::FreqRespOptions o;
  o.progress = progress;
  PairResponse r;
  r.data = channel::frequency_response(model, omega, o);
  r.step = step;
  r.pump = p.pump;
  return r;
}

ChannelData channel_data(const channel::ModelParameters& chan, const DesignParameters& p,
                         const std::vector<double>& omega, bool progress) {
  ChannelData d;
  d.geometry = design_geometry(p);
  d.pair = pair_response(chan, d.geometry.xi_lo, d.geometry.xi_hi, omega, progress);
  d.G.omega = omega;
  const auto& g = d.geometry;
  for (std::size_t q = 0; q < omega.size(); ++q) {
    MatrixXcd m(p.sensors, p.pairs);
    for (int i = 0; i < p.sensors; ++i)
      for (int j = 0; j < p.pairs; ++j) m(i, j) = d.pair.at(static_cast<int>(q), g.sensors[i] - g.pairs[j]);  // eq. (21)
    d.G.data.push_back(m);
  }
  return d;
}

// ---- 2. disturbance model ---------------------------------------------------------------------

DisturbanceModel disturbance_model(const PairResponse& pair, const DesignParameters& p,
                                   const std::vector<double>& omega) {
  DisturbanceModel r;
  r.omega = omega;
  const double x = round_to_grid(p.disturbance_x, pair.step);
  for (std::size_t q = 0; q < omega.size(); ++q)
    r.f2pi.push_back(pair.at(static_cast<int>(q), x + 2 * M_PI) / pair.at(static_cast<int>(q), x));  // eq. (25)
  // Growth band: spatial growth per 2 pi from the least-squares slope of ln|G| over the 30 pi
  // before x (robust where G(x) itself nearly vanishes and the ratio F_2pi spikes); the run of
  // growth > 1 around its maximum, crossings interpolated in omega.
  std::vector<double> growth(omega.size());
  {
    std::vector<double> xs;
    for (std::size_t i = 0; i < pair.data.x.size(); ++i) xs.push_back(pair.data.x[i]);
    for (std::size_t q = 0; q < omega.size(); ++q) {
      std::vector<cd> g(xs.size());
      for (std::size_t i = 0; i < xs.size(); ++i) g[i] = pair.data.G(static_cast<Eigen::Index>(q), static_cast<Eigen::Index>(i));
      growth[q] = channel::fit_downstream(xs, g, x - 30 * M_PI, x + 2 * M_PI).growth_per_2pi;
    }
  }
  r.growth = growth;
  int ipk = -1;
  for (std::size_t q = 0; q < omega.size(); ++q)
    if (omega[q] > 0.01 && omega[q] < 2.0 && (ipk < 0 || growth[q] > growth[static_cast<std::size_t>(ipk)]))
      ipk = static_cast<int>(q);
  if (ipk < 0 || growth[static_cast<std::size_t>(ipk)] <= 1.0)
    throw InputError("design: the channel shows no spatial growth (largest growth per 2 pi " +
                     std::to_string(ipk < 0 ? 0.0 : growth[static_cast<std::size_t>(ipk)]) +
                     " <= 1): the flow is stable at this Reynolds number, there is nothing to control");
  auto crossing = [&](int a, int b) {  // growth - 1 changes sign between omega[a] and omega[b]
    const double fa = growth[static_cast<std::size_t>(a)] - 1, fb = growth[static_cast<std::size_t>(b)] - 1;
    return omega[a] + (omega[b] - omega[a]) * fa / (fa - fb);
  };
  int lo = ipk, hi = ipk;
  while (lo > 0 && growth[static_cast<std::size_t>(lo - 1)] > 1) --lo;
  while (hi + 1 < static_cast<int>(omega.size()) && growth[static_cast<std::size_t>(hi + 1)] > 1) ++hi;
  r.band_lo = lo > 0 ? crossing(lo - 1, lo) : omega[lo];
  r.band_hi = hi + 1 < static_cast<int>(omega.size()) ? crossing(hi, hi + 1) : omega[hi];
  r.band_centre = std::sqrt(r.band_lo * r.band_hi);
  r.peak_omega = omega[static_cast<std::size_t>(ipk)];
  r.peak_growth = growth[static_cast<std::size_t>(ipk)];
  const double shift = p.band_shift ? r.band_centre / p.band_reference : 1.0;
  r.fit_lo = p.disturbance_lo * shift;
  r.fit_hi = p.disturbance_hi * shift;
  r.fit = control::fit_siso(omega, r.f2pi, std::vector<double>(omega.size(), 1.0), p.disturbance_order, r.fit_lo,
                            r.fit_hi);
  // eq. (26): the wave from the upstream sensor to sensor 1 (design.upstream_sensor) and from each
  // sensor to the next (design.sensor_spacing), each distance as whole F_2pi stages and, for what
  // is left of it (the paper's 4 pi and 2 pi leave nothing), one stage F_r fitted like F_2pi from
  // the data between x and x + r (eq. (25) with r for 2 pi), so that the model's wave has the
  // phase the data has at every sensor.
  std::vector<StateSpace> chain;
  const auto stage_of = [&](double rest) {
    for (const auto& st : r.other_stages)
      if (std::abs(st.distance - rest) < 1e-9) return st.fit.model;
    const double xr = round_to_grid(x + rest, pair.step);
    if (std::abs(xr - (x + rest)) > 1e-6 * (1 + std::abs(x)))
      throw InputError("design: the disturbance model needs the wave over " + number_text(rest / M_PI, 6) +
                       " pi, which is not a multiple of the response grid's step (design.upstream_sensor, "
                       "design.sensor_spacing)");
    std::vector<cd> data;
    for (std::size_t q = 0; q < omega.size(); ++q)
      data.push_back(pair.at(static_cast<int>(q), xr) / pair.at(static_cast<int>(q), x));
    r.other_stages.push_back(
        {rest, control::fit_siso(omega, data, std::vector<double>(omega.size(), 1.0), p.disturbance_order, r.fit_lo,
                                 r.fit_hi)});
    return r.other_stages.back().fit.model;
  };
  const auto advance = [&](double d) {  // the stages over a distance d > 0
    const double n = std::floor(d / (2 * M_PI) + 1e-9), rest = d - n * 2 * M_PI;
    for (int i = 0; i < static_cast<int>(n); ++i) chain.push_back(r.fit.model);
    if (rest > 1e-9 * (1 + d)) chain.push_back(stage_of(rest));
  };
  std::vector<int> taps;
  for (int i = 0; i < p.sensors; ++i) {
    advance(i == 0 ? p.upstream_sensor : p.sensor_spacing);
    taps.push_back(static_cast<int>(chain.size()));
  }
  r.F = cascade_taps(chain, taps);
  if (p.objective == Objective::Downstream) {
    // Rule (e): a point d past the last sensor is d / 2pi further F_2pi stages down the cascade.
    const int last = static_cast<int>(chain.size());
    for (double d : p.objective_points) {
      const double n = d / (2 * M_PI);
      if (!(n > 0.5) || std::abs(n - std::round(n)) > 1e-9 * n)
        throw InputError("design.objective_points: each point must be a positive whole multiple of 2 pi past the last "
                         "sensor (a whole number of F_2pi stages of eq. (26)), got " + number_text(d / M_PI, 6) + " pi");
      r.far.distance.push_back(d);
      r.far.stages.push_back(last + static_cast<int>(std::lround(n)));
      taps.push_back(r.far.stages.back());
    }
    while (static_cast<int>(chain.size()) < *std::max_element(taps.begin(), taps.end())) chain.push_back(r.fit.model);
    r.far.F = cascade_taps(chain, taps);
  }
  double fpeak = 0, fpeak_w = 0;
  for (std::size_t q = 0; q < omega.size(); ++q)
    if (std::abs(r.f2pi[q]) > fpeak && omega[q] >= r.fit_lo && omega[q] <= r.fit_hi)
      fpeak = std::abs(r.f2pi[q]), fpeak_w = omega[q];
  r.x = x;
  r.weight_shift = shift;
  r.fit_peak_gain = fpeak;
  r.fit_peak_omega = fpeak_w;
  return r;
}

// ---- 3. row fits ----------------------------------------------------------------------------------

RowFits fit_rows(const control::FrequencyResponse& data, const DesignParameters& p) {
  RowFits r;
  const auto weight = control::magnitude_weight(fit_weight(), data.omega);
  const int k = static_cast<int>(data.data.front().rows());
  control::FitOptions fo;
  fo.row_initial_poles = p.warm_start_poles;
  // Relaxed VF converges linearly here (the weighted error shrinks by ~0.6 per relocation in its
  // last digits): allow 100 relocations and call it converged when the error of the last 4 varies
  // by < 1e-9 (relative); the improvement still available is then below ~1e-8 of the error.
  fo.iterations = 100;
  fo.error_tolerance = 1e-9;
  if (!p.row_orders.empty()) {
    r.orders = p.row_orders;
    r.fit = control::fit_mimo(data, r.orders, weight, fo);
  } else {
    // Automatic orders: per row, the smallest even order meeting the error target.
    for (int i = 0; i < k; ++i) {
      control::FrequencyResponse row;
      row.omega = data.omega;
      for (const auto& g : data.data) row.data.push_back(g.row(i));
      control::FitOptions ro = fo;
      ro.row_initial_poles.clear();
      int chosen = p.order_max;
      for (int n = p.order_min + (p.order_min % 2); n <= p.order_max; n += 2) {
        if (static_cast<std::size_t>(i) < p.warm_start_poles.size() &&
            static_cast<int>(p.warm_start_poles[i].size()) == n)
          ro.row_initial_poles = {p.warm_start_poles[i]};
        else
          ro.row_initial_poles.clear();
        auto f = control::fit_mimo(row, {n}, weight, ro);
        if (f.rows[0].relative_error_in(p.error_band_lo, p.error_band_hi) <= p.fit_tolerance) {
          chosen = n;
          break;
        }
      }
      r.orders.push_back(chosen);
    }
    r.fit = control::fit_mimo(data, r.orders, weight, fo);
  }
  r.automatic_orders = p.row_orders.empty();
  r.warm_started = !p.warm_start_poles.empty();
  r.error_band_lo = p.error_band_lo;
  r.error_band_hi = p.error_band_hi;
  if (!control::is_stable(r.fit.model)) throw std::runtime_error("design: the fitted model is not stable");
  return r;
}

// ---- 4. weights -----------------------------------------------------------------------------------

Weights design_weights(double shift, double centre, double bandwidth, double band_reference) {
  Weights w;
  w.shift = shift;
  w.centre = centre;
  w.bandwidth = bandwidth;
  if (bandwidth != 1.0 && !(band_reference > 0))
    throw std::logic_error("design_weights: a band stretch needs the printed band's centre (band_reference > 0)");
  const BandStretch st{bandwidth, band_reference};  // rule (d2), in the printed axis
  auto unit_at = [&](StateSpace g) {  // |g(j centre)| = 1
    const double a = std::abs(g.eval({0.0, centre})(0, 0));
    g.C /= a;
    g.D /= a;
    return g;
  };
  w.w2 = unit_at(frequency_scaled(weight_w2(1.0, st), shift));
  w.w3 = unit_at(frequency_scaled(weight_w3(st), shift));
  w.W4 = frequency_scaled(weight_W4(st), shift);
  return w;
}

}  // namespace hinflow::design
