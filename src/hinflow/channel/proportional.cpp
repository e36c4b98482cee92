#include "hinflow/channel/proportional.hpp"

#include <algorithm>
#include <cmath>

#include "hinflow/io/error.hpp"

extern "C" {
void dggev_(const char* jobvl, const char* jobvr, const int* n, double* a, const int* lda, double* b, const int* ldb,
            double* alphar, double* alphai, double* beta, double* vl, const int* ldvl, double* vr, const int* ldvr,
            double* work, const int* lwork, int* info, std::size_t, std::size_t);
void dgetrf_(const int* m, const int* n, double* a, const int* lda, int* ipiv, int* info);
void dgetrs_(const char* trans, const int* n, const int* nrhs, const double* a, const int* lda, const int* ipiv, double* b,
             const int* ldb, int* info, std::size_t);
void zgesv_(const int* n, const int* nrhs, std::complex<double>* a, const int* lda, int* ipiv, std::complex<double>* b,
            const int* ldb, int* info);
}

namespace hinflow::channel {

ProportionalLoopResult proportional_loop_eigenvalues(const ModelParameters& p, const ProportionalLoopOptions& o) {
  require(o.window_end > o.window_begin, "proportional law: the window end must lie after its start");
  require(o.upstream >= 0 && o.downstream >= 0, "proportional law: the channel around the window must be non-negative");
  ChannelModel model(p);  // Galerkin matrices of eqs. (4)-(12); its own grid is not used
  const double d = p.delta, re = p.re, fpp = model.lifting_shear();
  const double xb = o.window_begin - o.upstream;
  const int N = static_cast<int>(std::floor((o.window_end + o.downstream - xb) / d + 1e-9)) + 1;
  std::vector<int> win;
  for (int n = 0; n < N; ++n) {
    const double x = xb + n * d;
    if (x >= o.window_begin - 1e-9 && x <= o.window_end + 1e-9) win.push_back(n);
  }
  require(win.size() >= 2, "proportional law: fewer than two grid points in the window (channel.delta too large?)");
  const auto& par = model.parities();
  const int ke = par[0].size(), ko = par[1].size(), K = ke + ko, ns = N * K, nw = static_cast<int>(win.size());
  auto off = [&](int n, int parity) { return n * K + (parity ? ke : 0); };

  // Banded part: the 5-point recurrence (R + s T) of model.cpp at every grid point, X = 0 beyond the ends.
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(ns, ns), T = Eigen::MatrixXd::Zero(ns, ns);
  Eigen::MatrixXd Fr = Eigen::MatrixXd::Zero(ns, N), Ft = Eigen::MatrixXd::Zero(ns, N);  // forcing per unit g_m
  const auto w1 = fd_weights(1, d), w2 = fd_weights(2, d), w3 = fd_weights(3, d), w4 = fd_weights(4, d);
  for (int q = 0; q < 2; ++q) {
    const Parity& P = par[static_cast<std::size_t>(q)];
    const auto a0 = model.stencil(q, 0.0), a1 = model.stencil(q, 1.0);
    for (int n = 0; n < N; ++n)
      for (int k = 0; k < 5; ++k) {
        const int m = n + k - 2;
        const auto ku = static_cast<std::size_t>(k);
        if (m >= 0 && m < N) {
          R.block(off(n, q), off(m, q), P.size(), P.size()) += a0[ku].real();
          T.block(off(n, q), off(m, q), P.size(), P.size()) += (a1[ku] - a0[ku]).real();
        }
        // g = 0 upstream of the channel, constant (= g_{N-1}) downstream of it (the net flux leaves there)
        if (m < 0) continue;
        const int mm = std::min(m, N - 1);
        Eigen::VectorXd fr = P.P2f * w1[ku] + P.P0f * w3[ku] + 2.0 * P.Gf * w1[ku] - (P.Gf * w4[ku] - 2.0 * P.Sf * w2[ku]) / re;
        Eigen::VectorXd ft = P.Gf * w2[ku];
        if (k == 2) {
          fr -= P.Hf / re;
          ft -= P.Sf;
        }
        Fr.block(off(n, q), mm, P.size(), 1) += fr;
        Ft.block(off(n, q), mm, P.size(), 1) += ft;
      }
  }
  // The law: tau_W = C_W X + f''(-1) g_W; v_W = -k S tau_W; g = Jt v_W (trapezoidal rule from x_s).
  Eigen::MatrixXd Cw = Eigen::MatrixXd::Zero(nw, ns);
  for (int i = 0; i < nw; ++i)
    for (int q = 0; q < 2; ++q)
      Cw.block(i, off(win[static_cast<std::size_t>(i)], q), 1, par[static_cast<std::size_t>(q)].size()) =
          par[static_cast<std::size_t>(q)].c.transpose();
  // v_W = -k S diag(w) tau_W, w the taper weights (1: sharp); zero net flux: S = I - w 1^T / sum(w)
  Eigen::VectorXd wt = Eigen::VectorXd::Ones(nw);
  auto ramp = [](double a) { return a <= 0 ? 0.0 : a >= 1 ? 1.0 : 1.0 / (1.0 + std::exp(1.0 / (a - 1.0) + 1.0 / a)); };
  if (o.taper > 0)
    for (int i = 0; i < nw; ++i) {
      const double x = xb + win[static_cast<std::size_t>(i)] * d;
      wt(i) = ramp((x - o.window_begin) / o.taper) * ramp((o.window_end - x) / o.taper);
    }
  Eigen::MatrixXd S = Eigen::MatrixXd::Identity(nw, nw);
  if (o.zero_mass_flux) S -= wt * Eigen::RowVectorXd::Ones(nw) / wt.sum();
  S = S * wt.asDiagonal();
  // g_n = g_{n-1} - (d/2)(v_{n-1} + v_n), v = 0 off the window: exactly cfd::proportional_wall's rule
  Eigen::MatrixXd Jt = Eigen::MatrixXd::Zero(N, nw);
  std::vector<int> slot(static_cast<std::size_t>(N), -1);
  for (int i = 0; i < nw; ++i) slot[static_cast<std::size_t>(win[static_cast<std::size_t>(i)])] = i;
  for (int n = 1; n < N; ++n) {
    Jt.row(n) = Jt.row(n - 1);
    for (int m : {n - 1, n})
      if (slot[static_cast<std::size_t>(m)] >= 0) Jt(n, slot[static_cast<std::size_t>(m)]) -= 0.5 * d;
  }
  const Eigen::MatrixXd G = Jt * (-o.k * S);  // g = G tau_W
  Eigen::MatrixXd Gw(nw, nw);
  for (int i = 0; i < nw; ++i) Gw.row(i) = G.row(win[static_cast<std::size_t>(i)]);
  const Eigen::MatrixXd H = (Eigen::MatrixXd::Identity(nw, nw) - fpp * Gw).partialPivLu().solve(Gw * Cw);  // g_W = H X
  const Eigen::MatrixXd Gamma = G * (Cw + fpp * H);                                                        // g = Gamma X
  Eigen::MatrixXd A = -(R + Fr * Gamma), B = T + Ft * Gamma;
  const Eigen::MatrixXd A0 = A, B0 = B;

  ProportionalLoopResult res;
  res.states = ns;
  int lwork = -1, info = 0, one = 1;
  if (o.shift != 0) {
    // Shift-invert Arnoldi: the eigenvalues mu of Op = (A - shift B)^{-1} B give s = shift + 1/mu.
    Eigen::MatrixXd lu = A - o.shift * B;
    std::vector<int> ipiv(static_cast<std::size_t>(ns));
    dgetrf_(&ns, &ns, lu.data(), &ns, ipiv.data(), &info);
    if (info != 0) throw std::runtime_error("proportional_loop_eigenvalues: shifted system singular");
    const int m = std::min(o.krylov, ns - 1);
    Eigen::MatrixXd V = Eigen::MatrixXd::Zero(ns, m + 1), Hm = Eigen::MatrixXd::Zero(m + 1, m);
    V.col(0) = Eigen::VectorXd::Ones(ns).normalized();
    for (int j = 0; j < m; ++j) {
      Eigen::VectorXd w = B * V.col(j);
      dgetrs_("N", &ns, &one, lu.data(), &ns, ipiv.data(), w.data(), &ns, &info, 1);
      for (int pass = 0; pass < 2; ++pass) {  // classical Gram–Schmidt, twice
        const Eigen::VectorXd h = V.leftCols(j + 1).transpose() * w;
        w -= V.leftCols(j + 1) * h;
        Hm.col(j).head(j + 1) += h;
      }
      Hm(j + 1, j) = w.norm();
      if (Hm(j + 1, j) == 0) break;
      V.col(j + 1) = w / Hm(j + 1, j);
    }
    Eigen::EigenSolver<Eigen::MatrixXd> es(Hm.topRows(m), false);
    for (int i = 0; i < m; ++i)
      if (std::abs(es.eigenvalues()(i)) > 1e-300) res.eigenvalues.push_back(o.shift + 1.0 / es.eigenvalues()(i));
    std::sort(res.eigenvalues.begin(), res.eigenvalues.end(), [](cd a, cd b) { return a.real() > b.real(); });
  } else {
  // All eigenvalues of A x = s B x.
  std::vector<double> ar(static_cast<std::size_t>(ns)), ai(ar.size()), be(ar.size());
  double wq = 0, dummy = 0;
  dggev_("N", "N", &ns, A.data(), &ns, B.data(), &ns, ar.data(), ai.data(), be.data(), &dummy, &one, &dummy, &one, &wq,
         &lwork, &info, 1, 1);
  lwork = static_cast<int>(wq);
  std::vector<double> work(static_cast<std::size_t>(lwork));
  dggev_("N", "N", &ns, A.data(), &ns, B.data(), &ns, ar.data(), ai.data(), be.data(), &dummy, &one, &dummy, &one,
         work.data(), &lwork, &info, 1, 1);
  if (info != 0) throw std::runtime_error("proportional_loop_eigenvalues: dggev failed, info " + std::to_string(info));
  const double scale = B0.cwiseAbs().maxCoeff() / A0.cwiseAbs().maxCoeff();
  for (std::size_t i = 0; i < be.size(); ++i)
    if (std::abs(be[i]) > 1e-13 * std::hypot(ar[i], ai[i]) * scale) res.eigenvalues.emplace_back(ar[i] / be[i], ai[i] / be[i]);
  std::sort(res.eigenvalues.begin(), res.eigenvalues.end(), [](cd a, cd b) { return a.real() > b.real(); });
  }

  // Where the rightmost mode lives: inverse iteration, then the peak of its wall shear.
  if (!res.eigenvalues.empty()) {
    const cd sigma = res.eigenvalues.front() * (1.0 + 1e-9) + cd(1e-9, 0);
    Eigen::MatrixXcd M = A0.cast<cd>() - sigma * B0.cast<cd>();
    std::vector<int> ipiv(static_cast<std::size_t>(ns));
    Eigen::VectorXcd v = Eigen::VectorXcd::Ones(ns);
    for (int it = 0; it < 3; ++it) {
      Eigen::MatrixXcd Mi = M;
      Eigen::VectorXcd rhs = B0.cast<cd>() * v;
      zgesv_(&ns, &one, Mi.data(), &ns, ipiv.data(), rhs.data(), &ns, &info);
      if (info != 0) break;
      v = rhs / rhs.norm();
    }
    const Eigen::VectorXcd g = Gamma.cast<cd>() * v;
    double best = -1;
    for (int n = 0; n < N; ++n) {
      cd tau = fpp * g(n);
      for (int q = 0; q < 2; ++q)
        tau += (par[static_cast<std::size_t>(q)].c.transpose().cast<cd>() * v.segment(off(n, q), par[static_cast<std::size_t>(q)].size()))(0);
      if (std::abs(tau) > best) best = std::abs(tau), res.x_peak = xb + n * d;
    }
  }
  return res;
}

}  // namespace hinflow::channel
