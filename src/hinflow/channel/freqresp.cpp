#include "hinflow/channel/freqresp.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "hinflow/channel/modes.hpp"
#include "hinflow/io/error.hpp"
#include "hinflow/io/progress.hpp"
#include "hinflow/numerics/grid.hpp"

extern "C" {
// Fortran LAPACK banded solver.
void zgbtrf_(const int* m, const int* n, const int* kl, const int* ku, std::complex<double>* ab, const int* ldab,
             int* ipiv, int* info);
void zgbtrs_(const char* trans, const int* n, const int* kl, const int* ku, const int* nrhs,
             const std::complex<double>* ab, const int* ldab, const int* ipiv, std::complex<double>* b, const int* ldb,
             int* info, std::size_t);
// Present when BLAS is OpenBLAS; keeps its own threads off while OpenMP runs one frequency per core.
void openblas_set_num_threads(int) __attribute__((weak));
}

namespace hinflow::channel {

FreqRespMethod parse_method(const std::string& name) {
  if (name == "fast") return FreqRespMethod::Fast;
  if (name == "star") return FreqRespMethod::Star;
  if (name == "direct") return FreqRespMethod::Direct;
  throw InputError("unknown frequency-response method '" + name + "' (expected fast, star or direct)");
}

std::string method_name(FreqRespMethod m) {
  switch (m) {
    case FreqRespMethod::Fast: return "fast";
    case FreqRespMethod::Star: return "star";
    case FreqRespMethod::Direct: return "direct";
  }
  return "?";
}

std::vector<double> paper_frequencies() {
  // Section II-B: 320 unevenly distributed points, 240 of them in [0.1, 1]. The paper gives no
  // more detail; we take 40 log-spaced points in [0.001, 0.1), 240 linearly spaced in [0.1, 1]
  // (the band of spatial growth, ~[0.17, 0.27], gets ~27 of them) and 40 log-spaced in (1, 10].
  std::vector<double> w = numerics::decade_grid(-3.0, -1.0, 41);
  w.pop_back();  // 0.1 starts the linear part
  const auto lin = numerics::linear_grid(0.1, 1.0, 240), high = numerics::decade_grid(0.0, 1.0, 41);
  w.insert(w.end(), lin.begin(), lin.end());
  w.insert(w.end(), high.begin() + 1, high.end());  // 1 ends the linear part
  return w;
}

namespace {

using Mat = Eigen::MatrixXcd;
using Vec = Eigen::VectorXcd;

// ---------------------------------------------------------------------------------------
// Direct: the whole finite channel as one banded system (zero end conditions), per parity.
// Unknown (n, m) -> n K + m; the 5-point stencil gives bandwidths kl = ku = 3K - 1.
Vec direct_parity(const ChannelModel& model, int par, cd s) {
  const auto& g = model.grid();
  const auto A = model.stencil(par, s);
  const int K = static_cast<int>(A[0].rows());
  const int N = g.points, n = N * K, kl = 3 * K - 1, ku = 3 * K - 1, ldab = 2 * kl + ku + 1;
  std::vector<cd> ab(static_cast<std::size_t>(ldab) * static_cast<std::size_t>(n), cd(0.0));
  auto at = [&](int i, int j) -> cd& {  // LAPACK band storage: AB(kl + ku + i - j, j), 0-based
    return ab[static_cast<std::size_t>(j) * ldab + static_cast<std::size_t>(kl + ku + i - j)];
  };
  for (int p = 0; p < N; ++p)
    for (int d = -2; d <= 2; ++d) {
      int q = p + d;
      if (q < 0 || q >= N) continue;  // zero end conditions
      const Mat& Ad = A[static_cast<std::size_t>(d + 2)];
      for (int i = 0; i < K; ++i)
        for (int j = 0; j < K; ++j) at(p * K + i, q * K + j) = Ad(i, j);
    }
  Vec rhs = Vec::Zero(n);
  auto [w0, w1] = model.forcing_window();
  int last = model.forcing_extends_downstream() ? N - 1 : w1;
  Vec tail;
  if (model.forcing_extends_downstream()) tail = model.forcing(par, w1 + 1, s);
  for (int p = w0; p <= last; ++p) rhs.segment(p * K, K) = p <= w1 ? model.forcing(par, p, s) : tail;
  // Banded LU with partial pivoting (ZGBTRF) and two steps of iterative refinement, the
  // residual computed with the unfactored stencil.
  std::vector<int> ipiv(static_cast<std::size_t>(n));
  int nrhs = 1, info = 0;
  zgbtrf_(&n, &n, &kl, &ku, ab.data(), &ldab, ipiv.data(), &info);
  if (info != 0) throw std::runtime_error("ZGBTRF failed, info = " + std::to_string(info));
  Vec b = rhs;
  zgbtrs_("N", &n, &kl, &ku, &nrhs, ab.data(), &ldab, ipiv.data(), rhs.data(), &n, &info, 1);
  for (int it = 0; it < 2; ++it) {
    Vec r = b;
    for (int p = 0; p < N; ++p)
      for (int d = -2; d <= 2; ++d) {
        int q = p + d;
        if (q < 0 || q >= N) continue;
        r.segment(p * K, K) -= A[static_cast<std::size_t>(d + 2)] * rhs.segment(q * K, K);
      }
    zgbtrs_("N", &n, &kl, &ku, &nrhs, ab.data(), &ldab, ipiv.data(), r.data(), &n, &info, 1);
    rhs += r;
  }
  const auto& P = model.parities()[static_cast<std::size_t>(par)];
  Vec z(g.samples);
  for (int p = 0; p < g.samples; ++p) z(p) = P.c.cast<cd>().dot(rhs.segment(g.sample_index(p) * K, K));
  return z;
}

// ---------------------------------------------------------------------------------------
// Star: Redheffer star products of 5-point segments (eqs. (13)–(17)).
// A segment maps its inputs l = [X_{n-2}; X_{n-1}] (from the left neighbour), r = [X_{n+5}; X_{n+6}]
// (from the right neighbour) and q to its outputs ob = [X_n; X_{n+1}] (to the left) and
// of = [X_{n+3}; X_{n+4}] (to the right): [ob; of] = [S11 S12; S21 S22] [l; r] + [s1; s2] q.
struct TwoPort {
  Mat S11, S12, S21, S22;
  Vec s1, s2;
};

// a * b (a on the left): r_a = ob_b, l_b = of_a.
TwoPort star(const TwoPort& a, const TwoPort& b) {
  const auto m = a.S22.rows();
  Eigen::PartialPivLU<Mat> E((Mat::Identity(m, m) - a.S22 * b.S11).eval());
  Mat EA21 = E.solve(a.S21), EA22B12 = E.solve(a.S22 * b.S12);
  Vec ofa0 = E.solve(a.S22 * b.s1 + a.s2);
  Vec obb0 = b.S11 * ofa0 + b.s1;
  TwoPort c;
  c.S11 = a.S11 + a.S12 * b.S11 * EA21;
  c.S12 = a.S12 * (b.S11 * EA22B12 + b.S12);
  c.S21 = b.S21 * EA21;
  c.S22 = b.S22 + b.S21 * EA22B12;
  c.s1 = a.S12 * obb0 + a.s1;
  c.s2 = b.S21 * ofa0 + b.s2;
  return c;
}

// T^{*n} by repeated doubling: O(log n) star products.
TwoPort star_power(const TwoPort& t, long n) {
  TwoPort result, base = t;
  bool have = false;
  while (n > 0) {
    if (n & 1) {
      result = have ? star(result, base) : base;
      have = true;
    }
    n >>= 1;
    if (n) base = star(base, base);
  }
  return result;
}

// Left-terminated chain: of = P r + p.  Advance by one two-port on the right.
void prefix_step(Mat& P, Vec& p, const TwoPort& S) {
  const auto m = P.rows();
  Eigen::PartialPivLU<Mat> Z((Mat::Identity(m, m) - S.S11 * P).eval());
  Mat PZ = P * Z.solve(Mat::Identity(m, m));
  Mat newP = S.S22 + S.S21 * PZ * S.S12;
  Vec newp = S.S21 * (PZ * (S.S11 * p + S.s1) + p) + S.s2;
  P = std::move(newP);
  p = std::move(newp);
}

// Right-terminated chain: ob = Q l + q.  Advance by one two-port on the left.
void suffix_step(Mat& Q, Vec& q, const TwoPort& S) {
  const auto m = Q.rows();
  Eigen::PartialPivLU<Mat> W((Mat::Identity(m, m) - S.S22 * Q).eval());
  Mat QW = Q * W.solve(Mat::Identity(m, m));
  Mat newQ = S.S11 + S.S12 * QW * S.S21;
  Vec newq = S.S12 * (QW * (S.S22 * q + S.s2) + q) + S.s1;
  Q = std::move(newQ);
  q = std::move(newq);
}

Vec star_parity(const ChannelModel& model, int par, cd s) {
  const auto& g = model.grid();
  auto A = model.stencil(par, s);
  // Equilibration: unknowns X = Dc Xs, equations scaled by Dr (both diagonal, the same at every
  // grid point), from the column/row norms of the central block. Star products then work on
  // well-scaled interface variables.
  const int Kp = static_cast<int>(A[0].rows());
  Eigen::VectorXd dc(Kp), dr(Kp);
  for (int i = 0; i < Kp; ++i) dc(i) = 1.0 / std::sqrt(A[2].col(i).cwiseAbs2().sum());
  for (int i = 0; i < Kp; ++i) dr(i) = 1.0 / std::sqrt((A[2].row(i).transpose().cwiseProduct(dc.cast<cd>())).cwiseAbs2().sum());
  for (auto& Ak : A) Ak = dr.cast<cd>().asDiagonal() * Ak * dc.cast<cd>().asDiagonal();
  const int K = static_cast<int>(A[0].rows()), m = 2 * K;
  // Segment equations: Aseg Y + Lc l + Rc r = R q.
  Mat Aseg = Mat::Zero(5 * K, 5 * K), Lc = Mat::Zero(5 * K, m), Rc = Mat::Zero(5 * K, m);
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j)
      if (std::abs(i - j) <= 2) Aseg.block(i * K, j * K, K, K) = A[static_cast<std::size_t>(j - i + 2)];
  Lc.block(0, 0, K, K) = A[0];
  Lc.block(0, K, K, K) = A[1];
  Lc.block(K, K, K, K) = A[0];
  Rc.block(3 * K, 0, K, K) = A[4];
  Rc.block(4 * K, 0, K, K) = A[3];
  Rc.block(4 * K, K, K, K) = A[4];
  Eigen::PartialPivLU<Mat> lu(Aseg);
  auto solve = [&](const auto& rhs) { return Mat(lu.solve(rhs)); };
  Mat Ml = solve(Lc), Mr = solve(Rc);
  TwoPort plain;
  plain.S11 = -Ml.topRows(m);
  plain.S12 = -Mr.topRows(m);
  plain.S21 = -Ml.bottomRows(m);
  plain.S22 = -Mr.bottomRows(m);
  plain.s1 = Vec::Zero(m);
  plain.s2 = Vec::Zero(m);

  const int nseg = g.points / 5;
  // (not a structured binding: clang 14, used for the sanitizer build, cannot capture those)
  const int w0 = model.forcing_window().first, w1 = model.forcing_window().second;
  const bool tail = model.forcing_extends_downstream();
  auto forced = [&](int k, Vec& s1, Vec& s2) {  // the segment's q-column
    Vec R(5 * K);
    for (int i = 0; i < 5; ++i) {
      int n = 5 * k + i;
      if (n >= w0 && n <= w1) R.segment(i * K, K) = dr.cast<cd>().asDiagonal() * model.forcing(par, n, s);
      else if (tail && n > w1) R.segment(i * K, K) = dr.cast<cd>().asDiagonal() * model.forcing(par, w1 + 1, s);
      else R.segment(i * K, K).setZero();
    }
    Vec y = solve(R);
    s1 = y.head(m);
    s2 = y.tail(m);
  };
  // Segment kinds: 0 plain, 1 individually forced, 2 uniform tail (single panel).
  auto kind = [&](int k) {
    int a = 5 * k, b = 5 * k + 4;
    if (b < w0) return 0;
    if (a > w1) return tail ? 2 : 0;
    return 1;
  };
  TwoPort tailport = plain;
  if (tail) forced(w1 / 5 + 1, tailport.s1, tailport.s2);
  auto segment = [&](int k) {
    int kd = kind(k);
    if (kd == 0) return plain;
    if (kd == 2) return tailport;
    TwoPort t = plain;
    forced(k, t.s1, t.s2);
    return t;
  };
  const int kfirst = g.first_sample / 5, klast = kfirst + g.samples - 1;

  // Runs of identical segments in [a, b): advance with doubling.
  auto advance_prefix = [&](Mat& P, Vec& p, int a, int b) {
    int k = a;
    while (k < b) {
      int kd = kind(k);
      if (kd == 1) {
        prefix_step(P, p, segment(k));
        ++k;
        continue;
      }
      int e = k;
      while (e < b && kind(e) == kd) ++e;
      prefix_step(P, p, star_power(kd == 0 ? plain : tailport, e - k));
      k = e;
    }
  };
  auto advance_suffix = [&](Mat& Q, Vec& q, int a, int b) {  // segments b-1 down to a
    int k = b - 1;
    while (k >= a) {
      int kd = kind(k);
      if (kd == 1) {
        suffix_step(Q, q, segment(k));
        --k;
        continue;
      }
      int e = k;
      while (e >= a && kind(e) == kd) --e;
      suffix_step(Q, q, star_power(kd == 0 ? plain : tailport, k - e));
      k = e;
    }
  };

  // Prefix composites just left of each data segment, suffix composites from each data segment.
  std::vector<Mat> Ps(static_cast<std::size_t>(g.samples));
  std::vector<Vec> ps(static_cast<std::size_t>(g.samples));
  Mat P = Mat::Zero(m, m);
  Vec p = Vec::Zero(m);
  advance_prefix(P, p, 0, kfirst);
  for (int k = kfirst; k <= klast; ++k) {
    Ps[static_cast<std::size_t>(k - kfirst)] = P;
    ps[static_cast<std::size_t>(k - kfirst)] = p;
    prefix_step(P, p, segment(k));
  }
  Mat Q = Mat::Zero(m, m);
  Vec q = Vec::Zero(m);
  advance_suffix(Q, q, klast + 1, nseg);
  const auto& Par = model.parities()[static_cast<std::size_t>(par)];
  Vec z(g.samples);
  for (int k = klast; k >= kfirst; --k) {
    suffix_step(Q, q, segment(k));
    const auto idx = static_cast<std::size_t>(k - kfirst);
    // Junction between k-1 and k: l_k = P ob_k + p, ob_k = Q l_k + q.
    Vec ob = (Mat::Identity(m, m) - Q * Ps[idx]).partialPivLu().solve(Q * ps[idx] + q);
    z(k - kfirst) = Par.c.cwiseProduct(dc).cast<cd>().dot(ob.head(K));
  }
  return z;
}

// ---------------------------------------------------------------------------------------
// Fast: the channel's Green's function in modal form (modes.hpp), O(1) per output point.
Vec fast_parity(const ChannelModel& model, int par, cd s) {
  const auto& g = model.grid();
  SpatialModes modes(model, par, s);
  const int w0 = model.forcing_window().first, w1 = model.forcing_window().second;  // (clang 14: no captured bindings)
  const bool tail = model.forcing_extends_downstream();
  const int nm = modes.count(), W = w1 - w0 + 1;
  // beta(j, m) = rho_j . r_m over the compact window.
  Mat beta(nm, W);
  for (int m = w0; m <= w1; ++m) beta.col(m - w0) = modes.rho() * model.forcing(par, m, s);
  Vec beta_tail;
  if (tail) beta_tail = modes.rho() * model.forcing(par, w1 + 1, s);
  const auto& lam = modes.lambda();
  const auto& gam = modes.gamma();
  // Partial Green's-function sums inside the window, column i <-> n = w0 - 1 + i:
  //   D modes: a_n = sum_{m<=n} lambda^{n-m+1} beta_m,  a_n = lambda (a_{n-1} + beta_n);
  //   U modes: b_n = sum_{m>n}  lambda^{n-m+1} beta_m,  b_n = beta_{n+1} + b_{n+1} / lambda.
  // Outside the window they continue geometrically: a_n = lambda^{n-w1} a_{w1} (n > w1),
  // b_n = lambda^{n-w0+1} b_{w0-1} (n < w0).
  Mat S = Mat::Zero(nm, W + 1);
  for (int j = 0; j < nm; ++j) {
    const cd L = lam(j);
    if (modes.downstream(j)) {
      for (int i = 1; i <= W; ++i) S(j, i) = L * (S(j, i - 1) + beta(j, i - 1));
    } else {
      for (int i = W - 1; i >= 0; --i) S(j, i) = beta(j, i) + S(j, i + 1) / L;
    }
  }
  Vec z = Vec::Zero(g.samples);
  Vec pw(nm);
  // Samples are visited outwards from the window so that powers never underflow prematurely.
  auto contribution = [&](int n) {
    cd acc = 0;
    if (n >= w0 - 1 && n <= w1) {
      for (int j = 0; j < nm; ++j) acc += modes.downstream(j) ? gam(j) * S(j, n - w0 + 1) : -gam(j) * S(j, n - w0 + 1);
    }
    return acc;
  };
  const int step = g.sample_every;
  for (int p = 0; p < g.samples; ++p) {
    const int n = g.sample_index(p);
    if (n >= w0 - 1 && n <= w1) z(p) = contribution(n);
  }
  // downstream of the window
  {
    int p0 = 0;
    while (p0 < g.samples && g.sample_index(p0) <= w1) ++p0;
    if (p0 < g.samples) {
      const int n0 = g.sample_index(p0);
      Vec lstep(nm);
      for (int j = 0; j < nm; ++j) {
        pw(j) = modes.downstream(j) ? std::pow(lam(j), n0 - w1) * S(j, W) : 0.0;
        lstep(j) = std::pow(lam(j), step);
      }
      for (int p = p0; p < g.samples; ++p) {
        cd acc = 0;
        for (int j = 0; j < nm; ++j) {
          acc += gam(j) * pw(j);
          pw(j) *= lstep(j);
        }
        z(p) = acc;
      }
    }
  }
  // upstream of the window
  {
    int p0 = g.samples - 1;
    while (p0 >= 0 && g.sample_index(p0) >= w0 - 1) --p0;
    if (p0 >= 0) {
      const int n0 = g.sample_index(p0);
      Vec lstep(nm);
      for (int j = 0; j < nm; ++j) {
        pw(j) = modes.downstream(j) ? 0.0 : std::pow(lam(j), n0 - w0 + 1) * S(j, 0);
        lstep(j) = std::pow(lam(j), -step);
      }
      for (int p = p0; p >= 0; --p) {
        cd acc = 0;
        for (int j = 0; j < nm; ++j) {
          acc -= gam(j) * pw(j);
          pw(j) *= lstep(j);
        }
        z(p) = acc;
      }
    }
  }
  if (tail) {  // constant forcing for every m > w1 (single panel): geometric sums in closed form
    for (int p = 0; p < g.samples; ++p) {
      const int n = g.sample_index(p);
      cd acc = 0;
      for (int j = 0; j < nm; ++j) {
        const cd L = lam(j);
        cd part = 0;
        if (n > w1) {
          if (modes.downstream(j)) part = L * (1.0 - std::pow(L, n - w1)) / (1.0 - L) * beta_tail(j);
          else part = -L / (L - 1.0) * beta_tail(j);
        } else if (!modes.downstream(j)) {
          part = -std::pow(L, n - w1) * L / (L - 1.0) * beta_tail(j);
        }
        acc += gam(j) * part;
      }
      z(p) += acc;
    }
  }
  return z;
}

}  // namespace

FrequencyResponseData frequency_response(const ChannelModel& model, const std::vector<double>& omega,
                                         const FreqRespOptions& opt) {
  if (omega.empty()) throw InputError("freqresp: the frequency list is empty");
  for (double w : omega)
    if (!std::isfinite(w)) throw InputError("freqresp: a frequency is not a finite number");
  FrequencyResponseData out;
  out.omega = omega;
  out.x = model.sample_points();
  const auto& g = model.grid();
  const int K = static_cast<int>(omega.size());
  out.G.resize(K, g.samples);
  std::vector<double> lterm(static_cast<std::size_t>(g.samples));
  for (int p = 0; p < g.samples; ++p) lterm[static_cast<std::size_t>(p)] = model.lifting_shear() * model.l(g.sample_index(p));
  if (openblas_set_num_threads) openblas_set_num_threads(1);
  const int threads = opt.threads > 0 ? opt.threads : omp_get_max_threads();
  std::optional<io::Progress> bar;
  if (opt.progress) bar.emplace(K, "freqresp " + method_name(opt.method));
  std::string error;
#pragma omp parallel for schedule(dynamic) num_threads(threads)
  for (int k = 0; k < K; ++k) {
    try {
      const cd s(0.0, omega[static_cast<std::size_t>(k)]);
      Vec z = Vec::Zero(g.samples);
      for (int par = 0; par < 2; ++par) {
        switch (opt.method) {
          case FreqRespMethod::Fast: z += fast_parity(model, par, s); break;
          case FreqRespMethod::Star: z += star_parity(model, par, s); break;
          case FreqRespMethod::Direct: z += direct_parity(model, par, s); break;
        }
      }
      const cd pump = model.parameters().pump.transfer(s);
      for (int p = 0; p < g.samples; ++p) out.G(k, p) = pump * (z(p) + lterm[static_cast<std::size_t>(p)]);
    } catch (const std::exception& e) {
#pragma omp critical
      error = e.what();
    }
    if (bar) bar->tick();
  }
  if (!error.empty()) throw std::runtime_error(error);
  return out;
}

}  // namespace hinflow::channel
