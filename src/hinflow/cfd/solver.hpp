#pragma once
// hinflow::cfd::ChannelDns — nonlinear 2-D Navier–Stokes solver of the channel
// (paper Section III-C, eqs. (27)–(30)).
//
// Purpose
//   Integrates the streamfunction form of the 2-D incompressible Navier–Stokes
//   equations, eq. (27),
//       d/dt lap(psi) + u d/dx lap(psi) + v d/dy lap(psi) = (1/Re) lap^2(psi),
//       (u, v) = (dpsi/dy, -dpsi/dx)                                           eq. (28)
//   on x in [0, Lx), y in [-1, 1], written for the perturbation psi' = psi - psi_B of
//   plane Poiseuille flow psi_B = y - y^3/3 (U = 1 - y^2, lap psi_B = -2y):
//       d zeta/dt = -(U + u) zeta_x - v (zeta_y - 2) + (1/Re) lap(zeta) + F,
//       zeta = lap(psi'),
//   with the wall conditions psi' = g(x, t), psi'_y = 0 at y = -1 (transpiration,
//   eq. (29): g = sum q_p(t) l_p(x), or -int v_w dx for the proportional law) and
//   psi' = psi'_y = 0 at y = 1 (eq. (30)). Since psi' is the perturbation, the
//   undisturbed Poiseuille flow is the exact discrete steady state (psi' = 0).
//
// Formulation and discretisation (design choices, see solver.cpp for details)
//   - x: Fourier collocation (spectral, Nx points, 2/3 de-aliasing). The NON-PERIODIC
//     channel is obtained with a fringe region (Spalart 1988; Nordström, Nordin &
//     Henningson, SIAM J. Sci. Comput. 20, 1999): the physical channel is x in [0, L];
//     on [L, Lx) a forcing F = lambda(x) (zeta_in - zeta) damps everything leaving the
//     channel and imposes the inflow state (Poiseuille plus the inlet Orr–Sommerfeld
//     modes of eq. (31)) at x = 0 = Lx. This is the outflow treatment (no reflection
//     at an artificial boundary; the residual reflection is measured in the tests) and
//     the inflow condition at once. With the fringe switched off the solver is the
//     periodic-in-x verification mode.
//   - y: Chebyshev collocation on Ny Gauss–Lobatto points (spectral).
//   - time: IMEX SBDF2 (Ascher, Ruuth & Wetton, SIAM J. Numer. Anal. 32, 1995): BDF2 for
//     the LINEAR terms — viscosity AND the advection by the base flow (U zeta_x, U'' v),
//     i.e. the whole linearised (Orr–Sommerfeld) operator is implicit — and second-order
//     extrapolation 2N^n - N^{n-1} of the nonlinear perturbation terms and the fringe
//     forcing; the first step is SBDF1. Second order in time. Why the base-flow advection
//     is implicit: the explicit part of SBDF2 is unstable on the imaginary axis
//     (|zeta| = 1.011 per step at k U dt = 0.33), which destroyed the fringe runs when the
//     advection by U was explicit; implicit, only the small perturbation advection remains
//     explicit.
//   - implicit solve: for every Fourier mode k the 4th-order problem
//       [3/(2dt) L_k - (1/Re) L_k^2 + ik (U L_k + 2)] psi = r,  L_k = D^2 - k^2,  4 wall conditions,
//     is written as the coupled collocation system in (psi, zeta) (Helmholtz for zeta at
//     the interior nodes, Poisson zeta = L_k psi at the interior nodes, psi and psi_y at
//     both walls — the influence-matrix idea without a separate tau correction) and its
//     solution operator S_k (Ny x Ny, complex) is precomputed once. A step costs a few FFTs,
//     a few GEMMs with the Chebyshev matrices and one Ny x Ny matrix-vector product per
//     mode: O(Nx Ny^2), no sparse factorisation, no iteration. The baseline it replaces —
//     one sparse direct LU of the same systems, factorised once, a substitution per step —
//     is kept as DnsOptions::implicit = ImplicitSolve::SparseLu (config cfd.implicit_solve =
//     "sparse_lu") and timed against it in bench/bench_cfd.cpp.
//
// Errors
//   InputError for non-physical options (names the option); the step never throws:
//   use finite() / max_abs() to detect divergence.
//
// References
//   Baramov, Tutty & Rogers, IEEE TCST 12(5), 2004, eqs. (27)–(31).
//   Nordström, Nordin & Henningson, SIAM J. Sci. Comput. 20 (1999) 1365–1393 (fringe).
//   Ascher, Ruuth & Wetton, SIAM J. Numer. Anal. 32 (1995) 797–823 (SBDF2).
#include <complex>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <memory>

namespace hinflow::cfd {

using cdouble = std::complex<double>;

/// The fringe (buffer) region that makes the Fourier domain non-periodic.
struct FringeOptions {
  bool enabled = true;     ///< false: periodic channel (verification mode)
  double length = 8.0 * 3.14159265358979323846;  ///< fringe length appended after x = L
  double rise = 0.6;       ///< fraction of the fringe over which lambda rises (smooth step)
  double fall = 0.2;       ///< fraction over which lambda falls back to 0 before x = Lx
  double strength = 1.0;   ///< lambda_max (1/time); explicit: strength * dt must be < ~1
};

/// How the implicit (psi, zeta) systems of a step are solved.
///   Precomputed: per Fourier mode and y-parity, the inverse S_k is formed once; a step costs one
///                small matrix-vector product per mode (the default, see the file comment).
///   SparseLu:    the baseline ("a sparse direct solve per step"): all modes' coupled
///                collocation systems are assembled into one sparse matrix, factorised once by a
///                general sparse direct LU (Eigen's supernodal SparseLU, COLAMD ordering), and
///                every step is one forward/back substitution with that factorisation. Same
///                discretisation, same answers (to round-off, tested); only slower.
enum class ImplicitSolve { Precomputed, SparseLu };

/// How a step (explicit terms, transforms, per-mode solves) is computed; both give the same
/// discretisation and the same answers to round-off (tests/cfd/test_kernel.cpp: <= 1e-10 after
/// 100 steps; measured ~1e-14).
///   Fast:      FFTW real-to-complex plans for the x-transforms, only the 2/3-rule modes in
///              spectral space, y-derivatives as BLAS GEMMs on blocks of modes, the five inverse
///              transforms, the products, the fringe forcing and the forward transform fused per
///              grid line y_j (the data of one line stays in cache), per-mode solves by BLAS
///              zgemv; one OpenMP region per step over blocks of modes / grid lines with a fixed
///              partition, so the answer does not depend on the number of threads (the default).
///   Reference: the first step kernel (Eigen's FFT module, Eigen GEMMs, physical-space
///              zeta_y), kept unchanged as the baseline that bench/bench_cfd.cpp times the fast
///              step against in the same run, and as the second method of the equivalence test.
///              Also used by ImplicitSolve::SparseLu.
enum class StepKernel { Fast, Reference };

struct DnsOptions {
  double re = 1.0e4;   ///< Reynolds number (centre-line velocity, half height)
  double dt = 0.025;   ///< time step
  double length = 60.0 * 3.14159265358979323846;  ///< physical channel length L (fringe excluded)
  int nx = 1536;       ///< Fourier points over Lx = L + fringe length (even)
  int ny = 65;         ///< Chebyshev–Lobatto points in y (odd or even, >= 9)
  FringeOptions fringe;
  int threads = 0;     ///< OpenMP threads, 0: default
  ImplicitSolve implicit = ImplicitSolve::Precomputed;
  StepKernel kernel = StepKernel::Fast;  ///< Reference with ImplicitSolve::SparseLu (forced)
};

/// One inlet disturbance mode of eq. (31): psi_1 = Re[amplitude phi(y) exp(i(alpha x - omega t))].
/// phi and its second derivative are given at the solver's Chebyshev nodes (ChannelDns::y()).
struct InflowMode {
  cdouble alpha;          ///< complex wavenumber (spatial mode)
  double omega = 0;       ///< real frequency
  cdouble amplitude{1, 0};
  Eigen::VectorXcd phi;   ///< phi(y_j)
  Eigen::VectorXcd phi2;  ///< phi''(y_j)
};

class ChannelDns {
 public:
  /// Purpose: set up grids, operators and the per-mode solution operators.
  /// Errors: InputError naming the option (re, dt, nx, ny, length, fringe.*).
  explicit ChannelDns(const DnsOptions& opt);
  ChannelDns(ChannelDns&&) noexcept = default;
  ChannelDns& operator=(ChannelDns&&) noexcept = default;
  ChannelDns(const ChannelDns&) = delete;  // owns FFTW plans and per-thread work space
  ChannelDns& operator=(const ChannelDns&) = delete;

  const DnsOptions& options() const { return opt_; }
  int nx() const { return nx_; }
  int ny() const { return ny_; }
  int nk() const { return nk_; }
  double lx() const { return lx_; }              ///< Fourier period (L + fringe)
  const Eigen::VectorXd& x() const { return x_; }  ///< x_i = i Lx/Nx
  const Eigen::VectorXd& y() const { return y_; }  ///< y_j = cos(pi j/(Ny-1)), y_0 = 1
  const Eigen::VectorXd& fringe_lambda() const { return lam_; }
  double time() const { return t_; }
  long step_count() const { return step_; }

  /// Purpose: change the Reynolds number during a run (cfd.reynolds_drift). Rebuilds everything
  ///   that depends on nu = 1/Re: the SBDF2 per-mode solution operators (and, for
  ///   ImplicitSolve::SparseLu, their sparse LU factors) at once, the SBDF1 ones (the start-up step
  ///   after set_state / restore, and its wall response) when first needed. The fast kernel reads the operators from
  ///   the solver at every step and holds no nu-dependent data; the wall-shear cache depends on the
  ///   state only. The state (psi', the SBDF history zeta^{n-1}, N^{n-1}, the wall value) is kept,
  ///   and so is the base flow: the solver integrates the perturbation of U = 1 - y^2, the laminar
  ///   profile at EVERY Re (the Poiseuille profile scaled by the centre-line velocity does not
  ///   depend on nu; only the pressure gradient that drives it, 2/Re, does, and it does not enter
  ///   the vorticity equation), so psi' = 0 stays the exact steady state and a change of Re changes
  ///   only the viscous term (1/Re) lap(zeta). The next step uses the new operators with the old
  ///   history: the explicit history N^{n-1} holds no nu, and zeta^{n-1}, zeta^n are states, so the
  ///   step is the SBDF2 step of the equation with the new nu (first order in the jump of nu only).
  ///   The inlet modes are not changed here (ClosedLoop re-solves them; see loop.hpp).
  /// Errors: InputError ("cfd.reynolds_drift.re") for re <= 0 or not finite.
  void set_reynolds(double re);
  double reynolds() const { return opt_.re; }

  /// Inlet disturbances imposed by the fringe (ignored when the fringe is off).
  void set_inflow(std::vector<InflowMode> modes);

  /// Sets psi' (Nx x Ny, physical, column j = y_j) at time t; restarts the time stepping (SBDF1 next).
  void set_state(const Eigen::MatrixXd& psi, double t);
  /// psi' on the grid (Nx x Ny).
  Eigen::MatrixXd psi() const;
  /// Fourier coefficients of psi' (Nk x Ny), unnormalised FFT convention.
  const Eigen::MatrixXcd& psi_hat() const { return psih_; }

  /// Lower-wall value g(x_i) of psi' (Nx) for the NEXT step (eq. (29), psi = q l(x)).
  void set_lower_wall(const Eigen::VectorXd& g);
  const Eigen::VectorXd& lower_wall() const { return g_; }

  /// Advances one step dt.
  void step();

  /// Implicit wall feedback (controllers in the loop). The step is linear in the lower-wall
  /// value, so after step() a change dg of the wall value at t^{n+1} is added exactly by
  /// superposition: psi_hat(m, :) += dg_hat(m) S_m(:, wall). add_wall_correction() does that;
  /// wall_shear_response() gives the change of the wall shear at the points xs (grid when
  /// empty) that a wall change dg causes in a step of the given kind (SBDF2 or the SBDF1
  /// start-up step). Together they let the driver solve the feedback law and the flow
  /// simultaneously at t^{n+1} (explicit feedback of wall shear to transpiration is unstable:
  /// the shear answers a sudden wall change like a Stokes layer, ~ dg / (nu dt)).
  void add_wall_correction(const Eigen::VectorXd& dg);
  Eigen::VectorXd wall_shear_response(const Eigen::VectorXd& dg, bool bdf2, const std::vector<double>& xs) const;
  /// True when the next step() is an SBDF2 step (false: SBDF1 start-up).
  bool next_step_bdf2() const { return have_prev_; }
  bool last_step_bdf2() const { return last_bdf2_; }

  /// Lower-wall shear perturbation d u'/dy(x_i, -1) = psi'_yy (Nx).
  Eigen::VectorXd wall_shear() const;
  /// Same at arbitrary x (spectral interpolation), for point sensors.
  double wall_shear_at(double x) const;
  /// Point sensors at fixed positions: the interpolation weights e^{i k_m x_s} computed once
  /// (wall_probe), then wall_shear_at(probe) costs one dot product per sensor. The wall-shear
  /// coefficients are computed once per state and cached (wall_shear, wall_shear_at); the cache
  /// makes these const functions unsafe to call from several threads on one solver.
  struct WallProbe {
    std::vector<double> x;
    Eigen::MatrixXcd w;  ///< (kmax + 1) x sensors: e^{i k_m x_s}
  };
  WallProbe wall_probe(const std::vector<double>& xs) const;
  Eigen::VectorXd wall_shear_at(const WallProbe& probe) const;
  /// Wall-normal velocity at the lower wall, v_w = -dg/dx (Nx).
  Eigen::VectorXd wall_velocity() const;
  /// Velocity perturbation fields (Nx x Ny) for output.
  Eigen::MatrixXd u_field() const;
  Eigen::MatrixXd v_field() const;
  Eigen::MatrixXd zeta_field() const;

  /// True when every coefficient of the state is finite.
  bool finite() const { return psih_.allFinite(); }

  /// Complete time-stepping state, for bit-identical checkpoints.
  struct State {
    double t = 0;
    long step = 0;
    bool have_prev = false, last_bdf2 = false;
    Eigen::MatrixXcd psih, zetah_prev, nh_prev;
    Eigen::VectorXd g;
  };
  State state() const;
  void restore(const State& s);

 private:
  // Per-mode solution operator, split by y-parity (the operator commutes with y -> -y:
  // U is even): even block (h + c) x (h + c), odd block h x h, h = Ny/2, c = Ny odd; plus the
  // full column answering a unit lower-wall value (for the implicit wall feedback).
  struct ModeOperator {
    Eigen::MatrixXcd even, odd;
    Eigen::VectorXcd wall;
  };
  class FastKernel;  // solver_fast.cpp
  struct FastKernelDeleter {
    void operator()(FastKernel* k) const;
  };
  void make_fast_kernel();

  void fast_step(bool bdf2);
  void fast_forward(const double* phys, cdouble* spec) const;
  void fast_inverse(const cdouble* spec, double* phys) const;
  void build_operators(double lambda, std::vector<ModeOperator>& s, std::vector<Eigen::Triplet<cdouble>>* sparse) const;
  const Eigen::VectorXcd& wall_shear_hat() const;
  void state_changed() { tauh_valid_ = false; }
  cdouble interior_rhs(const Eigen::MatrixXcd& zetah, const Eigen::MatrixXcd& nh, bool bdf2, int m, int j) const;
  void step_sparse_lu(const Eigen::MatrixXcd& zetah, const Eigen::MatrixXcd& nh, bool bdf2, Eigen::MatrixXcd& next) const;
  void nonlinear(Eigen::MatrixXcd& nh, Eigen::MatrixXcd& zetah) const;
  void fft_forward(const Eigen::MatrixXd& phys, Eigen::MatrixXcd& spec) const;
  void fft_inverse(const Eigen::MatrixXcd& spec, Eigen::MatrixXd& phys) const;
  Eigen::MatrixXcd apply_y(const Eigen::MatrixXcd& fh, const Eigen::MatrixXd& dT) const;

  DnsOptions opt_;
  int nx_, ny_, nk_, kmax_;
  double lx_, t_ = 0;
  long step_ = 0;
  bool have_prev_ = false, last_bdf2_ = false;
  Eigen::VectorXd x_, y_, k_, lam_, ubase_;
  Eigen::MatrixXd d1_, d2_, d1t_, d2t_;
  // SBDF2 and SBDF1 solution operators per mode. After set_reynolds the SBDF1 ones are stale until
  // first needed (need_sbdf1: the start-up step, its wall response); a cache, rebuilt in const
  // functions like the wall-shear cache (not thread-safe on one solver).
  std::vector<ModeOperator> s2_;
  mutable std::vector<ModeOperator> s1_;
  mutable bool s1_stale_ = false;
  using SparseLuSolver = Eigen::SparseLU<Eigen::SparseMatrix<cdouble>, Eigen::COLAMDOrdering<int>>;
  std::shared_ptr<SparseLuSolver> lu2_;          // ImplicitSolve::SparseLu only
  mutable std::shared_ptr<SparseLuSolver> lu1_;
  std::shared_ptr<SparseLuSolver> make_operators(double lambda, std::vector<ModeOperator>& s) const;
  void need_sbdf1() const;
  Eigen::MatrixXcd psih_, zetah_prev_, nh_prev_;
  Eigen::VectorXd g_;
  Eigen::VectorXcd gh_;
  std::vector<InflowMode> inflow_;
  std::vector<int> fringe_idx_;                 // grid points with lambda > 0
  std::vector<Eigen::MatrixXcd> fringe_zeta_;   // per mode: a (phi'' - alpha^2 phi) e^{i alpha (x - Lx)} there
  std::unique_ptr<FastKernel, FastKernelDeleter> fast_;  // StepKernel::Fast only
  mutable Eigen::VectorXcd tauh_;               // wall-shear coefficients of the current state (cache)
  mutable bool tauh_valid_ = false;
};

}  // namespace hinflow::cfd
