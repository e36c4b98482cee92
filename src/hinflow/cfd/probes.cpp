// The measured side of the one measure: amplitudes at the forcing frequencies and the reduction
// against a reference run. See probes.hpp.
#include "hinflow/cfd/probes.hpp"

#include <cmath>

#include "hinflow/io/error.hpp"

namespace hinflow::cfd {

io::Json amplitude_rows(const Eigen::MatrixXd& amplitude) {
  io::Json rows = io::Json::array();
  for (Eigen::Index i = 0; i < amplitude.rows(); ++i) {
    std::vector<double> row(static_cast<std::size_t>(amplitude.cols()));
    for (Eigen::Index f = 0; f < amplitude.cols(); ++f) row[static_cast<std::size_t>(f)] = amplitude(i, f);
    rows.push_back(row);
  }
  return rows;
}

double interpolate_linear(const std::vector<double>& x, const std::vector<double>& f, double t) {
  for (std::size_t q = 0; q + 1 < x.size(); ++q)
    if (t >= x[q] && t <= x[q + 1]) return f[q] + (f[q + 1] - f[q]) * (t - x[q]) / (x[q + 1] - x[q]);
  return NAN;
}

double predicted_forced_rms(const std::vector<double>& reference_amplitude, const std::vector<double>& reduction) {
  double num = 0, den = 0;
  for (std::size_t f = 0; f < reference_amplitude.size(); ++f) {
    const double a = reference_amplitude[f];
    num += a * a;
    den += a * a / (reduction[f] * reduction[f]);
  }
  return std::sqrt(num / den);
}

Eigen::MatrixXd forced_amplitudes(const std::vector<double>& t, const std::vector<double>& y, int ns,
                                  const std::vector<double>& omega, std::size_t from) {
  const int nf = static_cast<int>(omega.size());
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(ns, nf);
  if (nf == 0 || ns == 0 || t.size() <= from) return out;
  const auto n = static_cast<Eigen::Index>(t.size() - from);
  if (n <= 2 * nf + 1) return out;
  Eigen::MatrixXd basis(n, 1 + 2 * nf), rhs(n, ns);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double ti = t[from + static_cast<std::size_t>(i)];
    basis(i, 0) = 1;
    for (int f = 0; f < nf; ++f) {
      basis(i, 1 + 2 * f) = std::cos(omega[static_cast<std::size_t>(f)] * ti);
      basis(i, 2 + 2 * f) = std::sin(omega[static_cast<std::size_t>(f)] * ti);
    }
    for (int s = 0; s < ns; ++s) rhs(i, s) = y[(from + static_cast<std::size_t>(i)) * static_cast<std::size_t>(ns) + static_cast<std::size_t>(s)];
  }
  const Eigen::MatrixXd c = basis.colPivHouseholderQr().solve(rhs);
  for (int s = 0; s < ns; ++s)
    for (int f = 0; f < nf; ++f) out(s, f) = std::hypot(c(1 + 2 * f, s), c(2 + 2 * f, s));
  return out;
}

io::Json MeasuredReduction::json() const {
  io::Json fb = io::Json::array();
  for (bool b : fed_back) fb.push_back(b);
  return {{"quantity", "reference / this run, over the last quarter: rms, and the amplitude at each forcing omega"},
          {"x", x},
          {"fed_back", fb},
          {"rms", rms},
          {"forced_rms", forced_rms},
          {"omega", omega},
          {"per_omega", per_omega}};
}

namespace {
std::vector<double> list(const io::Json& j, const char* key, const std::string& what) {
  if (!j.contains(key)) throw InputError(what + ": its summary.json has no \"" + key + "\" (written by an older hinflow?)");
  return j.at(key).get<std::vector<double>>();
}
}  // namespace

void require_comparable(const io::Json& ref, const std::vector<double>& wc, const std::vector<double>& xc,
                        const std::string& what) {
  const auto wr = list(ref, "forcing_omega", what);
  bool same = wr.size() == wc.size();
  for (std::size_t f = 0; same && f < wr.size(); ++f) same = std::abs(wr[f] - wc[f]) <= 1e-9 * (1 + std::abs(wr[f]));
  if (!same) {
    auto text = [](const std::vector<double>& w) {
      std::string s;
      for (double v : w) s += (s.empty() ? "" : ", ") + number_text(v, 6);
      return "[" + s + "]";
    };
    throw InputError(what + ": the reference is forced at other frequencies (omega " + text(wr) + " against " + text(wc) +
                     " here): a reduction compares runs with the same disturbance");
  }
  const auto xr = list(ref, "sensor_x", what);
  for (double a : xr)
    for (double b : xc)
      if (std::abs(a - b) <= 1e-6) return;
  throw InputError(what + ": the reference has none of this run's sensor positions (cfd.sensors.x)");
}

MeasuredReduction measured_reduction(const io::Json& ref, const io::Json& run, const std::string& what) {
  MeasuredReduction m;
  m.omega = list(run, "forcing_omega", what);
  const auto xc = list(run, "sensor_x", what);
  require_comparable(ref, m.omega, xc, what);
  const auto xr = list(ref, "sensor_x", what);
  const auto rr = list(ref, "sensor_rms_last_quarter", what), rc = list(run, "sensor_rms_last_quarter", what);
  const auto ar = ref.at("sensor_amplitude_last_quarter").get<std::vector<std::vector<double>>>();
  const auto ac = run.at("sensor_amplitude_last_quarter").get<std::vector<std::vector<double>>>();
  const auto fed = run.value("sensor_fed_back", std::vector<bool>(xc.size(), false));
  for (std::size_t i = 0; i < xr.size(); ++i)
    for (std::size_t q = 0; q < xc.size(); ++q) {
      if (std::abs(xr[i] - xc[q]) > 1e-6) continue;
      m.x.push_back(xc[q]);
      m.fed_back.push_back(q < fed.size() && fed[q]);
      m.rms.push_back(rc[q] > 0 ? rr[i] / rc[q] : INFINITY);
      std::vector<double> f;
      double eu = 0, ec = 0;
      for (std::size_t k = 0; k < m.omega.size(); ++k) {
        f.push_back(ac[q][k] > 0 ? ar[i][k] / ac[q][k] : INFINITY);
        eu += ar[i][k] * ar[i][k];
        ec += ac[q][k] * ac[q][k];
      }
      m.per_omega.push_back(f);
      m.forced_rms.push_back(ec > 0 ? std::sqrt(eu / ec) : INFINITY);
    }
  return m;
}

}  // namespace hinflow::cfd
