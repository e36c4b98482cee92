// hinflow::cfd::ChannelDns::FastKernel — the fast time step (StepKernel::Fast, the default).
//
// Same discretisation and the same arithmetic as the reference step of solver.cpp; what changes is
// how it is computed:
//   * FFTW 3 real-to-complex / complex-to-real plans for the x-transforms (Eigen's unsupported
//     FFT module before), planned with FFTW_ESTIMATE so that the plan, and hence every bit of
//     the answer, is the same in every process (a restarted run must continue bit-identically;
//     FFTW_MEASURE picks plans by timing).
//   * Spectral work only on the K = Nx/3 + 1 modes that the 2/3 rule keeps (the reference ran
//     the y-GEMMs over all Nx/2 + 1 rows).
//   * The y-derivatives psi_y, psi_yy (one GEMM with [D1^T D2^T]) and zeta_y (a second GEMM, in
//     spectral space instead of on the Nx physical rows) by BLAS dgemm on blocks of 16 modes:
//     Eigen's GEMM runs at SSE2 width in this build, OpenBLAS picks the CPU's kernels at run
//     time.
//   * Per grid line y_j, the five inverse transforms (u, v, zeta, zeta_x, zeta_y), the products
//     -u zeta_x - v zeta_y, the fringe forcing and the forward transform run back to back, so
//     the line's physical data (6 x Nx doubles) stays in cache instead of six Nx x Ny arrays
//     going through memory.
//   * Per-mode solves by BLAS zgemv on the parity blocks; the SBDF2 history is updated in place.
//   * One OpenMP region per step with three phases (blocks of modes, grid lines, modes) over a
//     FIXED partition: every block, line and mode is computed by the same calls whatever the
//     number of threads, so the answer does not depend on it (tested). The blocks are dealt
//     statically, so a thread works on the same contiguous range of modes in phases A and C and
//     of lines in phase B in every step: the data it writes in one step's phase C are in its own
//     cache when its phase A reads them in the next, instead of in the other core's. Measured
//     (paired runs, 1536 x 65, 2 threads): 1.75 ms per step against 2.2 ms with the blocks dealt
//     dynamically, which moved each block to whichever thread was free and spent the difference
//     on cache-to-cache transfers; phases A and B then ran only 1.2x faster on 2 threads than on 1.
// Threads: BLAS is made single-threaded (numerics::blas_single_threaded), the OpenMP threads are
// the only ones.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>

#include <fftw3.h>

#include "hinflow/cfd/solver.hpp"
#include "hinflow/io/error.hpp"
#include "hinflow/numerics/blas.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace hinflow::cfd {
namespace {

// FFTW's planner is not thread-safe; solvers may be built concurrently (bench_cfd's parallel runs).
std::mutex& planner_mutex() {
  static std::mutex m;
  return m;
}

template <class T>
T* aligned_alloc_zero(std::size_t n) {
  void* p = fftw_malloc(n * sizeof(T) + 64);
  require(p != nullptr, "cfd: out of memory for the solver's work arrays");
  std::memset(p, 0, n * sizeof(T) + 64);
  return static_cast<T*>(p);
}

int round_up(int n, int m) { return (n + m - 1) / m * m; }

constexpr int kRowBlock = 16;   // modes per GEMM block (phase A)
constexpr int kModeBlock = 8;   // modes per block of the solves (phase C)

}  // namespace

class ChannelDns::FastKernel {
 public:
  explicit FastKernel(const ChannelDns& d);
  ~FastKernel();
  FastKernel(const FastKernel&) = delete;
  FastKernel& operator=(const FastKernel&) = delete;

  /// One SBDF step: psih_, zetah_prev_, nh_prev_ of d are updated in place.
  void step(ChannelDns& d, bool bdf2);
  /// One line: spec[0..nk) = unnormalised r2c of phys[0..nx), modes > kmax set to zero.
  void forward(const double* phys, cdouble* spec) const;
  /// One line: phys = (1/nx) c2r of spec[0..nk) (modes > kmax ignored).
  void inverse(const cdouble* spec, double* phys) const;

 private:
  int nx_, ny_, nk_, nkeep_, ldk_, ldx_, threads_, nblocks_, nmblocks_;
  fftw_plan c2r_ = nullptr, r2c_ = nullptr;
  cdouble* cat_ = nullptr;  // [u_hat | psi_yy_hat], each ldk x ny
  cdouble *bu_ = nullptr, *byy_ = nullptr, *bv_ = nullptr, *bz_ = nullptr, *bzx_ = nullptr, *bzy_ = nullptr;
  cdouble* bn_ = nullptr;   // forward transform of the explicit terms
  cdouble* zcur_ = nullptr; // zeta_hat of the current state (kept for the right-hand side)
  std::vector<double*> lines_;    // per thread: 6 physical lines of ldx doubles
  std::vector<cdouble*> small_;   // per thread: right-hand side and parity vectors (5 x ny)
  std::vector<double> dcat_, d1t_, k_;
};

ChannelDns::FastKernel::FastKernel(const ChannelDns& d) {
  numerics::blas_single_threaded();
  nx_ = d.nx_;
  ny_ = d.ny_;
  nk_ = d.nk_;
  nkeep_ = d.kmax_ + 1;
  ldk_ = round_up(nk_, 4);  // 64-byte column starts: every column has the planning alignment
  ldx_ = round_up(nx_, 8);
#ifdef _OPENMP
  threads_ = omp_get_max_threads();
#else
  threads_ = 1;
#endif
  nblocks_ = (nkeep_ + kRowBlock - 1) / kRowBlock;
  nmblocks_ = (nkeep_ + kModeBlock - 1) / kModeBlock;
  const std::size_t cs = std::size_t(ldk_) * ny_;
  cat_ = aligned_alloc_zero<cdouble>(2 * cs);
  bu_ = cat_;
  byy_ = cat_ + cs;
  bv_ = aligned_alloc_zero<cdouble>(cs);
  bz_ = aligned_alloc_zero<cdouble>(cs);
  bzx_ = aligned_alloc_zero<cdouble>(cs);
  bzy_ = aligned_alloc_zero<cdouble>(cs);
  bn_ = aligned_alloc_zero<cdouble>(cs);
  zcur_ = aligned_alloc_zero<cdouble>(cs);
  for (int t = 0; t < threads_; ++t) {
    lines_.push_back(aligned_alloc_zero<double>(6 * std::size_t(ldx_)));
    small_.push_back(aligned_alloc_zero<cdouble>((kModeBlock + 4) * std::size_t(ny_)));
  }
  dcat_.resize(std::size_t(ny_) * 2 * ny_);
  d1t_.assign(d.d1t_.data(), d.d1t_.data() + d.d1t_.size());
  std::copy(d.d1t_.data(), d.d1t_.data() + d.d1t_.size(), dcat_.begin());
  std::copy(d.d2t_.data(), d.d2t_.data() + d.d2t_.size(), dcat_.begin() + d.d1t_.size());
  k_.assign(d.k_.data(), d.k_.data() + d.k_.size());
  std::lock_guard<std::mutex> lock(planner_mutex());
  c2r_ = fftw_plan_dft_c2r_1d(nx_, reinterpret_cast<fftw_complex*>(bu_), lines_[0], FFTW_ESTIMATE | FFTW_DESTROY_INPUT);
  r2c_ = fftw_plan_dft_r2c_1d(nx_, lines_[0], reinterpret_cast<fftw_complex*>(bn_), FFTW_ESTIMATE);
  require(c2r_ != nullptr && r2c_ != nullptr, "cfd: FFTW could not plan the x-transforms");
}

ChannelDns::FastKernel::~FastKernel() {
  {
    std::lock_guard<std::mutex> lock(planner_mutex());
    if (c2r_) fftw_destroy_plan(c2r_);
    if (r2c_) fftw_destroy_plan(r2c_);
  }
  for (void* p : {static_cast<void*>(cat_), static_cast<void*>(bv_), static_cast<void*>(bz_), static_cast<void*>(bzx_),
                  static_cast<void*>(bzy_), static_cast<void*>(bn_), static_cast<void*>(zcur_)})
    fftw_free(p);
  for (double* p : lines_) fftw_free(p);
  for (cdouble* p : small_) fftw_free(p);
}

void ChannelDns::FastKernel::forward(const double* phys, cdouble* spec) const {
  double* in = static_cast<double*>(fftw_malloc(sizeof(double) * std::size_t(ldx_)));
  cdouble* out = static_cast<cdouble*>(fftw_malloc(sizeof(cdouble) * std::size_t(ldk_)));
  std::copy(phys, phys + nx_, in);
  fftw_execute_dft_r2c(r2c_, in, reinterpret_cast<fftw_complex*>(out));
  for (int m = 0; m < nk_; ++m) spec[m] = m < nkeep_ ? out[m] : cdouble(0.0);
  fftw_free(in);
  fftw_free(out);
}

void ChannelDns::FastKernel::inverse(const cdouble* spec, double* phys) const {
  cdouble* in = static_cast<cdouble*>(fftw_malloc(sizeof(cdouble) * std::size_t(ldk_)));
  double* out = static_cast<double*>(fftw_malloc(sizeof(double) * std::size_t(ldx_)));
  for (int m = 0; m < nk_; ++m) in[m] = m < nkeep_ ? spec[m] : cdouble(0.0);
  fftw_execute_dft_c2r(c2r_, reinterpret_cast<fftw_complex*>(in), out);
  const double s = 1.0 / nx_;
  for (int i = 0; i < nx_; ++i) phys[i] = s * out[i];
  fftw_free(in);
  fftw_free(out);
}

void ChannelDns::FastKernel::step(ChannelDns& d, bool bdf2) {
  const int nx = nx_, ny = ny_, nk = nk_, K = nkeep_, ldk = ldk_;
  cdouble* P = d.psih_.data();  // nk x ny, rows >= K are zero
  cdouble* zprev = d.zetah_prev_.data();
  cdouble* nprev = d.nh_prev_.data();
  const cdouble* gh = d.gh_.data();
  const auto& ops = bdf2 ? d.s2_ : d.s1_;
  const double dt = d.opt_.dt;
  const bool fringe = d.opt_.fringe.enabled && !d.fringe_idx_.empty();
  std::vector<cdouble> rot;
  for (const auto& md : d.inflow_) rot.push_back(std::exp(cdouble(0, -md.omega * d.t_)));
  const int nfr = int(d.fringe_idx_.size()), nmodes = int(d.fringe_zeta_.size());

#pragma omp parallel num_threads(threads_)
  {
#ifdef _OPENMP
    const int tid = omp_get_thread_num();
#else
    const int tid = 0;
#endif
    // Phase A (blocks of 16 modes): psi_y, psi_yy by one GEMM with [D1^T D2^T]; zeta = psi_yy - k^2 psi,
    // v = -i k psi, zeta_x = i k zeta; zeta_y by a second GEMM.
#pragma omp for schedule(static)
    for (int b = 0; b < nblocks_; ++b) {
      const int r0 = b * kRowBlock, rows = std::min(kRowBlock, K - r0);
      const int m2 = 2 * rows, n2 = 2 * ny, lda = 2 * nk, ldc = 2 * ldk;
      const double one = 1.0, zero = 0.0;
      dgemm_("N", "N", &m2, &n2, &ny, &one, reinterpret_cast<const double*>(P + r0), &lda, dcat_.data(), &ny, &zero,
             reinterpret_cast<double*>(cat_ + r0), &ldc, 1, 1);
      for (int j = 0; j < ny; ++j) {
        const std::size_t cp = std::size_t(j) * nk, cb = std::size_t(j) * ldk;
        for (int m = r0; m < r0 + rows; ++m) {
          const double k = k_[std::size_t(m)];
          const cdouble p = P[cp + m];
          const cdouble zh = byy_[cb + m] - (k * k) * p;
          zcur_[cb + m] = zh;
          bz_[cb + m] = zh;
          bv_[cb + m] = cdouble(k * p.imag(), -k * p.real());     // -i k psi
          bzx_[cb + m] = cdouble(-k * zh.imag(), k * zh.real());  //  i k zeta
        }
      }
      const int ldz = 2 * ldk;
      dgemm_("N", "N", &m2, &ny, &ny, &one, reinterpret_cast<const double*>(bz_ + r0), &ldz, d1t_.data(), &ny, &zero,
             reinterpret_cast<double*>(bzy_ + r0), &ldz, 1, 1);
    }

    // Phase B (grid lines y_j): five inverse transforms, products, fringe forcing, forward transform.
    double* lu = lines_[std::size_t(tid)];
    double *lv = lu + ldx_, *lz = lv + ldx_, *lzx = lz + ldx_, *lzy = lzx + ldx_, *ln = lzy + ldx_;
#pragma omp for schedule(static)
    for (int j = 0; j < ny; ++j) {
      const std::size_t cb = std::size_t(j) * ldk;
      const std::pair<cdouble*, double*> io[5] = {{bu_, lu}, {bv_, lv}, {bz_, lz}, {bzx_, lzx}, {bzy_, lzy}};
      for (const auto& [src, dst] : io) {
        std::fill(src + cb + K, src + cb + nk, cdouble(0.0));  // c2r overwrites its input: restore the 2/3-rule zeros
        fftw_execute_dft_c2r(c2r_, reinterpret_cast<fftw_complex*>(src + cb), dst);
      }
      const double s = 1.0 / nx, s2 = s * s;
      for (int i = 0; i < nx; ++i) ln[i] = -(lu[i] * lzx[i] + lv[i] * lzy[i]) * s2;  // base-flow terms are implicit
      if (fringe) {
        // fringe forcing lambda (zeta_in - zeta), zeta_in = Re sum_modes F e^{-i omega t}
        for (int q = 0; q < nfr; ++q) {
          const int i = d.fringe_idx_[std::size_t(q)];
          double target = 0;
          for (int md = 0; md < nmodes; ++md) target += std::real(d.fringe_zeta_[std::size_t(md)](q, j) * rot[std::size_t(md)]);
          ln[i] += d.lam_(i) * (target - s * lz[i]);
        }
      }
      fftw_execute_dft_r2c(r2c_, ln, reinterpret_cast<fftw_complex*>(bn_ + cb));
    }

    // Phase C (blocks of 8 modes): SBDF right-hand side and history update in place (read along the
    // modes of a block, i.e. contiguously), then the parity-split solve of each mode.
    cdouble* b = small_[std::size_t(tid)];  // kModeBlock x ny, mode-major
    cdouble *be = b + std::size_t(kModeBlock) * ny, *bo = be + ny, *pe = bo + ny, *po = pe + ny;
    const int h = ny / 2, c = ny % 2, he = h + c, inc = 1;
    const cdouble one(1.0), zero(0.0);
    const double r2dt = 1.0 / (2.0 * dt), rdt = 1.0 / dt;
#pragma omp for schedule(static)
    for (int mb = 0; mb < nmblocks_; ++mb) {
      const int m0 = mb * kModeBlock, mm = std::min(kModeBlock, K - m0);
      for (int j = 0; j < ny; ++j) {
        const std::size_t ip = std::size_t(j) * nk + m0, ib = std::size_t(j) * ldk + m0;
        for (int q = 0; q < mm; ++q) {
          const cdouble z = zcur_[ib + q], n = bn_[ib + q];
          b[std::size_t(q) * ny + j] = bdf2 ? (4.0 * z - zprev[ip + q]) * r2dt + 2.0 * n - nprev[ip + q] : z * rdt + n;
          zprev[ip + q] = z;
          nprev[ip + q] = n;
        }
      }
      for (int q = 0; q < mm; ++q) {
        const int m = m0 + q;
        cdouble* bq = b + std::size_t(q) * ny;
        bq[0] = 0.0;
        bq[ny - 1] = gh[m];
        for (int j = 0; j < h; ++j) {
          be[j] = 0.5 * (bq[j] + bq[ny - 1 - j]);
          bo[j] = 0.5 * (bq[j] - bq[ny - 1 - j]);
        }
        if (c) be[h] = bq[h];
        const ModeOperator& op = ops[std::size_t(m)];
        zgemv_("N", &he, &he, &one, op.even.data(), &he, be, &inc, &zero, pe, &inc, 1);
        zgemv_("N", &h, &h, &one, op.odd.data(), &h, bo, &inc, &zero, po, &inc, 1);
        for (int j = 0; j < h; ++j) {
          bq[j] = pe[j] + po[j];
          bq[ny - 1 - j] = pe[j] - po[j];
        }
        if (c) bq[h] = pe[h];
      }
      for (int j = 0; j < ny; ++j) {
        const std::size_t ip = std::size_t(j) * nk + m0;
        for (int q = 0; q < mm; ++q) P[ip + q] = b[std::size_t(q) * ny + j];
      }
    }
  }
}

// ---- the parts of ChannelDns that depend on the kernel ---------------------------------------

void ChannelDns::FastKernelDeleter::operator()(FastKernel* k) const { delete k; }

void ChannelDns::make_fast_kernel() { fast_.reset(new FastKernel(*this)); }

void ChannelDns::fast_step(bool bdf2) { fast_->step(*this, bdf2); }

void ChannelDns::fast_forward(const double* phys, cdouble* spec) const { fast_->forward(phys, spec); }

void ChannelDns::fast_inverse(const cdouble* spec, double* phys) const { fast_->inverse(spec, phys); }

}  // namespace hinflow::cfd
