#include "hinflow/control/hinf.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <string>

#include "hinflow/control/interconnect.hpp"
#include "hinflow/control/norms.hpp"
#include "hinflow/control/slicot.hpp"
#include "hinflow/io/error.hpp"

namespace hinflow::control {
namespace {
using Eigen::MatrixXd;

std::string fmt_g(double v) { return number_text(v, 6); }

double sv_min(const MatrixXd& m) {
  Eigen::JacobiSVD<MatrixXd> svd(m);
  const auto& s = svd.singularValues();
  return s.size() ? s(s.size() - 1) : 0.0;
}
double sv_max(const MatrixXd& m) {
  if (m.size() == 0) return 0.0;
  Eigen::JacobiSVD<MatrixXd> svd(m);
  return svd.singularValues()(0);
}

void check_sizes(const StateSpace& p, int nmeas, int ncon) {
  const int m1 = p.inputs() - ncon, p1 = p.outputs() - nmeas;
  require(ncon >= 1 && nmeas >= 1, "hinf_synthesis: nmeas and ncon must be >= 1 (got nmeas=" +
                                       std::to_string(nmeas) + ", ncon=" + std::to_string(ncon) + ")");
  require(m1 >= 1 && p1 >= 1, "hinf_synthesis: the plant needs at least one exogenous input and one error output "
                              "besides ncon controls and nmeas measurements (plant is " +
                                  std::to_string(p.outputs()) + "x" + std::to_string(p.inputs()) + ")");
  require(ncon <= p1, "hinf_synthesis: D12 does not have full column rank (ncon=" + std::to_string(ncon) +
                          " > number of error outputs " + std::to_string(p1) + ")");
  require(nmeas <= m1, "hinf_synthesis: D21 does not have full row rank (nmeas=" + std::to_string(nmeas) +
                           " > number of exogenous inputs " + std::to_string(m1) + ")");
  require(p.states() >= 1, "hinf_synthesis: the plant has no states");
}

struct Plant {
  MatrixXd A, B1, B2, C1, C2, D11, D12, D21, D22;
  Plant(const StateSpace& p, int nmeas, int ncon) {
    const int m1 = p.inputs() - ncon, p1 = p.outputs() - nmeas;
    A = p.A;
    B1 = p.B.leftCols(m1);
    B2 = p.B.rightCols(ncon);
    C1 = p.C.topRows(p1);
    C2 = p.C.bottomRows(nmeas);
    D11 = p.D.topLeftCorner(p1, m1);
    D12 = p.D.topRightCorner(p1, ncon);
    D21 = p.D.bottomLeftCorner(nmeas, m1);
    D22 = p.D.bottomRightCorner(nmeas, ncon);
  }
};

// (ii): ||F_l(P, K)||_inf by AB13DD; clears `feasible` when the bound fails.
void verify_norm(HinfAttempt& a, const HinfOptions& o, int* norm_evals, double fpeak_guess) {
  const double gamma = a.gamma;
  HinfNormOptions no;
  no.tolerance = o.norm_tolerance;
  no.peak_frequency_guess = fpeak_guess;
  HinfNormResult nr;
  try {
    nr = hinf_norm(a.closed_loop, no);
  } catch (const std::runtime_error& e) {
    a.reason = std::string("closed-loop norm not computable: ") + e.what();
    a.feasible = false;
    return;
  }
  if (norm_evals) ++*norm_evals;
  a.closed_loop_norm = nr.norm;
  a.peak_frequency = nr.peak_frequency;
  // AB13DD returns an attained gain g with true norm <= g (1 + 2 tol).
  if (!(nr.norm * (1.0 + 2.0 * o.norm_tolerance) <= gamma * (1.0 + o.norm_slack))) {
    a.reason = "closed-loop norm " + fmt_g(nr.norm) + " exceeds gamma " + fmt_g(gamma);
    a.feasible = false;
    return;
  }
  a.norm_verified = true;
}

// One gamma: SB10FD, then (i) and, when check_norm, (ii). Rejections are returned;
// SB10FD's assumption codes are user errors.
HinfAttempt attempt(const StateSpace& p, const StateSpace& p_scaled, int nmeas, int ncon, double gamma,
                    const HinfOptions& o, int* norm_evals, double fpeak_guess, bool check_norm) {
  HinfAttempt a;
  a.gamma = gamma;
  const auto s = slicot::sb10fd(p_scaled, nmeas, ncon, gamma, 0.0);
  a.sb10fd_info = s.info;
  a.rcond = s.rcond;
  switch (s.info) {
    case 0:
      break;
    case 1:
      throw InputError("hinf_synthesis: (A, B2, C1, D12) has a zero on the imaginary axis (SB10FD INFO=1)");
    case 2:
      throw InputError("hinf_synthesis: (A, B1, C2, D21) has a zero on the imaginary axis (SB10FD INFO=2)");
    case 3:
      throw InputError("hinf_synthesis: D12 does not have full column rank (SB10FD INFO=3)");
    case 4:
      throw InputError("hinf_synthesis: D21 does not have full row rank (SB10FD INFO=4)");
    case 6:
      a.reason = "SB10FD: controller not admissible (gamma too small)";
      return a;
    case 7:
      a.reason = "SB10FD: X-Riccati equation not solved (gamma too small or ill-conditioned)";
      return a;
    case 8:
      a.reason = "SB10FD: Y-Riccati equation not solved (gamma too small or ill-conditioned)";
      return a;
    default:
      a.reason = "SB10FD: INFO=" + std::to_string(s.info);
      return a;
  }
  a.controller = s.controller;
  try {
    a.closed_loop = lft(p, a.controller, nmeas, ncon);
  } catch (const InputError&) {
    a.reason = "closed loop ill-posed (I - D22*DK singular)";
    return a;
  }
  // Strict stability, pole by pole relative to the pole's own magnitude:
  // Re(lambda) < -margin * max(1, |lambda|). A global scale (||A_cl|| or the spectral
  // radius) would let the very fast controller poles that appear near the optimum
  // swamp a genuinely stable slow pole, such as a weight pole at -1e-3.
  const Eigen::VectorXcd cl_poles = poles(a.closed_loop);
  bool strictly_stable = true;
  a.closed_loop_abscissa = -std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < cl_poles.size(); ++i) {
    const std::complex<double> lam = cl_poles[i];
    a.closed_loop_abscissa = std::max(a.closed_loop_abscissa, lam.real());
    if (!(lam.real() < -o.stability_margin * std::max(1.0, std::abs(lam)))) strictly_stable = false;
  }
  if (!strictly_stable) {
    a.reason = "closed loop not stable (max Re(pole) = " + fmt_g(a.closed_loop_abscissa) + ")";
    return a;
  }
  a.feasible = true;
  if (check_norm) verify_norm(a, o, norm_evals, fpeak_guess);
  return a;
}

StateSpace scaled_plant(const StateSpace& p, const HinfOptions& o) { return o.balance ? slicot::tb01id(p) : p; }

}  // namespace

void check_hinf_assumptions(const StateSpace& p, int nmeas, int ncon, const HinfOptions& o) {
  check_sizes(p, nmeas, ncon);
  const Plant q(p, nmeas, ncon);
  const double tol = o.rank_tolerance;
  if (sv_min(q.D12) <= tol * std::max(1.0, sv_max(q.D12)))
    throw InputError("hinf_synthesis: D12 does not have full column rank (sigma_min = " + fmt_g(sv_min(q.D12)) + ")");
  if (sv_min(q.D21.transpose()) <= tol * std::max(1.0, sv_max(q.D21)))
    throw InputError("hinf_synthesis: D21 does not have full row rank (sigma_min = " +
                     fmt_g(sv_min(q.D21.transpose())) + ")");
  if (!is_stabilizable(q.A, q.B2)) throw InputError("hinf_synthesis: (A, B2) is not stabilisable");
  if (!is_detectable(q.C2, q.A)) throw InputError("hinf_synthesis: (C2, A) is not detectable");
  // Zeros of [A - sI, B2; C1, D12] (D12 full column rank): with R = D12'D12,
  // u = -R^{-1} D12' C1 x, so s is a zero iff s is an unobservable eigenvalue of
  // (A - B2 R^{-1} D12' C1) seen through (I - D12 R^{-1} D12') C1. Dually for
  // [A - sI, B1; C2, D21].
  const double band_scale = std::max(1.0, q.A.lpNorm<1>());
  const double band = 1e-8 * band_scale;
  auto on_axis = [&](const Eigen::VectorXcd& modes) {
    for (Eigen::Index i = 0; i < modes.size(); ++i)
      if (std::abs(modes[i].real()) <= band) return true;
    return false;
  };
  {
    const MatrixXd R = q.D12.transpose() * q.D12;
    const Eigen::LLT<MatrixXd> Rl(R);
    const MatrixXd At = q.A - q.B2 * Rl.solve(q.D12.transpose() * q.C1);
    const MatrixXd Ct = q.C1 - q.D12 * Rl.solve(q.D12.transpose() * q.C1);
    if (on_axis(uncontrollable_modes(At.transpose(), Ct.transpose(), -band, 1e-10, band)))
      throw InputError("hinf_synthesis: (A, B2, C1, D12) has a zero on the imaginary axis");
  }
  {
    const MatrixXd S = q.D21 * q.D21.transpose();
    const Eigen::LLT<MatrixXd> Sl(S);
    const MatrixXd Ah = q.A - (Sl.solve(q.D21 * q.B1.transpose())).transpose() * q.C2;
    const MatrixXd Bh = q.B1 - (Sl.solve(q.D21 * q.B1.transpose())).transpose() * q.D21;
    if (on_axis(uncontrollable_modes(Ah, Bh, -band, 1e-10, band)))
      throw InputError("hinf_synthesis: (A, B1, C2, D21) has a zero on the imaginary axis");
  }
}

HinfAttempt hinf_controller(const StateSpace& p, int nmeas, int ncon, double gamma, const HinfOptions& o) {
  require(gamma > 0.0 && std::isfinite(gamma), "hinf_controller: gamma must be positive and finite");
  if (o.check_assumptions)
    check_hinf_assumptions(p, nmeas, ncon, o);
  else
    check_sizes(p, nmeas, ncon);
  return attempt(p, scaled_plant(p, o), nmeas, ncon, gamma, o, nullptr, -1.0, true);
}

HinfResult hinf_synthesis(const StateSpace& p, int nmeas, int ncon, const HinfOptions& o) {
  require(o.gamma_tolerance > 0.0 && o.gamma_tolerance < 1.0, "hinf_synthesis: gamma_tolerance must lie in (0, 1)");
  require(o.gamma_max > 0.0 && std::isfinite(o.gamma_max), "hinf_synthesis: gamma_max must be positive and finite");
  require(o.probe_fraction > 0.05 && o.probe_fraction < 0.95, "hinf_synthesis: probe_fraction must lie in (0.05, 0.95)");
  if (o.check_assumptions)
    check_hinf_assumptions(p, nmeas, ncon, o);
  else
    check_sizes(p, nmeas, ncon);
  const StateSpace ps = scaled_plant(p, o);
  HinfResult r;
  HinfAttempt best;
  int calls = 0;
  HinfAttempt verified;  // the best controller that passed BOTH checks
  double verified_hi = 0.0;
  auto guess = [&] { return verified.controller.inputs() ? verified.peak_frequency : -1.0; };
  auto run = [&](double gamma, bool check_norm) {
    ++calls;
    return attempt(p, ps, nmeas, ncon, gamma, o, &r.norm_evaluations, guess(), check_norm);
  };
  double lo = 0.0, hi = 0.0;
  // Upper end: a verified controller.
  const double g0 = o.gamma_initial > 0.0 ? std::min(o.gamma_initial, o.gamma_max) : o.gamma_max;
  HinfAttempt a = run(g0, true);
  if (!a.feasible && g0 < o.gamma_max) {
    lo = g0;
    a = run(o.gamma_max, true);
  }
  if (!a.feasible)
    throw NumericalError("hinf_synthesis: no stabilising controller for any gamma <= gamma_max = " + fmt_g(o.gamma_max) +
                     " (" + a.reason + ")");
  auto accept = [&](HinfAttempt&& t) {
    hi = o.use_norm_bound && t.norm_verified ? std::min(t.gamma, std::max(t.closed_loop_norm, 0.0)) : t.gamma;
    best = std::move(t);
    if (best.norm_verified) {
      verified = best;
      verified_hi = hi;
    }
  };
  accept(std::move(a));
  const bool each = !o.defer_norm_check;
  // A controller that failed only (ii) still gives a stable closed loop of norm N:
  // it is a verified design at the level N (1 + 2 norm_tolerance) > its gamma. Keep it
  // when that improves the upper end (the rejected gamma raises the lower end).
  auto salvage = [&](HinfAttempt& t) {
    const double level = t.closed_loop_norm * (1.0 + 2.0 * o.norm_tolerance);
    if (t.feasible || !(t.closed_loop_norm > 0.0) || !std::isfinite(level) || !(level < hi)) return false;
    t.gamma = level;
    t.feasible = true;
    t.norm_verified = true;
    t.reason.clear();
    accept(std::move(t));
    if (hi <= lo) lo = hi / (1.0 + 4.0 * o.gamma_tolerance);
    return true;
  };
  for (int round = 0; round < 8; ++round) {
    // Lower end: step down by a factor of 4 until a gamma is rejected.
    while (lo <= 0.0 && calls < o.max_iterations) {
      if (hi <= std::numeric_limits<double>::min()) break;  // the optimum is 0
      const double g = hi / 4.0;
      HinfAttempt t = run(g, each);
      if (t.feasible) {
        accept(std::move(t));
      } else {
        lo = g;
        salvage(t);
      }
    }
    // Geometric bisection on (lo, hi].
    while (lo > 0.0 && hi / lo - 1.0 > o.gamma_tolerance && calls < o.max_iterations) {
      const double g = lo * std::pow(hi / lo, o.probe_fraction);
      HinfAttempt t = run(g, each);
      if (t.feasible) {
        accept(std::move(t));
        if (hi <= lo) lo = hi / (1.0 + 4.0 * o.gamma_tolerance);  // lo was a numerical false negative
      } else {
        lo = g;
        salvage(t);
      }
    }
    if (best.norm_verified) break;
    // Deferred mode: verify the final candidate; on failure reject its gamma and
    // resume from the last fully verified controller.
    verify_norm(best, o, &r.norm_evaluations, guess());
    if (best.feasible) {
      accept(HinfAttempt(best));
      break;
    }
    lo = std::max(lo, best.gamma);
    HinfAttempt failed = std::move(best);
    best = verified;
    hi = verified_hi;
    salvage(failed);
  }
  r.controller = best.controller;
  r.gamma = hi;
  r.gamma_lower = lo;
  r.closed_loop = best.closed_loop;
  r.closed_loop_norm = best.closed_loop_norm;
  r.peak_frequency = best.peak_frequency;
  r.closed_loop_abscissa = best.closed_loop_abscissa;
  r.closed_loop_stable = best.closed_loop_abscissa < 0.0;
  r.iterations = calls;
  r.rcond = best.rcond;
  return r;
}

}  // namespace hinflow::control
