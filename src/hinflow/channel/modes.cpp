#include "hinflow/channel/modes.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <array>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "hinflow/numerics/eig.hpp"

namespace hinflow::channel {
using Mat = Eigen::MatrixXcd;

SpatialModes::SpatialModes(const ChannelModel& model, int parity, cd s)
    : delta_(model.parameters().delta) {
  const auto A = model.stencil(parity, s);
  const int K = static_cast<int>(A[0].rows()), n = 4 * K;
  Eigen::PartialPivLU<Mat> lu2(A[4]);
  Mat comp = Mat::Zero(n, n);
  for (int b = 0; b < 3; ++b) comp.block(b * K, (b + 1) * K, K, K).setIdentity();
  for (int b = 0; b < 4; ++b) comp.block(3 * K, b * K, K, K) = -lu2.solve(A[static_cast<std::size_t>(b)]);
  auto ed = numerics::eig(comp, true, true);
  lambda_ = ed.values;
  v_.resize(K, n);
  rho_.resize(n, K);
  gamma_.resize(n);
  const auto& P = model.parities()[static_cast<std::size_t>(parity)];
  Eigen::PartialPivLU<Mat> lu2t(A[4].transpose());
  for (int j = 0; j < n; ++j) {
    const cd L = lambda_(j);
    Eigen::VectorXcd x = ed.right.col(j), u = ed.left.col(j);
    // v = first block (accurate for |lambda| <= 1) or last block / lambda^3 (for |lambda| > 1).
    Eigen::VectorXcd v = std::abs(L) <= 1.0 ? Eigen::VectorXcd(x.head(K)) : Eigen::VectorXcd(x.tail(K) / (L * L * L));
    const cd denom = u.dot(x);  // u^H x
    // rho = u_4^H A_2^{-1} / (u^H x)  ->  rho^T = A_2^{-T} conj(u_4) / denom
    Eigen::VectorXcd rt = lu2t.solve(Eigen::VectorXcd(u.tail(K).conjugate())) / denom;
    v_.col(j) = v;
    rho_.row(j) = rt.transpose();
    gamma_(j) = P.c.cast<cd>().dot(v);  // c real: dot() conjugates the first argument only
  }
  // Causal split (Briggs–Bers). A mode can only have crossed the unit circle between
  // Re s = +inf and Re s = 0 if a temporal mode of real wavenumber grows at some rate in
  // between, i.e. along the (slowly) growing TS branch, outwards. So every mode inside the
  // circle is downstream, every mode well outside (|Im alpha| > 0.5) upstream, and a mode just
  // outside is downstream iff it moves inwards as Re s grows (the TS mode; the grid-scale
  // saw-tooth modes lambda ~ -1 of the central differences move outwards):
  //   d lambda / ds = -(w^T P_s v) / (w^T P_lambda v) = -rho_j P_s(lambda_j) v_j,
  // with our normalisation rho_j P_lambda v_j = 1. Exactly 2K modes must come out downstream.
  // The exception is for resolved waves only (Re lambda > 0: |Re alpha| delta < pi / 2; the TS
  // wave has alpha delta ~ 0.06): the saw-tooth modes come in nearly coincident pairs, where the
  // eigenvector formula for d lambda / ds is ill-conditioned and can give one of them a small
  // negative drift, which would count it downstream
  // (ChannelModelTest.CausalSplitHoldsWhereSawToothModesNearlyCoincide).
  std::array<Mat, 5> E;
  {
    const auto A1 = model.stencil(parity, s + 1.0);
    for (int k = 0; k < 5; ++k) E[static_cast<std::size_t>(k)] = A1[static_cast<std::size_t>(k)] - A[static_cast<std::size_t>(k)];
  }
  down_.assign(static_cast<std::size_t>(n), false);
  drift_.resize(n);
  int ndown = 0;
  const double tau = 0.5 * delta_;
  for (int j = 0; j < n; ++j) {
    const cd L = lambda_(j);
    Mat Ps = Mat::Zero(K, K);
    cd pw = 1.0;
    for (int k = 0; k < 5; ++k, pw *= L) Ps += E[static_cast<std::size_t>(k)] * pw;
    const cd dlds = -(rho_.row(j) * (Ps * v_.col(j)))(0, 0);
    drift_(j) = (dlds / L).real();  // d ln|lambda| / d(Re s)
    const double lnmod = std::log(std::abs(L));
    const bool d = lnmod <= 0 || (lnmod < tau && drift_(j) < 0 && L.real() > 0);
    down_[static_cast<std::size_t>(j)] = d;
    ndown += d;
  }
  std::vector<double> mods(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) mods[static_cast<std::size_t>(j)] = std::abs(lambda_(j));
  std::sort(mods.begin(), mods.end());
  gap_ = mods[static_cast<std::size_t>(2 * K)] / mods[static_cast<std::size_t>(2 * K - 1)];
  if (std::getenv("HINFLOW_DEBUG_MODES"))  // diagnostics: the modes near the unit circle
    for (int j = 0; j < n; ++j)
      if (std::abs(std::log(std::abs(lambda_(j)))) < 2 * tau)
        std::fprintf(stderr, "mode %d |lam|=%.6f alpha=%.5f%+.5fi drift=%.3e down=%d\n", j, std::abs(lambda_(j)),
                     alpha(j).real(), alpha(j).imag(), drift_(j), static_cast<int>(down_[static_cast<std::size_t>(j)]));
  if (ndown != 2 * K)
    throw std::runtime_error("SpatialModes: " + std::to_string(ndown) + " downstream modes found, expected " +
                             std::to_string(2 * K) + " (s = " + std::to_string(s.real()) + " + " +
                             std::to_string(s.imag()) + "i); the causal split failed");
}

int SpatialModes::least_stable_downstream() const {
  int best = -1;
  for (int j = 0; j < count(); ++j)
    if (down_[static_cast<std::size_t>(j)] && (best < 0 || std::abs(lambda_(j)) > std::abs(lambda_(best)))) best = j;
  return best;
}

cd SpatialModes::alpha(int j) const {
  // lambda = exp(-i conj(alpha) delta)  =>  conj(alpha) = i log(lambda) / delta
  return std::conj(cd(0.0, 1.0) * std::log(lambda_(j)) / delta_);
}

}  // namespace hinflow::channel
