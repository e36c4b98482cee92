// Stage 4b of the design: the residual spectrum of the block upstream (cascaded blocks). See
// stages.hpp ResidualSpectrum.
#include <cmath>

#include "hinflow/design/design.hpp"
#include "hinflow/io/error.hpp"
#include "hinflow/io/h5.hpp"

namespace hinflow::design {

std::vector<double> minimum_phase(const std::vector<double>& omega, const std::vector<double>& magnitude) {
  const std::size_t n = omega.size();
  require(n >= 2 && magnitude.size() == n, "minimum_phase: need at least 2 frequencies and one magnitude each");
  for (std::size_t q = 0; q < n; ++q) {
    require(omega[q] > 0 && std::isfinite(omega[q]) && (q == 0 || omega[q] > omega[q - 1]),
            "minimum_phase: frequencies must be positive and increasing");
    require(magnitude[q] > 0 && std::isfinite(magnitude[q]), "minimum_phase: magnitudes must be positive");
  }
  std::vector<double> L(n);
  for (std::size_t q = 0; q < n; ++q) L[q] = std::log(magnitude[q]);
  const double a = omega.front(), b = omega.back();
  // ln|H| piecewise linear on a grid refined kRefine times (the data's own points among them)
  constexpr int kRefine = 16;
  std::vector<double> nu, Ln;
  for (std::size_t q = 0; q + 1 < n; ++q)
    for (int k = 0; k < kRefine; ++k) {
      const double t = double(k) / kRefine;
      nu.push_back(omega[q] + t * (omega[q + 1] - omega[q]));
      Ln.push_back(L[q] + t * (L[q + 1] - L[q]));
    }
  nu.push_back(b);
  Ln.push_back(L.back());
  std::vector<double> phi(n);
  for (std::size_t q = 0; q < n; ++q) {
    const double w = omega[q], L0 = L[q];
    // the ends, where ln|H| is held: int_0^a and int_b^inf of (c - L0) / (nu^2 - w^2), in closed form
    // (zero at the end points themselves, where c = L0)
    double acc = 0;
    if (q > 0) acc += (L.front() - L0) * std::log((w - a) / (w + a)) / (2 * w);
    if (q + 1 < n) acc += (L.back() - L0) * std::log((b + w) / (b - w)) / (2 * w);
    // the data range by the trapezoidal rule; at nu = w the integrand's limit L'(w) / (2 w)
    auto f = [&](std::size_t j) {
      const double d = nu[j] * nu[j] - w * w;
      if (std::abs(nu[j] - w) > 1e-12 * w) return (Ln[j] - L0) / d;
      const std::size_t j0 = j > 0 ? j - 1 : j, j1 = j + 1 < nu.size() ? j + 1 : j;
      return (Ln[j1] - Ln[j0]) / (nu[j1] - nu[j0]) / (2 * w);
    };
    for (std::size_t j = 0; j + 1 < nu.size(); ++j) acc += 0.5 * (f(j) + f(j + 1)) * (nu[j + 1] - nu[j]);
    phi[q] = 2 * w / M_PI * acc;
  }
  return phi;
}

ResidualSpectrum residual_spectrum(const std::string& file, const GrowthBand& band, int order) {
  ResidualSpectrum r;
  r.file = file;
  const io::H5Reader h(file);
  const std::vector<double> x = h.read("x");
  r.omega = h.read("omega");
  const Eigen::MatrixXcd zu = h.read_complex_matrix("Z_uncontrolled"), zc = h.read_complex_matrix("Z_controlled");
  const auto nw = static_cast<Eigen::Index>(r.omega.size()), nx = static_cast<Eigen::Index>(x.size());
  if (nw < 2 || nx < 2 || zu.rows() != nw || zu.cols() != nx || zc.rows() != nw || zc.cols() != nx)
    throw InputError("design.disturbance.residual: " + file + " is not a closed-loop analysis (datasets omega, x, "
                     "Z_uncontrolled and Z_controlled of omega x x, as hinflow design writes closedloop.h5)");
  const Eigen::Index last = nx - 1;
  Eigen::Index before = 0;  // the analysis point nearest 10 pi before the last
  for (Eigen::Index i = 0; i < nx; ++i)
    if (std::abs(x[std::size_t(i)] - (x.back() - 10 * M_PI)) < std::abs(x[std::size_t(before)] - (x.back() - 10 * M_PI)))
      before = i;
  if (std::abs(x[std::size_t(before)] - (x.back() - 10 * M_PI)) > 1.0)
    throw InputError("design.disturbance.residual: " + file + " has no analysis point 10 pi before its last (x = " +
                     number_text(x.back(), 6) + "): T's independence of x cannot be checked");
  r.x = x.back();
  // T at both points; v: how much |T| still changes over the last 10 pi
  std::vector<double> v;
  for (Eigen::Index q = 0; q < nw; ++q) {
    const std::complex<double> t = zc(q, last) / zu(q, last), t0 = zc(q, before) / zu(q, before);
    r.T.push_back(t);
    v.push_back(std::abs(std::abs(t) / std::abs(t0) - 1));
    const double w = r.omega[std::size_t(q)];
    if (w < band.lo || w > band.hi) continue;
    r.x_variation = std::max(r.x_variation, v.back());
    if (std::abs(t) > r.peak) r.peak = std::abs(t), r.peak_omega = w;
  }
  if (!(r.peak > 0))
    throw InputError("design.disturbance.residual: " + file + " has no analysis frequency in the growth band [" +
                     number_text(band.lo, 4) + ", " + number_text(band.hi, 4) + "]");
  // The fitting range (rule): the frequencies around the growth peak over which |T| is settled in x
  // to kSettled, the TS wave alone; outside it the wave has decayed below the other modes and
  // T = Zc / Zu there is a ratio of small numbers that still depends on x (measured on the paper
  // design: a spike of 4.9 at omega = 0.32).
  constexpr double kSettled = 0.05;
  std::size_t ipk = 0;
  for (std::size_t q = 0; q < r.omega.size(); ++q)
    if (std::abs(r.omega[q] - band.peak) < std::abs(r.omega[ipk] - band.peak)) ipk = q;
  std::size_t lo = ipk, hi = ipk;
  while (lo > 0 && v[lo - 1] < kSettled) --lo;
  while (hi + 1 < v.size() && v[hi + 1] < kSettled) ++hi;
  r.fit_lo = r.omega[lo];
  r.fit_hi = r.omega[hi];
  // Only |T| counts (stages.hpp), and T itself need not be stable: Zu may have zeros in the right
  // half-plane (the long convective delay from the disturbing pair), and a stable fit of T then
  // misses it (measured on the paper design: 95 % of the peak at order 8). The fit is of the
  // minimum-phase function with T's magnitude on [fit_lo, fit_hi] instead.
  const std::vector<double> band_w(r.omega.begin() + long(lo), r.omega.begin() + long(hi) + 1);
  std::vector<double> band_mag;
  for (std::size_t q = lo; q <= hi; ++q) band_mag.push_back(std::abs(r.T[q]));
  const std::vector<double> phase = minimum_phase(band_w, band_mag);
  std::vector<std::complex<double>> mp;
  for (std::size_t q = 0; q < band_w.size(); ++q) mp.push_back(std::polar(band_mag[q], phase[q]));
  r.fit = control::fit_siso(band_w, mp, std::vector<double>(mp.size(), 1.0), order, r.fit_lo, r.fit_hi);
  // what the design sees is |T| / peak, so the error that counts is against the peak
  double e = 0;
  for (std::size_t q = 0; q < band_w.size(); ++q)
    e = std::max(e, std::abs(std::abs(r.fit.model.eval({0.0, band_w[q]})(0, 0)) - band_mag[q]) / r.peak);
  r.relative_error = e;
  if (!(r.relative_error <= 0.05))
    throw InputError("design.disturbance.residual: the order-" + std::to_string(order) + " fit of |T| = |Zc / Zu| from " +
                     file + " misses it by " + number_text(100 * r.relative_error, 3) + " % of its peak over [" +
                     number_text(r.fit_lo, 4) + ", " + number_text(r.fit_hi, 4) + "]; raise design.disturbance.residual_order");
  r.weight = r.fit.model;
  r.weight.C /= r.peak;
  r.weight.D /= r.peak;
  return r;
}

}  // namespace hinflow::design
