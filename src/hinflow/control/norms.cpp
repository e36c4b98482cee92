#include "hinflow/control/norms.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "hinflow/control/interconnect.hpp"
#include "hinflow/control/lyapunov.hpp"
#include "hinflow/control/slicot.hpp"
#include "hinflow/io/error.hpp"

namespace hinflow::control {
namespace {
using Eigen::MatrixXd;
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

HinfNormResult hinf_norm(const StateSpace& g, const HinfNormOptions& options) {
  HinfNormResult r;
  const double abscissa = spectral_abscissa(g);
  r.stable = abscissa < 0.0;
  if (g.inputs() == 0 || g.outputs() == 0) return r;
  const auto s = slicot::ab13dd(g, options.tolerance, options.peak_frequency_guess);
  if (s.info != 0) {
    // INFO = 1 cannot occur (E = I). A pole on the imaginary axis makes the norm
    // infinite; AB13DD then may report non-convergence.
    const double scale = std::max(1.0, g.A.lpNorm<Eigen::Infinity>());
    if (g.states() > 0 && std::abs(abscissa) <= 1e-12 * scale) {
      r.norm = kInf;
      return r;
    }
    throw std::runtime_error("hinf_norm: SLICOT AB13DD failed, INFO = " + std::to_string(s.info));
  }
  r.norm = s.gpeak;
  r.peak_frequency = s.fpeak;
  return r;
}

double sigma_max(const StateSpace& g, double omega) {
  const Eigen::MatrixXcd G = g.eval({0.0, omega});
  if (G.size() == 0) return 0.0;
  Eigen::JacobiSVD<Eigen::MatrixXcd> svd(G);
  return svd.singularValues()(0);
}

BisectionNormResult linf_norm_bisection(const StateSpace& g, double rel_tol) {
  BisectionNormResult r;
  const int n = g.states(), m = g.inputs(), p = g.outputs();
  if (m == 0 || p == 0) return r;
  // Initial lower bound from evaluations at 0, infinity and the pole magnitudes.
  double lo = 0.0, wlo = 0.0;
  auto probe = [&](double w) {
    const double s = sigma_max(g, w);
    if (s > lo) {
      lo = s;
      wlo = w;
    }
  };
  {
    Eigen::JacobiSVD<MatrixXd> svd(g.D);
    lo = svd.singularValues()(0);
    wlo = kInf;
  }
  probe(0.0);
  const auto ps = poles(g);
  for (Eigen::Index i = 0; i < ps.size(); ++i) probe(std::abs(ps[i]));
  if (n == 0) {
    r.norm = lo;
    r.peak_frequency = wlo;
    return r;
  }
  const MatrixXd DtD = g.D.transpose() * g.D, DDt = g.D * g.D.transpose();
  // Boyd–Balakrishnan iteration: for gamma > sigma_max(D) the Hamiltonian H(gamma) has
  // an imaginary eigenvalue j w iff gamma is a singular value of G(j w). At
  // gamma = lo (1 + rel_tol) the crossing frequencies are collected; the gain at them
  // and at the midpoints between consecutive ones is evaluated, and lo becomes the
  // largest value found (always an attained gain). No improvement: the norm is below
  // lo (1 + rel_tol).
  auto crossings = [&](double gamma) {
    const MatrixXd R = DtD - gamma * gamma * MatrixXd::Identity(m, m);
    const MatrixXd S = DDt - gamma * gamma * MatrixXd::Identity(p, p);
    const Eigen::PartialPivLU<MatrixXd> Rl(R), Sl(S);
    MatrixXd H(2 * n, 2 * n);
    H.topLeftCorner(n, n) = g.A - g.B * Rl.solve(g.D.transpose() * g.C);
    H.topRightCorner(n, n) = -gamma * g.B * Rl.solve(g.B.transpose());
    H.bottomLeftCorner(n, n) = gamma * g.C.transpose() * Sl.solve(g.C);
    H.bottomRightCorner(n, n) = -g.A.transpose() + g.C.transpose() * g.D * Rl.solve(g.B.transpose());
    Eigen::EigenSolver<MatrixXd> es(H, false);
    const double hn = H.lpNorm<Eigen::Infinity>() + 1.0;
    std::vector<double> w;
    for (Eigen::Index i = 0; i < es.eigenvalues().size(); ++i) {
      const auto lam = es.eigenvalues()[i];
      if (std::abs(lam.real()) <= 1e-7 * hn && lam.imag() >= 0.0) w.push_back(lam.imag());
    }
    std::sort(w.begin(), w.end());
    return w;
  };
  for (int k = 0; k < 100; ++k) {
    ++r.iterations;
    const double gamma = lo * (1.0 + rel_tol);
    const std::vector<double> w = crossings(gamma);
    double best = lo, wbest = wlo;
    auto try_at = [&](double om) {
      const double s = sigma_max(g, om);
      if (s > best) {
        best = s;
        wbest = om;
      }
    };
    for (std::size_t i = 0; i < w.size(); ++i) {
      try_at(w[i]);
      if (i + 1 < w.size()) try_at(0.5 * (w[i] + w[i + 1]));
    }
    if (!w.empty()) try_at(0.5 * w[0]);
    const bool progress = best > gamma;
    if (best > lo) {
      lo = best;
      wlo = wbest;
    }
    if (!progress) break;
  }
  r.norm = lo;
  r.peak_frequency = wlo;
  return r;
}

double h2_norm(const StateSpace& g) {
  const int n = g.states();
  if (g.D.size() > 0 && g.D.lpNorm<Eigen::Infinity>() != 0.0) throw InputError("h2_norm: D != 0, the H2 norm is infinite");
  if (n == 0) return 0.0;
  if (!is_stable(g)) throw InputError("h2_norm: the system is unstable, the H2 norm is infinite");
  const MatrixXd P = controllability_gramian(g.A, g.B);
  return std::sqrt(std::max(0.0, (g.C * P * g.C.transpose()).trace()));
}

double closed_loop_hinf_norm(const StateSpace& p, const StateSpace& k, int nmeas, int ncon, double margin,
                        double* peak_frequency) {
  const StateSpace cl = lft(p, k, nmeas, ncon);
  if (!is_stable(cl, margin)) return std::numeric_limits<double>::infinity();
  const auto n = hinf_norm(cl);
  if (peak_frequency) *peak_frequency = n.peak_frequency;
  return n.norm;
}

}  // namespace hinflow::control
