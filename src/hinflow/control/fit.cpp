#include "hinflow/control/fit.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "hinflow/io/error.hpp"

namespace hinflow::control {

namespace {

using cd = std::complex<double>;

std::string num(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

// Poles in canonical order: each complex pair as (p, conj p) with Im p > 0,
// real poles with Im exactly 0. Sorted by |Im|, then Re, for determinism.
std::vector<cd> canonical_poles(const std::vector<cd>& raw) {
  std::vector<cd> reps;
  for (const cd& p : raw) {
    if (p.imag() > 0.0)
      reps.push_back(p);
    else if (p.imag() == 0.0)
      reps.push_back(p);
  }
  std::sort(reps.begin(), reps.end(), [](const cd& a, const cd& b) {
    if (a.imag() != b.imag()) return a.imag() < b.imag();
    return a.real() < b.real();
  });
  std::vector<cd> out;
  for (const cd& p : reps) {
    out.push_back(p);
    if (p.imag() > 0.0) out.push_back(std::conj(p));
  }
  return out;
}

// Move every pole into the open left half-plane (pole flipping).
void flip_unstable(std::vector<cd>& p, double scale) {
  for (cd& z : p) {
    double re = -std::abs(z.real());
    if (re == 0.0) re = -1e-14 * std::max(scale, std::abs(z));
    z = {re, z.imag()};
  }
}

// Real basis: column i for a real pole 1/(s-p); for a pair (p, p*) at (i, i+1):
// 1/(s-p) + 1/(s-p*) and j/(s-p) - j/(s-p*).
Eigen::MatrixXcd basis(const std::vector<double>& w, const std::vector<cd>& p) {
  const int K = static_cast<int>(w.size()), N = static_cast<int>(p.size());
  Eigen::MatrixXcd Phi(K, N);
  for (int k = 0; k < K; ++k) {
    const cd s(0.0, w[k]);
    for (int i = 0; i < N; ++i) {
      if (p[i].imag() == 0.0) {
        Phi(k, i) = 1.0 / (s - p[i]);
      } else {
        const cd a = 1.0 / (s - p[i]), b = 1.0 / (s - std::conj(p[i]));
        Phi(k, i) = a + b;
        Phi(k, i + 1) = cd(0, 1) * (a - b);
        ++i;
      }
    }
  }
  return Phi;
}

// Stack real and imaginary parts: complex K x n -> real 2K x n.
Eigen::MatrixXd realify(const Eigen::MatrixXcd& M) {
  Eigen::MatrixXd R(2 * M.rows(), M.cols());
  R.topRows(M.rows()) = M.real();
  R.bottomRows(M.rows()) = M.imag();
  return R;
}

// Least squares with column equilibration; a complete orthogonal decomposition gives
// the minimum-norm solution when the columns are (numerically) dependent, which is
// normal in vector fitting once the order exceeds what the data need.
Eigen::MatrixXd lsq(Eigen::MatrixXd A, const Eigen::MatrixXd& b) {
  Eigen::VectorXd sc(A.cols());
  for (int j = 0; j < A.cols(); ++j) {
    const double n = A.col(j).norm();
    sc(j) = n > 0 ? 1.0 / n : 1.0;
    A.col(j) *= sc(j);
  }
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod;
  cod.setThreshold(1e-13);
  cod.compute(A);
  Eigen::MatrixXd x = cod.solve(b);
  return sc.asDiagonal() * x;
}

struct ResidueSolve {
  Eigen::MatrixXd coef;  // N x m real coefficients (c' c'' for pairs)
  Eigen::RowVectorXd d;
  double werr2 = 0.0;    // sum w^2 |e|^2
};

ResidueSolve solve_residues(const std::vector<double>& w, const Eigen::VectorXd& wt, const Eigen::MatrixXcd& F,
                            const std::vector<cd>& p, bool strict) {
  const int N = static_cast<int>(p.size()), m = static_cast<int>(F.cols());
  const Eigen::MatrixXcd Phi = basis(w, p);
  const int nc = N + (strict ? 0 : 1);
  Eigen::MatrixXcd A(F.rows(), nc);
  A.leftCols(N) = wt.asDiagonal() * Phi;
  if (!strict) A.col(N) = wt.cast<cd>();
  const Eigen::MatrixXcd b = wt.asDiagonal() * F;
  const Eigen::MatrixXd x = lsq(realify(A), realify(b));
  ResidueSolve r;
  r.coef = x.topRows(N);
  r.d = strict ? Eigen::RowVectorXd::Zero(m) : Eigen::RowVectorXd(x.row(N));
  const Eigen::MatrixXcd e = A * x.cast<cd>() - b;
  r.werr2 = e.squaredNorm();
  return r;
}

// One relaxed-VF pole relocation. Returns the new (stable, canonical) poles.
std::vector<cd> relocate(const std::vector<double>& w, const Eigen::VectorXd& wt, const Eigen::MatrixXcd& F,
                         const std::vector<cd>& p, const FitOptions& opt, double wscale) {
  const int K = static_cast<int>(w.size()), N = static_cast<int>(p.size()), m = static_cast<int>(F.cols());
  const int n1 = N + (opt.strictly_proper ? 0 : 1);
  const Eigen::MatrixXcd Phi = basis(w, p);
  // Reduced equations in the sigma unknowns x~ = [c~; d~], eliminating each input's
  // own residues by QR (common denominator for the whole row).
  Eigen::MatrixXd Rall(m * (N + 1), N + 1);
  for (int j = 0; j < m; ++j) {
    Eigen::MatrixXcd A(K, n1 + N + 1);
    A.leftCols(N) = wt.asDiagonal() * Phi;
    if (!opt.strictly_proper) A.col(N) = wt.cast<cd>();
    const Eigen::VectorXcd wf = wt.cast<cd>().cwiseProduct(F.col(j));
    A.block(0, n1, K, N) = -(wf.asDiagonal() * Phi);
    A.col(n1 + N) = -wf;
    Eigen::MatrixXd Ar = realify(A);
    // column equilibration does not change the projected equations' solution set
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(Ar);
    Eigen::MatrixXd R = qr.matrixQR().block(n1, n1, N + 1, N + 1).triangularView<Eigen::Upper>();
    Rall.block(j * (N + 1), 0, N + 1, N + 1) = R;
  }
  Eigen::VectorXd ct;  // c~
  double dt = 1.0;     // d~
  bool fixed = !opt.relaxed;
  if (opt.relaxed) {
    // non-triviality: Re sum_k sigma(j w_k) = K, row scaled like the data
    Eigen::MatrixXd A(Rall.rows() + 1, N + 1);
    A.topRows(Rall.rows()) = Rall;
    const double scale = wscale / K;
    A.row(Rall.rows()).head(N) = scale * Phi.colwise().sum().real();
    A(Rall.rows(), N) = scale * K;
    Eigen::VectorXd b = Eigen::VectorXd::Zero(A.rows());
    b(Rall.rows()) = scale * K;
    const Eigen::VectorXd x = lsq(A, b);
    ct = x.head(N);
    dt = x(N);
    if (!(std::abs(dt) > 1e-8)) {  // degenerate d~: fall back to a fixed d~ (Gustavsen 2006)
      fixed = true;
      dt = (dt < 0 ? -1.0 : 1.0) * 1e-8;
      if (dt == 0.0) dt = 1.0;
    }
  }
  if (fixed) {
    if (!opt.relaxed) dt = 1.0;
    ct = lsq(Rall.leftCols(N), -Rall.col(N) * dt);
  }
  // zeros of sigma: eig(Abar - b c~^T / d~)
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(N, N);
  Eigen::VectorXd bv = Eigen::VectorXd::Zero(N);
  for (int i = 0; i < N; ++i) {
    if (p[i].imag() == 0.0) {
      H(i, i) = p[i].real();
      bv(i) = 1.0;
    } else {
      H(i, i) = H(i + 1, i + 1) = p[i].real();
      H(i, i + 1) = p[i].imag();
      H(i + 1, i) = -p[i].imag();
      bv(i) = 2.0;
      ++i;
    }
  }
  H -= bv * ct.transpose() / dt;
  Eigen::EigenSolver<Eigen::MatrixXd> es(H, false);
  std::vector<cd> z(es.eigenvalues().data(), es.eigenvalues().data() + N);
  double sc = 0;
  for (double x : w) sc = std::max(sc, x);
  flip_unstable(z, sc);
  return canonical_poles(z);
}

std::vector<cd> starting_poles(const std::vector<double>& w, int N) {
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  for (double x : w) {
    if (x > 0) lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  if (!(hi > 0)) hi = 1.0;
  if (!std::isfinite(lo) || lo >= hi) lo = hi * 1e-3;
  const int npairs = N / 2;
  std::vector<cd> p;
  for (int i = 0; i < npairs; ++i) {
    const double t = npairs == 1 ? 0.5 : static_cast<double>(i) / (npairs - 1);
    const double b = lo * std::pow(hi / lo, t);
    p.emplace_back(-b / 100.0, b);
    p.emplace_back(-b / 100.0, -b);
  }
  if (N % 2) p.emplace_back(-std::sqrt(lo * hi), 0.0);
  return canonical_poles(p);
}

double pole_change(const std::vector<cd>& a, const std::vector<cd>& b) {
  if (a.size() != b.size()) return std::numeric_limits<double>::infinity();
  double c = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if ((a[i].imag() == 0.0) != (b[i].imag() == 0.0)) return std::numeric_limits<double>::infinity();
    c = std::max(c, std::abs(a[i] - b[i]) / std::max(std::abs(a[i]), 1e-300));
  }
  return c;
}

// Real realisation of one row.
StateSpace realise(const std::vector<cd>& p, const Eigen::MatrixXd& coef, const Eigen::RowVectorXd& d) {
  const int N = static_cast<int>(p.size()), m = static_cast<int>(d.size());
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(N, N), B(N, m), C = Eigen::MatrixXd::Zero(1, N);
  for (int i = 0; i < N; ++i) {
    if (p[i].imag() == 0.0) {
      A(i, i) = p[i].real();
      B.row(i) = coef.row(i);
      C(0, i) = 1.0;
    } else {
      // r/(s-p) + r*/(s-p*) with r = c' + j c'':  A = [[Re p, Im p], [-Im p, Re p]],
      // C = [1 0], B = [2 Re r; -2 Im r].
      A(i, i) = A(i + 1, i + 1) = p[i].real();
      A(i, i + 1) = p[i].imag();
      A(i + 1, i) = -p[i].imag();
      B.row(i) = 2.0 * coef.row(i);
      B.row(i + 1) = -2.0 * coef.row(i + 1);
      C(0, i) = 1.0;
      ++i;
    }
  }
  return StateSpace(A, B, C, d);
}

}  // namespace

double RowFit::relative_error_in(double lo, double hi) const {
  double num2 = 0, den2 = 0;
  for (std::size_t k = 0; k < omega.size(); ++k) {
    if (omega[k] < lo || omega[k] > hi) continue;
    num2 += (fitted.row(k) - data.row(k)).squaredNorm();
    den2 += data.row(k).squaredNorm();
  }
  require(den2 > 0, "relative_error_in: no nonzero data in [" + num(lo) + ", " + num(hi) + "]");
  return std::sqrt(num2 / den2);
}

RowFit fit_row(const std::vector<double>& omega, const Eigen::MatrixXcd& data, const std::vector<double>& weight,
               int order, const FitOptions& opt) {
  const int K = static_cast<int>(omega.size());
  require(order >= 1, "fit order " + std::to_string(order) + " must be at least 1");
  require(!weight.empty(), "fit weight is empty (give one value per frequency)");
  require(K > 0 && data.rows() == K,
          "fit data have " + std::to_string(data.rows()) + " rows for " + std::to_string(K) + " frequencies");
  require(data.cols() >= 1, "fit data have no inputs (0 columns)");
  require(static_cast<int>(weight.size()) == K,
          "fit weight has " + std::to_string(weight.size()) + " values for " + std::to_string(K) + " frequencies");
  require(opt.iterations >= 0, "fit iterations must be >= 0");
  require(opt.omega_min <= opt.omega_max, "fit range omega_min > omega_max");
  for (int k = 0; k < K; ++k) {
    require(std::isfinite(omega[k]) && omega[k] >= 0,
            "fit frequency omega[" + std::to_string(k) + "] = " + num(omega[k]) + " is not finite and >= 0");
    require(std::isfinite(weight[k]) && weight[k] >= 0,
            "fit weight[" + std::to_string(k) + "] = " + num(weight[k]) + " is not finite and >= 0");
    for (int j = 0; j < data.cols(); ++j)
      require(std::isfinite(data(k, j).real()) && std::isfinite(data(k, j).imag()),
              "fit data at omega[" + std::to_string(k) + "] = " + num(omega[k]) + ", input " + std::to_string(j) +
                  " is not finite (NaN or Inf)");
  }
  // fitting set
  std::vector<int> idx;
  for (int k = 0; k < K; ++k)
    if (omega[k] >= opt.omega_min && omega[k] <= opt.omega_max && weight[k] > 0) idx.push_back(k);
  const int Kf = static_cast<int>(idx.size());
  require(Kf >= order + 1, "fit order " + std::to_string(order) + " needs at least " + std::to_string(order + 1) +
                               " frequencies with positive weight in [" + num(opt.omega_min) + ", " +
                               num(opt.omega_max) + "], got " + std::to_string(Kf));
  std::vector<double> w(Kf);
  Eigen::VectorXd wt(Kf);
  Eigen::MatrixXcd F(Kf, data.cols());
  for (int i = 0; i < Kf; ++i) {
    w[i] = omega[idx[i]];
    wt(i) = weight[idx[i]];
    F.row(i) = data.row(idx[i]);
  }
  const double wscale = (wt.asDiagonal() * F).norm();
  require(wscale > 0, "fit data are identically zero in the fitting range");

  std::vector<cd> p;
  if (opt.initial_poles.empty()) {
    p = starting_poles(w, order);
  } else {
    require(static_cast<int>(opt.initial_poles.size()) == order,
            "fit initial_poles has " + std::to_string(opt.initial_poles.size()) + " poles for order " +
                std::to_string(order));
    int up = 0, dn = 0;
    for (const cd& z : opt.initial_poles) {
      require(std::isfinite(z.real()) && std::isfinite(z.imag()), "fit initial_poles has a non-finite pole");
      up += z.imag() > 0;
      dn += z.imag() < 0;
    }
    require(up == dn, "fit initial_poles is not closed under complex conjugation");
    p = opt.initial_poles;
    double sc = 0;
    for (double x : w) sc = std::max(sc, x);
    flip_unstable(p, sc);
    p = canonical_poles(p);
    require(static_cast<int>(p.size()) == order, "fit initial_poles is not closed under complex conjugation");
  }

  // iterate, keeping the best iterate
  std::vector<cd> best_p = p;
  ResidueSolve best = solve_residues(w, wt, F, p, opt.strictly_proper);
  RowFit out;
  for (int it = 0; it < opt.iterations; ++it) {
    std::vector<cd> q = relocate(w, wt, F, p, opt, wscale);
    const double change = pole_change(p, q);
    p = std::move(q);
    out.iterations = it + 1;
    const ResidueSolve r = solve_residues(w, wt, F, p, opt.strictly_proper);
    if (r.werr2 <= best.werr2) {
      best = r;
      best_p = p;
    }
    out.last_pole_change = change;
    out.error_history.push_back(std::sqrt(r.werr2) / wscale);
    if (change < opt.pole_tolerance) {
      out.converged = true;
      out.convergence = "poles settled";
      break;
    }
    const auto& h = out.error_history;
    if (opt.stall_window > 1 && static_cast<int>(h.size()) >= opt.stall_window) {
      const auto first = h.end() - opt.stall_window;
      const auto [lo, hi] = std::minmax_element(first, h.end());
      if (*hi - *lo <= opt.error_tolerance * *lo) {
        out.converged = true;
        out.convergence = "error stalled";
        break;
      }
    }
  }
  if (!out.converged) out.convergence = "iteration limit";

  const int N = order, m = static_cast<int>(data.cols());
  out.poles = best_p;
  out.d = best.d;
  out.residues.resize(N, m);
  for (int i = 0; i < N; ++i) {
    if (best_p[i].imag() == 0.0) {
      out.residues.row(i) = best.coef.row(i).cast<cd>();
    } else {
      for (int j = 0; j < m; ++j) {
        out.residues(i, j) = cd(best.coef(i, j), best.coef(i + 1, j));
        out.residues(i + 1, j) = std::conj(out.residues(i, j));
      }
      ++i;
    }
  }
  out.model = realise(best_p, best.coef, best.d);
  out.omega = omega;
  out.data = data;
  out.fitted.resize(K, m);
  for (int k = 0; k < K; ++k) {
    const cd s(0.0, omega[k]);
    for (int j = 0; j < m; ++j) {
      cd v = out.d(j);
      for (int i = 0; i < N; ++i) v += out.residues(i, j) / (s - best_p[i]);
      out.fitted(k, j) = v;
    }
  }
  out.fitted_points = Kf;
  out.weighted_rms_error = std::sqrt(best.werr2 / (static_cast<double>(Kf) * m));
  out.relative_error = std::sqrt(best.werr2) / wscale;
  const double fmax = F.cwiseAbs().maxCoeff();
  for (int i = 0; i < N; ++i)
    if (out.residues.row(i).norm() / std::abs(best_p[i].real()) < opt.negligible_residue * fmax)
      out.negligible_residues.push_back(i);
  return out;
}

MimoFit fit_mimo(const FrequencyResponse& data, const std::vector<int>& orders, const std::vector<double>& weight,
                 const FitOptions& options) {
  require(!data.data.empty() && data.data.size() == data.omega.size(),
          "fit_mimo: frequency response has " + std::to_string(data.data.size()) + " matrices for " +
              std::to_string(data.omega.size()) + " frequencies");
  const int k = static_cast<int>(data.data[0].rows()), m = static_cast<int>(data.data[0].cols());
  const int K = static_cast<int>(data.omega.size());
  for (int f = 0; f < K; ++f)
    require(data.data[f].rows() == k && data.data[f].cols() == m,
            "fit_mimo: response at omega[" + std::to_string(f) + "] is not " + std::to_string(k) + "x" +
                std::to_string(m));
  require(static_cast<int>(orders.size()) == k, "fit_mimo: " + std::to_string(orders.size()) + " row orders for " +
                                                    std::to_string(k) + " output rows");
  MimoFit out;
  int ntot = 0;
  double werr2 = 0, den2 = 0;
  for (int i = 0; i < k; ++i) {
    Eigen::MatrixXcd row(K, m);
    for (int f = 0; f < K; ++f) row.row(f) = data.data[f].row(i);
    FitOptions row_options = options;
    if (static_cast<std::size_t>(i) < options.row_initial_poles.size() &&
        static_cast<int>(options.row_initial_poles[i].size()) == orders[i])
      row_options.initial_poles = options.row_initial_poles[i];
    row_options.row_initial_poles.clear();
    try {
      out.rows.push_back(fit_row(data.omega, row, weight, orders[i], row_options));
    } catch (const InputError& e) {
      throw InputError("fit_mimo row " + std::to_string(i + 1) + ": " + e.what());
    }
    const RowFit& r = out.rows.back();
    ntot += orders[i];
    werr2 += r.weighted_rms_error * r.weighted_rms_error * r.fitted_points * m;
    if (r.relative_error > 0) den2 += std::pow(r.weighted_rms_error / r.relative_error, 2) * r.fitted_points * m;
  }
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(ntot, ntot), B(ntot, m), C = Eigen::MatrixXd::Zero(k, ntot), D(k, m);
  int off = 0, npts = 0;
  for (int i = 0; i < k; ++i) {
    const StateSpace& g = out.rows[i].model;
    const int n = g.states();
    A.block(off, off, n, n) = g.A;
    B.middleRows(off, n) = g.B;
    C.block(i, off, 1, n) = g.C;
    D.row(i) = g.D;
    off += n;
    npts += out.rows[i].fitted_points;
  }
  out.model = StateSpace(A, B, C, D);
  out.weighted_rms_error = std::sqrt(werr2 / (static_cast<double>(npts) * m));
  out.relative_error = den2 > 0 ? std::sqrt(werr2 / den2) : 0.0;
  return out;
}

RowFit fit_siso(const std::vector<double>& omega, const std::vector<std::complex<double>>& data,
                const std::vector<double>& weight, int order, double omega_lo, double omega_hi, FitOptions options) {
  require(omega_lo < omega_hi, "fit_siso: interval [" + num(omega_lo) + ", " + num(omega_hi) + "] is empty");
  require(data.size() == omega.size(), "fit_siso: " + std::to_string(data.size()) + " data values for " +
                                           std::to_string(omega.size()) + " frequencies");
  options.omega_min = omega_lo;
  options.omega_max = omega_hi;
  Eigen::MatrixXcd F(static_cast<int>(data.size()), 1);
  for (std::size_t k = 0; k < data.size(); ++k) F(static_cast<int>(k), 0) = data[k];
  return fit_row(omega, F, weight, order, options);
}

std::vector<double> magnitude_weight(const StateSpace& w, const std::vector<double>& omega) {
  require(w.inputs() == 1 && w.outputs() == 1, "magnitude_weight: weight model must be 1x1, is " +
                                                   std::to_string(w.outputs()) + "x" + std::to_string(w.inputs()));
  std::vector<double> v;
  v.reserve(omega.size());
  for (double x : omega) v.push_back(std::abs(w.eval({0.0, x})(0, 0)));
  return v;
}

}  // namespace hinflow::control
