// Fixed-order H-infinity refinement of a controller (refine_controller, fixed_order.hpp):
// minimise the closed-loop peak gain over all entries of (A_K, B_K, C_K, D_K), the order kept.
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <vector>

#include "hinflow/control/fixed_order.hpp"
#include "hinflow/control/interconnect.hpp"
#include "hinflow/control/norms.hpp"
#include "hinflow/io/error.hpp"
#include "hinflow/numerics/grid.hpp"

namespace hinflow::control {
namespace {

using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using Eigen::VectorXcd;
using Eigen::VectorXd;
using cd = std::complex<double>;

// P(jw) at any frequency in O(n^2 (n_in + n_out)): A reduced once to upper Hessenberg form
// H = Q' A Q, so that (jw I - H) X = Q' B is solved by one sweep of Givens-free elimination with
// pivoting between neighbouring rows (the subdiagonal is the only one to clear) and a back
// substitution. The peak search evaluates the plant at new frequencies every iteration; a dense
// complex LU at order 142 would cost about 50 times more.
class HessenbergResponse {
 public:
  explicit HessenbergResponse(const StateSpace& p) : n_(p.states()) {
    Eigen::HessenbergDecomposition<MatrixXd> hd(p.A);
    const MatrixXd Q = hd.matrixQ();
    H_ = hd.matrixH();
    B_ = Q.transpose() * p.B;
    C_ = p.C * Q;
    D_ = p.D;
  }
  MatrixXcd eval(double w) const {
    const int n = n_;
    MatrixXcd M = -H_.cast<cd>();
    M.diagonal().array() += cd(0.0, w);
    MatrixXcd X = B_.cast<cd>();
    for (int k = 0; k + 1 < n; ++k) {
      if (std::abs(M(k + 1, k)) > std::abs(M(k, k))) {
        M.row(k).tail(n - k).swap(M.row(k + 1).tail(n - k));
        X.row(k).swap(X.row(k + 1));
      }
      if (M(k + 1, k) == cd(0.0)) continue;
      const cd l = M(k + 1, k) / M(k, k);
      M.row(k + 1).tail(n - k) -= l * M.row(k).tail(n - k);
      X.row(k + 1) -= l * X.row(k);
    }
    for (int k = n - 1; k >= 0; --k) {
      if (k + 1 < n) X.row(k) -= M.row(k).tail(n - k - 1) * X.bottomRows(n - k - 1);
      X.row(k) /= M(k, k);
    }
    return C_.cast<cd>() * X + D_.cast<cd>();
  }

 private:
  int n_;
  MatrixXd H_, B_, C_, D_;
};

struct LoopPoint {
  double w = 0;
  MatrixXcd P11, P12, P21, P22;
};

struct Peak {
  double w = 0, sigma = 0;
  VectorXd grad;  // d sigma / d (scaled parameters)
  int plant = 0;  // which plant of the set (PlantSet)
};

double worst(const std::vector<Peak>& peaks) {
  double m = -std::numeric_limits<double>::infinity();
  for (const auto& q : peaks) m = std::max(m, q.sigma);
  return peaks.empty() ? std::numeric_limits<double>::infinity() : m;
}

// The controller's entries x = [vec A; vec B; vec C; vec D] (column-major), optimised as
// x = x0 + scale .* xi so that each block's entries are O(1) in xi.
class FixedOrderProblem {
 public:
  FixedOrderProblem(const StateSpace& p, int nmeas, int ncon, int order)
      : p_(p), response_(p), nmeas_(nmeas), ncon_(ncon), r_(order) {}

  int size() const { return r_ * r_ + r_ * nmeas_ + ncon_ * r_ + ncon_ * nmeas_; }

  void add_frequency(double w) {
    if (!(w > 0) || !std::isfinite(w)) return;
    auto it = std::lower_bound(grid_.begin(), grid_.end(), w, [](const LoopPoint& a, double v) { return a.w < v; });
    if (it != grid_.end() && std::abs(it->w - w) <= 1e-12 * w) return;
    grid_.insert(it, at(w));
  }

  void set_origin(const StateSpace& k) {
    x0_.resize(size());
    x0_ << Eigen::Map<const VectorXd>(k.A.data(), r_ * r_), Eigen::Map<const VectorXd>(k.B.data(), r_ * nmeas_),
        Eigen::Map<const VectorXd>(k.C.data(), ncon_ * r_), Eigen::Map<const VectorXd>(k.D.data(), ncon_ * nmeas_);
    scale_.resize(size());
    int o = 0;
    for (int n : {r_ * r_, r_ * nmeas_, ncon_ * r_, ncon_ * nmeas_}) {
      const double rms = n > 0 ? x0_.segment(o, n).norm() / std::sqrt(double(n)) : 0.0;
      scale_.segment(o, n).setConstant(rms > 0 ? rms : 1.0);
      o += n;
    }
  }

  StateSpace controller(const VectorXd& xi) const {
    const VectorXd x = x0_ + scale_.cwiseProduct(xi);
    int o = 0;
    auto take = [&](int rows, int cols) {
      MatrixXd m = Eigen::Map<const MatrixXd>(x.data() + o, rows, cols);
      o += rows * cols;
      return m;
    };
    MatrixXd A = take(r_, r_), B = take(r_, nmeas_), C = take(ncon_, r_), D = take(ncon_, nmeas_);
    return {A, B, C, D};
  }

  // Every local maximum of sigma_max over the grid within `fraction` of the largest (at most
  // max_peaks, the largest first), each refined by golden-section search in log w between its
  // grid neighbours, with the gradient of sigma_max there (a local maximum in w, so the
  // derivative at fixed w is the derivative of the peak). Empty for an unstable loop.
  std::vector<Peak> peaks(const VectorXd& xi, double fraction, int max_peaks, int max_flat) const {
    std::vector<Peak> out;
    if (!xi.allFinite()) return out;
    const StateSpace k = controller(xi);
    if (!is_stable(lft(p_, k, nmeas_, ncon_))) return out;
    const int N = static_cast<int>(grid_.size());
    std::vector<double> s(static_cast<std::size_t>(N));
    for (int q = 0; q < N; ++q) {
      s[q] = sigma(grid_[q], k, nullptr);
      if (!std::isfinite(s[q])) return out;
    }
    const double top = *std::max_element(s.begin(), s.end());
    std::vector<int> local;
    for (int q = 0; q < N; ++q)
      if (s[q] >= (1 - fraction) * top && (q == 0 || s[q - 1] <= s[q]) && (q + 1 == N || s[q + 1] <= s[q]))
        local.push_back(q);
    std::sort(local.begin(), local.end(), [&](int a, int b) { return s[a] > s[b]; });
    if (static_cast<int>(local.size()) > max_peaks) local.resize(static_cast<std::size_t>(max_peaks));
    const double golden = 0.5 * (std::sqrt(5.0) - 1);
    for (int q : local) {
      double lo = std::log(grid_[std::max(0, q - 1)].w), hi = std::log(grid_[std::min(N - 1, q + 1)].w);
      double a = hi - golden * (hi - lo), b = lo + golden * (hi - lo);
      double fa = sigma(at(std::exp(a)), k, nullptr), fb = sigma(at(std::exp(b)), k, nullptr);
      for (int it = 0; it < 16; ++it) {  // bracket shrinks to 0.618^16 = 5e-4 of two grid steps
        if (fa > fb) {
          hi = b, b = a, fb = fa, a = hi - golden * (hi - lo);
          fa = sigma(at(std::exp(a)), k, nullptr);
        } else {
          lo = a, a = b, fa = fb, b = lo + golden * (hi - lo);
          fb = sigma(at(std::exp(b)), k, nullptr);
        }
      }
      if (s[q] > std::max(fa, fb)) {  // the grid point itself is the peak
        out.push_back(linearised(grid_[q], k));
      } else {
        out.push_back(linearised(at(fa > fb ? std::exp(a) : std::exp(b)), k));
      }
    }
    // Where the gain is flat (an H-infinity optimal loop is all-pass over wide bands) the near-top
    // set is a whole band, not a few peaks: grid points of that set that are no local maxima
    // enter as well (at most max_flat, evenly spread), each linearised at its own frequency.
    std::vector<int> flat;
    for (int q = 0; q < N; ++q)
      if (s[q] >= (1 - fraction) * top && std::find(local.begin(), local.end(), q) == local.end()) flat.push_back(q);
    const int nflat = static_cast<int>(flat.size());
    for (int i = 0; i < std::min(nflat, max_flat); ++i)
      out.push_back(linearised(grid_[flat[static_cast<std::size_t>(nflat <= max_flat ? i : (i * (nflat - 1)) / (max_flat - 1))]], k));
    return out;
  }

  // sigma_max and gradients at the given (fixed) frequencies
  void at_frequencies(const VectorXd& xi, std::vector<Peak>& peaks) const {
    const StateSpace k = controller(xi);
    for (auto& pk : peaks) pk = linearised(at(pk.w), k);
  }

  // Gauss-Newton metric of the closed loop in the scaled parameters: F = mean_q Re(J_q^H J_q),
  // J_q = d vec T(j w_q) / d xi over the grid. With X = R B_K W, Y = V C_K R (R = (jw - A_K)^-1,
  // V, W the loop factors below), the blocks of J are Kronecker products:
  //   A: X^T (x) Y,  B: W^T (x) Y,  C: X^T (x) V,  D: W^T (x) V,
  // so F_ab = Re((L_a^H L_b) (x) (R_a^H R_b)) costs O(size^2) per frequency.
  MatrixXd metric(const VectorXd& xi) const {
    const StateSpace k = controller(xi);
    const int n = size(), r = r_, ny = nmeas_, nu = ncon_;
    MatrixXd F = MatrixXd::Zero(n, n);
    for (const auto& g : grid_) {
      Eigen::PartialPivLU<MatrixXcd> lu(cd(0.0, g.w) * MatrixXcd::Identity(r, r) - k.A.cast<cd>());
      const MatrixXcd RB = lu.solve(k.B.cast<cd>());
      const MatrixXcd CR = k.C.cast<cd>() * lu.inverse();
      const MatrixXcd K = k.C.cast<cd>() * RB + k.D.cast<cd>();
      const MatrixXcd W = (MatrixXcd::Identity(ny, ny) - g.P22 * K).inverse() * g.P21;   // ny x nw
      const MatrixXcd V = g.P12 * (MatrixXcd::Identity(nu, nu) - K * g.P22).inverse();   // nz x nu
      const MatrixXcd Lx = (RB * W).transpose(), Lw = W.transpose();                    // nw x r, nw x ny
      const MatrixXcd Ry = V * CR, Rv = V;                                               // nz x r, nz x nu
      const MatrixXcd* L[4] = {&Lx, &Lw, &Lx, &Lw};
      const MatrixXcd* R[4] = {&Ry, &Ry, &Rv, &Rv};
      int oa = 0;
      for (int a = 0; a < 4; ++a) {
        int ob = 0;
        for (int b = 0; b < 4; ++b) {
          const MatrixXcd l = L[a]->adjoint() * *L[b], rr = R[a]->adjoint() * *R[b];
          for (int j = 0; j < l.cols(); ++j)
            for (int i = 0; i < l.rows(); ++i)
              F.block(oa + i * rr.rows(), ob + j * rr.cols(), rr.rows(), rr.cols()) += (l(i, j) * rr).real();
          ob += static_cast<int>(L[b]->cols() * R[b]->cols());
        }
        oa += static_cast<int>(L[a]->cols() * R[a]->cols());
      }
    }
    F /= static_cast<double>(grid_.size());
    return scale_.asDiagonal() * F * scale_.asDiagonal();
  }

 private:
  LoopPoint at(double w) const {
    const int nw = p_.inputs() - ncon_, nz = p_.outputs() - nmeas_;
    const MatrixXcd G = response_.eval(w);
    return {w, G.topLeftCorner(nz, nw), G.topRightCorner(nz, ncon_), G.bottomLeftCorner(nmeas_, nw),
            G.bottomRightCorner(nmeas_, ncon_)};
  }

  // sigma_max at one point with its gradient in the scaled parameters
  Peak linearised(const LoopPoint& g, const StateSpace& k) const {
    Peak pk;
    pk.w = g.w;
    pk.sigma = sigma(g, k, &pk.grad);
    pk.grad = pk.grad.cwiseProduct(scale_);
    return pk;
  }

  // sigma_max(T(jw)) and its gradient in the raw parameters: with T = P11 + V K W + O(dK^2)
  // (V = P12 (I - K P22)^-1, W = (I - P22 K)^-1 P21) and the top singular pair (u, v),
  // d sigma = Re(u^H V dK W v) = Re(a^H dK b), a = V^H u, b = W v; dK = C R dA R B + C R dB + dC R B + dD.
  double sigma(const LoopPoint& g, const StateSpace& k, VectorXd* grad) const {
    const int r = r_, ny = nmeas_, nu = ncon_;
    Eigen::PartialPivLU<MatrixXcd> lu(cd(0.0, g.w) * MatrixXcd::Identity(r, r) - k.A.cast<cd>());
    const MatrixXcd K = k.C.cast<cd>() * lu.solve(k.B.cast<cd>()) + k.D.cast<cd>();
    const MatrixXcd S = (MatrixXcd::Identity(ny, ny) - g.P22 * K).inverse();
    const MatrixXcd T = g.P11 + g.P12 * K * S * g.P21;
    Eigen::JacobiSVD<MatrixXcd> svd(T, grad ? (Eigen::ComputeThinU | Eigen::ComputeThinV) : 0);
    if (grad) {
      const MatrixXcd V = g.P12 * (MatrixXcd::Identity(nu, nu) - K * g.P22).inverse();
      const VectorXcd a = V.adjoint() * svd.matrixU().col(0);
      const VectorXcd b = S * g.P21 * svd.matrixV().col(0);
      const VectorXcd x = lu.solve(k.B.cast<cd>() * b);                      // R B b
      const VectorXcd y = lu.adjoint().solve(k.C.cast<cd>().adjoint() * a);  // R^H C^H a
      const MatrixXd gA = (y.conjugate() * x.transpose()).real(), gB = (y.conjugate() * b.transpose()).real(),
                     gC = (a.conjugate() * x.transpose()).real(), gD = (a.conjugate() * b.transpose()).real();
      grad->resize(size());
      *grad << Eigen::Map<const VectorXd>(gA.data(), r * r), Eigen::Map<const VectorXd>(gB.data(), r * ny),
          Eigen::Map<const VectorXd>(gC.data(), nu * r), Eigen::Map<const VectorXd>(gD.data(), nu * ny);
    }
    return svd.singularValues()(0);
  }

  const StateSpace& p_;
  HessenbergResponse response_;
  int nmeas_, ncon_, r_;
  std::vector<LoopPoint> grid_;
  VectorXd x0_, scale_;
};

// The multi-model problem: one FixedOrderProblem per plant, all on the same controller
// parameters (the same origin and scaling). The objective is the worst closed-loop peak over the
// plants, so its active set is the union of every plant's near-top peaks, taken relative to the
// worst plant's peak; the metric is the mean of the plants' Gauss-Newton metrics. With one plant
// every call is that plant's own, unchanged.
class PlantSet {
 public:
  PlantSet(const std::vector<StateSpace>& plants, int nmeas, int ncon, int order) {
    problems_.reserve(plants.size());
    for (const auto& p : plants) problems_.emplace_back(p, nmeas, ncon, order);
  }
  int size() const { return problems_.front().size(); }
  void add_frequency(double w) {
    for (auto& q : problems_) q.add_frequency(w);
  }
  void set_origin(const StateSpace& k) {
    for (auto& q : problems_) q.set_origin(k);
  }
  StateSpace controller(const VectorXd& xi) const { return problems_.front().controller(xi); }
  // Empty when the controller fails to stabilise any one of the plants.
  std::vector<Peak> peaks(const VectorXd& xi, double fraction, int max_peaks, int max_flat) const {
    if (problems_.size() == 1) return problems_.front().peaks(xi, fraction, max_peaks, max_flat);
    std::vector<Peak> all;
    for (std::size_t i = 0; i < problems_.size(); ++i) {
      std::vector<Peak> pk = problems_[i].peaks(xi, fraction, max_peaks, max_flat);
      if (pk.empty()) return {};
      for (auto& q : pk) q.plant = static_cast<int>(i), all.push_back(std::move(q));
    }
    const double top = worst(all);
    std::vector<Peak> out;
    for (auto& q : all)
      if (q.sigma >= (1 - fraction) * top) out.push_back(std::move(q));
    return out;
  }
  void at_frequencies(const VectorXd& xi, std::vector<Peak>& peaks) const {
    if (problems_.size() == 1) return problems_.front().at_frequencies(xi, peaks);
    for (std::size_t i = 0; i < problems_.size(); ++i) {
      std::vector<Peak> mine;
      for (const auto& q : peaks)
        if (q.plant == static_cast<int>(i)) mine.push_back(q);
      if (mine.empty()) continue;
      problems_[i].at_frequencies(xi, mine);
      std::size_t j = 0;
      for (auto& q : peaks)
        if (q.plant == static_cast<int>(i)) q = mine[j++], q.plant = static_cast<int>(i);
    }
  }
  MatrixXd metric(const VectorXd& xi) const {
    if (problems_.size() == 1) return problems_.front().metric(xi);
    MatrixXd F = problems_.front().metric(xi);
    for (std::size_t i = 1; i < problems_.size(); ++i) F += problems_[i].metric(xi);
    return F / static_cast<double>(problems_.size());
  }

 private:
  std::vector<FixedOrderProblem> problems_;
};

// argmin over the unit simplex of 0.5 l' Q l - c' l (Q symmetric positive semidefinite, m small;
// the dual of the minimax step). Primal active-set method: on the support F solve the KKT system
// [Q_FF 1; 1' 0] [l_F; mu] = [c_F; 1]; a negative component ends a step at the boundary and leaves
// F, a negative multiplier nu_j = (Q l - c)_j + mu outside F brings j in. Exact in finitely many
// steps (a ridge of 1e-12 max Q_ii keeps near-duplicate peaks from making the KKT matrix singular).
VectorXd simplex_qp(const MatrixXd& Q0, const VectorXd& c) {
  const int m = static_cast<int>(c.size());
  const MatrixXd Q = Q0 + 1e-12 * std::max(1e-300, Q0.diagonal().maxCoeff()) * MatrixXd::Identity(m, m);
  VectorXd l = VectorXd::Zero(m);
  int i0 = 0;
  (0.5 * Q.diagonal() - c).minCoeff(&i0);
  l[i0] = 1;
  if (m == 1) return l;
  std::vector<int> F{i0};
  const double tol = 1e-13 * (1 + c.cwiseAbs().maxCoeff() + Q.diagonal().maxCoeff());
  for (int it = 0; it < 20 * m; ++it) {
    const int k = static_cast<int>(F.size());
    MatrixXd K = MatrixXd::Zero(k + 1, k + 1);
    VectorXd rhs(k + 1);
    for (int a = 0; a < k; ++a) {
      for (int b = 0; b < k; ++b) K(a, b) = Q(F[a], F[b]);
      K(a, k) = K(k, a) = 1;
      rhs[a] = c[F[a]];
    }
    rhs[k] = 1;
    const VectorXd sol = K.fullPivLu().solve(rhs);
    if (sol.head(k).minCoeff() >= 0) {
      for (int a = 0; a < k; ++a) l[F[a]] = sol[a];
      const VectorXd nu = (Q * l - c).array() + sol[k];
      int j = -1;
      double worst_nu = -tol;
      for (int q = 0; q < m; ++q)
        if (std::find(F.begin(), F.end(), q) == F.end() && nu[q] < worst_nu) worst_nu = nu[q], j = q;
      if (j < 0) return l;  // KKT holds
      F.push_back(j);
    } else {  // step towards the subspace minimiser until a component reaches zero
      double alpha = 1;
      for (int a = 0; a < k; ++a)
        if (sol[a] < l[F[a]]) alpha = std::min(alpha, l[F[a]] / (l[F[a]] - sol[a]));
      for (int a = 0; a < k; ++a) l[F[a]] += alpha * (sol[a] - l[F[a]]);
      std::vector<int> keep;
      for (int q : F)
        if (l[q] > 1e-15) keep.push_back(q);
        else l[q] = 0;
      F = keep.empty() ? std::vector<int>{i0} : keep;
    }
  }
  return l;
}

// The worst verified closed-loop norm (AB13DD) over the plants, each plant's in `each`, and the
// peak frequency of the worst one in *wpk; infinite as soon as one loop is unstable.
double verified_worst(const std::vector<StateSpace>& plants, int nmeas, int ncon, const StateSpace& k,
                      std::vector<double>& each, double* wpk) {
  each.assign(plants.size(), 0.0);
  double top = -1;
  for (std::size_t i = 0; i < plants.size(); ++i) {
    double w = *wpk;  // kept where the loop is unstable (no peak)
    each[i] = closed_loop_hinf_norm(plants[i], k, nmeas, ncon, kStabilityMargin, &w);
    if (!(each[i] <= top)) top = each[i], *wpk = w;
  }
  return top;
}

}  // namespace

MultiRefineResult refine_controller(const std::vector<StateSpace>& plants, int nmeas, int ncon, const StateSpace& k0,
                                    const RefineOptions& o) {
  require(!plants.empty(), "refine_controller: no plant given");
  require(k0.inputs() == nmeas && k0.outputs() == ncon, "refine_controller: controller size does not match the plant");
  for (const auto& p : plants)
    require(p.inputs() > ncon && p.outputs() > nmeas,
            "refine_controller: a plant has no performance channels beside its nmeas, ncon");
  require(o.rounds >= 1 && o.iterations >= 1 && o.grid_points >= 2 && o.omega_lo > 0 && o.omega_hi > o.omega_lo &&
              o.active_fraction > 0 && o.active_fraction < 1 && o.metric_floor > 0,
          "refine_controller: invalid options");
  MultiRefineResult res;
  double wpk = -1;
  res.worst_start = verified_worst(plants, nmeas, ncon, k0, res.gamma_start, &wpk);
  require(std::isfinite(res.worst_start),
          "refine_controller: the starting controller does not stabilise every plant of the set");
  res.controller = k0;
  res.worst = res.worst_start;
  res.gamma = res.gamma_start;
  PlantSet prob(plants, nmeas, ncon, k0.states());
  for (double w : numerics::log_grid(o.omega_lo, o.omega_hi, o.grid_points)) prob.add_frequency(w);
  for (double w : o.extra_omega) prob.add_frequency(w);
  const int n = prob.size();
  const int max_peaks = 24, max_flat = 40;
  const long total = static_cast<long>(o.rounds) * o.iterations;
  auto report = [&](long done) {
    if (o.progress) o.progress(std::min(done, total), total);
  };
  for (int round = 0; round < o.rounds; ++round) {
    const long round_start = static_cast<long>(round) * o.iterations;
    // a peak the grid missed (at DC or beyond the grid's ends: points further out)
    if (std::isfinite(wpk) && wpk >= o.omega_lo)
      for (double f : {0.995, 1.0, 1.005}) prob.add_frequency(wpk * f);
    else if (std::isfinite(wpk))
      for (double f : {1e-2, 1e-4}) prob.add_frequency(std::max(wpk, o.omega_lo * f));
    else
      for (double f : {1e2, 1e4}) prob.add_frequency(o.omega_hi * f);
    // each round starts afresh at the best verified controller: new scaling, new metric
    prob.set_origin(res.controller);
    VectorXd xi = VectorXd::Zero(n);
    std::vector<Peak> pk = prob.peaks(xi, o.active_fraction, max_peaks, max_flat);
    ++res.evaluations;
    if (pk.empty()) break;
    double f = worst(pk);
    const MatrixXd F = prob.metric(xi);
    Eigen::SelfAdjointEigenSolver<MatrixXd> es(F);
    const double floor = o.metric_floor * std::max(1e-300, F.trace() / n);
    MatrixXd H0 = es.eigenvectors() * (es.eigenvalues().array().max(0.0) + floor).inverse().matrix().asDiagonal() *
                  es.eigenvectors().transpose();
    double ghg = 0;
    for (const auto& q : pk) ghg = std::max(ghg, q.grad.dot(H0 * q.grad));
    H0 *= 0.01 * f / std::max(1e-300, ghg);  // a first step predicted to lower the peak by 1 %
    MatrixXd H = H0;
    bool fresh = true;
    for (int it = 0; it < o.iterations; ++it) {
      // search direction: min_d max_q (sigma_q + g_q' d) + 0.5 d' H^-1 d, through its dual
      const int m = static_cast<int>(pk.size());
      MatrixXd G(n, m);
      VectorXd c(m);
      for (int q = 0; q < m; ++q) G.col(q) = pk[q].grad, c[q] = pk[q].sigma;
      const MatrixXd HG = H * G;
      const VectorXd lambda = simplex_qp(G.transpose() * HG, c);
      const VectorXd d = -HG * lambda;
      const double predicted = f - (c + G.transpose() * d).maxCoeff();
      double t = 1;
      bool ok = false;
      std::vector<Peak> pn;
      double fn = f;
      for (int ls = 0; ls < 30; ++ls, t *= 0.5) {
        pn = prob.peaks(xi + t * d, o.active_fraction, max_peaks, max_flat);
        ++res.evaluations;
        fn = worst(pn);
        if (fn < f - 1e-4 * t * std::max(predicted, 0.0)) {
          ok = true;
          break;
        }
      }
      if (ok && t == 1) {  // the full step was accepted: try longer ones while they do better
        for (int ex = 0; ex < 6; ++ex) {
          std::vector<Peak> pe = prob.peaks(xi + 2 * t * d, o.active_fraction, max_peaks, max_flat);
          ++res.evaluations;
          const double fe = worst(pe);
          if (!(fe < fn)) break;
          t *= 2, fn = fe, pn = std::move(pe);
        }
        if (t > 1 && fresh) H *= t, H0 *= t;  // the metric's step was too short: lengthen it
      }
      if (!ok) {
        if (fresh) break;  // no descent even along the metric's direction: a (local) minimum
        H = H0, fresh = true;
        continue;
      }
      // BFGS update of H with the Lagrangian's gradient, both at the frequencies of this step
      const VectorXd xn = xi + t * d;
      std::vector<Peak> old_at = pk;
      prob.at_frequencies(xn, old_at);
      VectorXd gl_old = VectorXd::Zero(n), gl_new = VectorXd::Zero(n);
      for (int q = 0; q < m; ++q) gl_old += lambda[q] * pk[q].grad, gl_new += lambda[q] * old_at[q].grad;
      const VectorXd s = xn - xi, y = gl_new - gl_old;
      const double sy = s.dot(y);
      if (sy > 1e-12 * s.norm() * y.norm()) {
        const VectorXd Hy = H * y;
        H += ((sy + y.dot(Hy)) / (sy * sy)) * s * s.transpose() - (Hy * s.transpose() + s * Hy.transpose()) / sy;
        fresh = false;
      }
      xi = xn, pk = std::move(pn), f = fn;
      report(round_start + it + 1);
    }
    report(round_start + o.iterations);
    const StateSpace k = prob.controller(xi);
    std::vector<double> each;
    const double gv = verified_worst(plants, nmeas, ncon, k, each, &wpk);
    const bool missed = gv > f * (1 + 1e-6);
    if (gv < res.worst) {
      res.worst = gv;
      res.gamma = each;
      res.controller = k;
    } else if (!missed) {
      break;  // a round that found nothing better on a grid that saw the true peak: done
    }
  }
  report(total);
  return res;
}

RefineResult refine_controller(const StateSpace& p, int nmeas, int ncon, const StateSpace& k0, const RefineOptions& o) {
  const MultiRefineResult m = refine_controller(std::vector<StateSpace>{p}, nmeas, ncon, k0, o);
  return {m.controller, m.worst_start, m.worst, m.evaluations};
}

}  // namespace hinflow::control
