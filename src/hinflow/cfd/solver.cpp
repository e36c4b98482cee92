// hinflow::cfd::ChannelDns — implementation. See solver.hpp for the formulation.
//
// Notes on the choices made here
//   * Why Fourier + fringe instead of finite differences in x with inflow/outflow
//     boundaries: the y-direction operators are the same for every x and the x-direction
//     is diagonalised exactly by the FFT, so the implicit 4th-order problem splits into
//     Nx/3 independent Ny x Ny problems whose inverses are precomputed. A finite-difference
//     x-direction cannot be diagonalised cheaply (non-periodic) and would need a 2-D sparse
//     factorisation (the baseline measured in bench/bench_cfd.cpp). The fringe region is
//     the standard non-periodic treatment for Fourier DNS of spatially developing flows.
//   * Why psi–zeta with a coupled (psi, zeta) collocation system per mode: it imposes the
//     two wall conditions on psi (psi, psi_y) exactly, has no spurious eigenvalues (the
//     Helmholtz and Poisson operators are both second order with Dirichlet/Neumann rows),
//     and eq. (29) enters as a plain boundary value.
//   * De-aliasing: 2/3 rule in x (modes |m| > Nx/3 are kept at zero; the nonlinear and
//     fringe terms and the wall values are truncated there). No de-aliasing in y.
//   * Explicit terms (advection, fringe forcing) use the SBDF2 extrapolation 2 N^n - N^{n-1};
//     the advective CFL limit is dt < ~ dx / max(U) (dx = Lx/Nx), the fringe limit
//     strength * dt < ~ 1.
#include "hinflow/cfd/solver.hpp"

#include <cmath>
#include <numbers>

#include <unsupported/Eigen/FFT>

#include "hinflow/io/error.hpp"
#include "hinflow/numerics/chebyshev.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace hinflow::cfd {
namespace {

constexpr double kPi = std::numbers::pi;

// Smooth step of Nordström et al. (1999), eq. (2.3): 0 for a <= 0, 1 for a >= 1.
double smooth_step(double a) {
  if (a <= 0) return 0;
  if (a >= 1) return 1;
  return 1.0 / (1.0 + std::exp(1.0 / (a - 1.0) + 1.0 / a));
}

Eigen::FFT<double>& thread_fft() {
  thread_local Eigen::FFT<double> fft = [] {
    Eigen::FFT<double> f;
    f.SetFlag(Eigen::FFT<double>::HalfSpectrum);
    return f;
  }();
  return fft;
}

}  // namespace

ChannelDns::ChannelDns(const DnsOptions& opt) : opt_(opt) {
  require(std::isfinite(opt.re) && opt.re > 0, "cfd.re: must be a positive number");
  require(std::isfinite(opt.dt) && opt.dt > 0, "cfd.dt: must be a positive number");
  require(std::isfinite(opt.length) && opt.length > 0, "cfd.length: must be positive");
  require(opt.nx >= 8 && opt.nx % 2 == 0, "cfd.grid.nx: must be an even number >= 8");
  require(opt.ny >= 9 && opt.ny <= 513, "cfd.grid.ny: must be in [9, 513]");
  const auto& f = opt.fringe;
  if (f.enabled) {
    require(std::isfinite(f.length) && f.length > 0, "cfd.fringe.length: must be positive");
    require(f.rise > 0 && f.fall > 0 && f.rise + f.fall <= 1.0,
            "cfd.fringe.rise/fall: must be positive with rise + fall <= 1");
    require(std::isfinite(f.strength) && f.strength > 0, "cfd.fringe.strength: must be positive");
    require(f.strength * opt.dt < 1.0, "cfd.fringe.strength: strength * dt must be < 1 (explicit fringe)");
  }
#ifdef _OPENMP
  if (opt.threads > 0) omp_set_num_threads(opt.threads);
#endif
  if (opt_.implicit == ImplicitSolve::SparseLu) opt_.kernel = StepKernel::Reference;  // the baseline
  nx_ = opt.nx;
  ny_ = opt.ny;
  nk_ = nx_ / 2 + 1;
  kmax_ = nx_ / 3;  // 2/3 rule
  lx_ = opt.length + (f.enabled ? f.length : 0.0);
  x_.resize(nx_);
  for (int i = 0; i < nx_; ++i) x_(i) = lx_ * i / nx_;
  k_.resize(nk_);
  for (int m = 0; m < nk_; ++m) k_(m) = 2.0 * kPi * m / lx_;
  y_ = numerics::chebyshev_lobatto(ny_ - 1);
  d1_ = numerics::chebyshev_diff(ny_ - 1);
  d2_ = d1_ * d1_;
  d1t_ = d1_.transpose();
  d2t_ = d2_.transpose();
  ubase_ = (1.0 - y_.array().square()).matrix();
  lam_ = Eigen::VectorXd::Zero(nx_);
  if (f.enabled) {
    for (int i = 0; i < nx_; ++i) {
      if (x_(i) < opt.length) continue;
      const double xi = (x_(i) - opt.length) / f.length;
      lam_(i) = f.strength * (smooth_step(xi / f.rise) - smooth_step((xi - 1.0) / f.fall + 1.0));
    }
  }
  lu2_ = make_operators(1.5 / opt_.dt, s2_);
  lu1_ = make_operators(1.0 / opt_.dt, s1_);
  if (opt_.kernel == StepKernel::Fast) make_fast_kernel();
  psih_ = Eigen::MatrixXcd::Zero(nk_, ny_);
  zetah_prev_ = psih_;
  nh_prev_ = psih_;
  g_ = Eigen::VectorXd::Zero(nx_);
  gh_ = Eigen::VectorXcd::Zero(nk_);
  set_inflow({});
}

// The per-mode solution operators of one step kind (lambda = 3/(2 dt): SBDF2, 1/dt: SBDF1) at the
// current opt_.re, and for the sparse-LU baseline the factorisation of the same systems.
// Both kernels use the same operators (Eigen's PartialPivLU). Forming them with LAPACK's zgesv is 3x
// faster, but the inverses of these ill-conditioned collocation systems then differ by ~4e-10
// relative (both equally accurate), more than the fast and reference steps differ (~4e-14).
std::shared_ptr<ChannelDns::SparseLuSolver> ChannelDns::make_operators(double lambda, std::vector<ModeOperator>& s) const {
  if (opt_.implicit != ImplicitSolve::SparseLu) {
    build_operators(lambda, s, nullptr);
    return nullptr;
  }
  const int nsys = 2 * ny_ * (kmax_ + 1);
  std::vector<Eigen::Triplet<cdouble>> trip;
  build_operators(lambda, s, &trip);
  Eigen::SparseMatrix<cdouble> a(nsys, nsys);
  a.setFromTriplets(trip.begin(), trip.end());
  a.makeCompressed();
  auto lu = std::make_shared<SparseLuSolver>();
  lu->compute(a);
  require(lu->info() == Eigen::Success, "cfd: sparse LU factorisation of the implicit system failed");
  return lu;
}

void ChannelDns::need_sbdf1() const {
  if (!s1_stale_) return;
  lu1_ = make_operators(1.0 / opt_.dt, s1_);
  s1_stale_ = false;
}

void ChannelDns::set_reynolds(double re) {
  require(std::isfinite(re) && re > 0, "cfd.reynolds_drift.re: the Reynolds number must be a positive number");
  if (re == opt_.re) return;
  opt_.re = re;
  // Only the SBDF2 operators now: a run in progress takes SBDF2 steps; the SBDF1 ones (start-up step,
  // its wall response) are rebuilt when first needed, at the Re then current (half the cost).
  lu2_ = make_operators(1.5 / opt_.dt, s2_);
  s1_stale_ = true;
}

// Solution operator of [lambda L_k - nu L_k^2 + ik (U L_k + 2)] psi = r (interior rows), psi(1) = b_0,
// psi(-1) = b_{Ny-1}, psi_y(+-1) = 0, via the coupled (psi, zeta) collocation system.
// With `sparse`, the nonzeros of every mode's system M_k are also appended (block m at rows and
// columns 2 Ny m ...), for the sparse-LU baseline.
void ChannelDns::build_operators(double lambda, std::vector<ModeOperator>& s,
                                 std::vector<Eigen::Triplet<cdouble>>* sparse) const {
  const int n = ny_;
  const double nu = 1.0 / opt_.re;
  s.assign(kmax_ + 1, ModeOperator());
  std::vector<std::vector<Eigen::Triplet<cdouble>>> blocks(sparse ? kmax_ + 1 : 0);
#pragma omp parallel for schedule(dynamic)
  for (int m = 0; m <= kmax_; ++m) {
    const double k = k_(m), k2 = k * k;
    const cdouble ik(0, k);
    Eigen::MatrixXcd M = Eigen::MatrixXcd::Zero(2 * n, 2 * n);
    for (int j = 1; j < n - 1; ++j) {
      // zeta row: lambda zeta - nu (D2 - k^2) zeta + ik U zeta + 2 ik psi = r_j
      // (linearised advection by the base flow, -U zeta_x - U'' v with U'' = -2, v = -psi_x)
      M.block(j, n, 1, n) = (-nu * d2_.row(j)).cast<cdouble>();
      M(j, n + j) += lambda + nu * k2 + ik * ubase_(j);
      M(j, j) += 2.0 * ik;
      // Poisson row: (D2 - k^2) psi - zeta = 0
      M.block(n + j, 0, 1, n) = d2_.row(j).cast<cdouble>();
      M(n + j, j) -= k2;
      M(n + j, n + j) = -1.0;
    }
    M(0, 0) = 1.0;                          // psi(1) = b_0          (eq. (30))
    M(n - 1, n - 1) = 1.0;                  // psi(-1) = b_{Ny-1}    (eq. (29))
    M.block(n, 0, 1, n) = d1_.row(0).cast<cdouble>();       // psi_y(1) = 0   (eq. (30))
    M.block(2 * n - 1, 0, 1, n) = d1_.row(n - 1).cast<cdouble>();  // psi_y(-1) = 0  (eq. (29))
    if (sparse) {
      const int off = 2 * n * m;
      for (int c = 0; c < 2 * n; ++c)
        for (int r = 0; r < 2 * n; ++r)
          if (M(r, c) != 0.0) blocks[m].emplace_back(off + r, off + c, M(r, c));
    }
    Eigen::MatrixXcd rhs = Eigen::MatrixXcd::Zero(2 * n, n);
    rhs.topRows(n).setIdentity();
    Eigen::PartialPivLU<Eigen::MatrixXcd> lu(M);
    const Eigen::MatrixXcd full = lu.solve(rhs).topRows(n);
    const int h = n / 2, c = n % 2;
    ModeOperator op;
    op.even.resize(h + c, h + c);
    op.odd.resize(h, h);
    for (int j = 0; j < h; ++j) {
      const Eigen::VectorXcd pe = full.col(j) + full.col(n - 1 - j), po = full.col(j) - full.col(n - 1 - j);
      op.even.col(j).head(h) = pe.head(h);
      op.odd.col(j) = po.head(h);
      if (c) op.even(h, j) = pe(h);
    }
    if (c) {
      op.even.col(h).head(h) = full.col(h).head(h);
      op.even(h, h) = full(h, h);
    }
    op.wall = full.col(n - 1);
    s[m] = std::move(op);
  }
  if (sparse)
    for (auto& b : blocks) sparse->insert(sparse->end(), b.begin(), b.end());
}

// Right-hand side of the zeta row j of mode m: SBDF2 (or the SBDF1 start-up step) history of
// zeta and of the explicit terms N.
cdouble ChannelDns::interior_rhs(const Eigen::MatrixXcd& zetah, const Eigen::MatrixXcd& nh, bool bdf2, int m,
                                 int j) const {
  const double dt = opt_.dt;
  return bdf2 ? (4.0 * zetah(m, j) - zetah_prev_(m, j)) / (2.0 * dt) + 2.0 * nh(m, j) - nh_prev_(m, j)
              : zetah(m, j) / dt + nh(m, j);
}

// The baseline step: the same right-hand side, solved with the stored sparse LU factors of the
// block-diagonal system of all modes (rows 0..Ny-1 of a block: wall and zeta rows, rows Ny..2Ny-1:
// Poisson and wall-derivative rows, whose right-hand side is zero).
void ChannelDns::step_sparse_lu(const Eigen::MatrixXcd& zetah, const Eigen::MatrixXcd& nh, bool bdf2,
                                Eigen::MatrixXcd& next) const {
  const int n = ny_;
  Eigen::VectorXcd rhs = Eigen::VectorXcd::Zero(2 * n * (kmax_ + 1));
  for (int m = 0; m <= kmax_; ++m) {
    const int off = 2 * n * m;
    for (int j = 1; j < n - 1; ++j) rhs(off + j) = interior_rhs(zetah, nh, bdf2, m, j);
    rhs(off + n - 1) = gh_(m);
  }
  const Eigen::VectorXcd sol = (bdf2 ? lu2_ : lu1_)->solve(rhs);
  for (int m = 0; m <= kmax_; ++m) next.row(m) = sol.segment(2 * n * m, n).transpose();
}

void ChannelDns::set_inflow(std::vector<InflowMode> modes) {
  inflow_ = std::move(modes);
  fringe_idx_.clear();
  fringe_zeta_.clear();
  for (int i = 0; i < nx_; ++i)
    if (lam_(i) > 0) fringe_idx_.push_back(i);
  for (const auto& md : inflow_) {
    require(md.phi.size() == ny_ && md.phi2.size() == ny_, "cfd: inflow mode sampled on the wrong grid");
    Eigen::MatrixXcd f(fringe_idx_.size(), ny_);
    for (std::size_t q = 0; q < fringe_idx_.size(); ++q) {
      const double xr = x_(fringe_idx_[q]) - lx_;  // upstream of the inlet x = 0 (= Lx)
      const cdouble e = md.amplitude * std::exp(cdouble(0, 1) * md.alpha * xr);
      for (int j = 0; j < ny_; ++j) f(long(q), j) = e * (md.phi2(j) - md.alpha * md.alpha * md.phi(j));
    }
    fringe_zeta_.push_back(std::move(f));
  }
}

void ChannelDns::fft_forward(const Eigen::MatrixXd& phys, Eigen::MatrixXcd& spec) const {
  spec.resize(nk_, phys.cols());
  if (fast_) {
    for (int j = 0; j < static_cast<int>(phys.cols()); ++j) fast_forward(phys.col(j).data(), spec.col(j).data());
    return;
  }
#pragma omp parallel for schedule(static)
  for (int j = 0; j < static_cast<int>(phys.cols()); ++j) {
    thread_fft().fwd(spec.col(j).data(), phys.col(j).data(), nx_);
    spec.col(j).tail(nk_ - kmax_ - 1).setZero();
  }
}

void ChannelDns::fft_inverse(const Eigen::MatrixXcd& spec, Eigen::MatrixXd& phys) const {
  phys.resize(nx_, spec.cols());
  if (fast_) {
    for (int j = 0; j < static_cast<int>(spec.cols()); ++j) fast_inverse(spec.col(j).data(), phys.col(j).data());
    return;
  }
#pragma omp parallel for schedule(static)
  for (int j = 0; j < static_cast<int>(spec.cols()); ++j) {
    Eigen::VectorXcd c = spec.col(j);
    thread_fft().inv(phys.col(j).data(), c.data(), nx_);
  }
}

// fh * dT for a complex (Nk x Ny) matrix and a real (Ny x Ny) one, as one real GEMM on the
// interleaved (2 Nk x Ny) view.
Eigen::MatrixXcd ChannelDns::apply_y(const Eigen::MatrixXcd& fh, const Eigen::MatrixXd& dT) const {
  Eigen::MatrixXcd out(fh.rows(), dT.cols());
  Eigen::Map<const Eigen::MatrixXd> a(reinterpret_cast<const double*>(fh.data()), 2 * fh.rows(), fh.cols());
  Eigen::Map<Eigen::MatrixXd> b(reinterpret_cast<double*>(out.data()), 2 * out.rows(), out.cols());
  b.noalias() = a * dT;
  return out;
}

void ChannelDns::nonlinear(Eigen::MatrixXcd& nh, Eigen::MatrixXcd& zetah) const {
  const Eigen::VectorXcd ik = cdouble(0, 1) * k_.cast<cdouble>();
  zetah = apply_y(psih_, d2t_);
  zetah -= k_.array().square().matrix().asDiagonal() * psih_;
  Eigen::MatrixXcd uh = apply_y(psih_, d1t_);
  Eigen::MatrixXcd vh = -(ik.asDiagonal() * psih_);
  Eigen::MatrixXcd zxh = ik.asDiagonal() * zetah;
  Eigen::MatrixXd u, v, z, zx;
  fft_inverse(uh, u);
  fft_inverse(vh, v);
  fft_inverse(zetah, z);
  fft_inverse(zxh, zx);
  Eigen::MatrixXd zy = z * d1t_;
  Eigen::MatrixXd nl(nx_, ny_);
#pragma omp parallel for schedule(static)
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i) nl(i, j) = -u(i, j) * zx(i, j) - v(i, j) * zy(i, j);  // base-flow terms are implicit
  if (opt_.fringe.enabled) {
    // fringe forcing lambda (zeta_in - zeta), zeta_in = Re sum_modes F e^{-i omega t}
    std::vector<cdouble> rot;
    for (const auto& md : inflow_) rot.push_back(std::exp(cdouble(0, -md.omega * t_)));
#pragma omp parallel for schedule(static)
    for (int j = 0; j < ny_; ++j)
      for (std::size_t q = 0; q < fringe_idx_.size(); ++q) {
        const int i = fringe_idx_[q];
        double target = 0;
        for (std::size_t md = 0; md < fringe_zeta_.size(); ++md) target += std::real(fringe_zeta_[md](long(q), j) * rot[md]);
        nl(i, j) += lam_(i) * (target - z(i, j));
      }
  }
  fft_forward(nl, nh);
}

void ChannelDns::step() {
  const double dt = opt_.dt;
  const bool bdf2 = have_prev_;
  if (!bdf2) need_sbdf1();
  state_changed();
  if (fast_) {
    fast_step(bdf2);  // psih_, zetah_prev_, nh_prev_ in place
    last_bdf2_ = bdf2;
    have_prev_ = true;
    ++step_;
    t_ += dt;
    return;
  }
  Eigen::MatrixXcd nh, zetah;
  nonlinear(nh, zetah);
  Eigen::MatrixXcd next = Eigen::MatrixXcd::Zero(nk_, ny_);
  if (opt_.implicit == ImplicitSolve::SparseLu) {
    step_sparse_lu(zetah, nh, bdf2, next);
  } else {
#pragma omp parallel for schedule(static)
  for (int m = 0; m <= kmax_; ++m) {
    Eigen::VectorXcd b(ny_);
    for (int j = 1; j < ny_ - 1; ++j) b(j) = interior_rhs(zetah, nh, bdf2, m, j);
    b(0) = 0.0;
    b(ny_ - 1) = gh_(m);
    const ModeOperator& op = bdf2 ? s2_[m] : s1_[m];
    const int h = ny_ / 2, c = ny_ % 2;
    Eigen::VectorXcd be(h + c), bo(h);
    for (int j = 0; j < h; ++j) {
      be(j) = 0.5 * (b(j) + b(ny_ - 1 - j));
      bo(j) = 0.5 * (b(j) - b(ny_ - 1 - j));
    }
    if (c) be(h) = b(h);
    const Eigen::VectorXcd pe = op.even * be, po = op.odd * bo;
    for (int j = 0; j < h; ++j) {
      next(m, j) = pe(j) + po(j);
      next(m, ny_ - 1 - j) = pe(j) - po(j);
    }
    if (c) next(m, h) = pe(h);
  }
  }
  psih_ = std::move(next);
  last_bdf2_ = bdf2;
  zetah_prev_ = std::move(zetah);
  nh_prev_ = std::move(nh);
  have_prev_ = true;
  ++step_;
  t_ += dt;
}

void ChannelDns::set_state(const Eigen::MatrixXd& psi, double t) {
  require(psi.rows() == nx_ && psi.cols() == ny_, "cfd: initial state has the wrong size");
  fft_forward(psi, psih_);
  state_changed();
  g_ = psi.col(ny_ - 1);
  Eigen::MatrixXcd gh;
  fft_forward(Eigen::MatrixXd(g_), gh);
  gh_ = gh.col(0);
  t_ = t;
  have_prev_ = false;
}

Eigen::MatrixXd ChannelDns::psi() const {
  Eigen::MatrixXd p;
  fft_inverse(psih_, p);
  return p;
}

void ChannelDns::set_lower_wall(const Eigen::VectorXd& g) {
  require(g.size() == nx_, "cfd: lower-wall values have the wrong size");
  g_ = g;
  Eigen::MatrixXcd gh;
  fft_forward(Eigen::MatrixXd(g), gh);
  gh_ = gh.col(0);
}

const Eigen::VectorXcd& ChannelDns::wall_shear_hat() const {
  if (!tauh_valid_) {
    tauh_ = psih_ * d2_.row(ny_ - 1).transpose().cast<cdouble>();
    tauh_valid_ = true;
  }
  return tauh_;
}

Eigen::VectorXd ChannelDns::wall_shear() const {
  Eigen::MatrixXcd th = wall_shear_hat();
  Eigen::MatrixXd t;
  fft_inverse(th, t);
  return t.col(0);
}

double ChannelDns::wall_shear_at(double x) const {
  const Eigen::VectorXcd& th = wall_shear_hat();
  double sum = th(0).real();
  for (int m = 1; m <= kmax_; ++m) sum += 2.0 * std::real(th(m) * std::exp(cdouble(0, k_(m) * x)));
  return sum / nx_;
}

ChannelDns::WallProbe ChannelDns::wall_probe(const std::vector<double>& xs) const {
  WallProbe p;
  p.x = xs;
  p.w.resize(kmax_ + 1, long(xs.size()));
  for (std::size_t s = 0; s < xs.size(); ++s)
    for (int m = 0; m <= kmax_; ++m) p.w(m, long(s)) = std::exp(cdouble(0, k_(m) * xs[s]));
  return p;
}

Eigen::VectorXd ChannelDns::wall_shear_at(const WallProbe& probe) const {
  require(probe.w.rows() == kmax_ + 1, "cfd: wall probe built for another grid");
  const Eigen::VectorXcd& th = wall_shear_hat();
  Eigen::VectorXd r(probe.w.cols());
  for (long s = 0; s < probe.w.cols(); ++s) {
    double sum = th(0).real();
    for (int m = 1; m <= kmax_; ++m) sum += 2.0 * std::real(th(m) * probe.w(m, s));
    r(s) = sum / nx_;
  }
  return r;
}

Eigen::VectorXd ChannelDns::wall_velocity() const {
  Eigen::MatrixXcd vh = (cdouble(0, -1) * k_.cast<cdouble>()).asDiagonal() * gh_;
  Eigen::MatrixXd v;
  fft_inverse(vh, v);
  return v.col(0);
}

Eigen::MatrixXd ChannelDns::u_field() const {
  Eigen::MatrixXd u;
  fft_inverse(apply_y(psih_, d1t_), u);
  return u;
}

Eigen::MatrixXd ChannelDns::v_field() const {
  Eigen::MatrixXd v;
  fft_inverse((cdouble(0, -1) * k_.cast<cdouble>()).asDiagonal() * psih_, v);
  return v;
}

Eigen::MatrixXd ChannelDns::zeta_field() const {
  Eigen::MatrixXcd zh = apply_y(psih_, d2t_);
  zh -= k_.array().square().matrix().asDiagonal() * psih_;
  Eigen::MatrixXd z;
  fft_inverse(zh, z);
  return z;
}

void ChannelDns::add_wall_correction(const Eigen::VectorXd& dg) {
  require(dg.size() == nx_, "cfd: wall correction has the wrong size");
  Eigen::MatrixXcd dh;
  fft_forward(Eigen::MatrixXd(dg), dh);
  if (!last_bdf2_) need_sbdf1();
  const auto& s = last_bdf2_ ? s2_ : s1_;
  for (int m = 0; m <= kmax_; ++m) psih_.row(m) += dh(m, 0) * s[m].wall.transpose();
  state_changed();
  g_ += dg;
  gh_ += dh.col(0);
}

Eigen::VectorXd ChannelDns::wall_shear_response(const Eigen::VectorXd& dg, bool bdf2,
                                                const std::vector<double>& xs) const {
  Eigen::MatrixXcd dh;
  fft_forward(Eigen::MatrixXd(dg), dh);
  if (!bdf2) need_sbdf1();
  const auto& s = bdf2 ? s2_ : s1_;
  Eigen::VectorXcd th = Eigen::VectorXcd::Zero(nk_);
  for (int m = 0; m <= kmax_; ++m) th(m) = dh(m, 0) * (d2_.row(ny_ - 1).cast<cdouble>() * s[m].wall)(0);
  if (xs.empty()) {
    Eigen::MatrixXd t;
    fft_inverse(th, t);
    return t.col(0);
  }
  Eigen::VectorXd r(xs.size());
  for (std::size_t q = 0; q < xs.size(); ++q) {
    double sum = th(0).real();
    for (int m = 1; m <= kmax_; ++m) sum += 2.0 * std::real(th(m) * std::exp(cdouble(0, k_(m) * xs[q])));
    r(q) = sum / nx_;
  }
  return r;
}

ChannelDns::State ChannelDns::state() const {
  return State{t_, step_, have_prev_, last_bdf2_, psih_, zetah_prev_, nh_prev_, g_};
}

void ChannelDns::restore(const State& s) {
  require(s.psih.rows() == nk_ && s.psih.cols() == ny_, "cfd: checkpoint grid does not match the configuration");
  t_ = s.t;
  step_ = s.step;
  have_prev_ = s.have_prev;
  last_bdf2_ = s.last_bdf2;
  psih_ = s.psih;
  state_changed();
  zetah_prev_ = s.zetah_prev;
  nh_prev_ = s.nh_prev;
  set_lower_wall(s.g);
}

}  // namespace hinflow::cfd
