#pragma once
// hinflow::stability — Orr–Sommerfeld eigenproblems for plane Poiseuille flow.
//
// Purpose
//   Linear stability of U(y) = 1 - y^2, y in [-1, 1], to two-dimensional
//   perturbations psi = Re[phi(y) exp(i(alpha x - omega t))] (paper eq. (31)):
//     (U - omega/alpha)(phi'' - alpha^2 phi) - U'' phi
//         + i/(alpha Re) (phi'''' - 2 alpha^2 phi'' + alpha^4 phi) = 0,      eq. (32)
//   with phi = phi' = 0 at y = +-1. Temporal problem: alpha given (real or
//   complex), omega the eigenvalue. Spatial problem: omega given (real or complex),
//   alpha the eigenvalue; a spatial mode grows downstream when Im alpha < 0.
//
// Method (see orr_sommerfeld.cpp for details)
//   Chebyshev collocation on the N-1 interior Chebyshev–Lobatto points of order
//   N = opt.n, with the clamped representation phi = (1 - y^2) g, g a polynomial
//   of degree N vanishing at y = +-1 (so phi = phi' = 0 exactly, no spurious
//   modes). Temporal: the generalised eigenproblem A(alpha) v = omega B(alpha) v
//   (as B^{-1}A with ZGEEV, balanced). Spatial: the second-order system in (phi, chi = (D^2 - alpha^2) phi)
//   is quadratic in alpha; its companion linearisation (size 4(N-1)) gives all
//   spatial eigenvalues. The Tollmien–Schlichting (TS) mode is computed by Newton's
//   method on the temporal dispersion relation omega_temporal(alpha) = omega
//   (bordered Newton on the collocation matrix), continued from the temporal TS mode,
//   so the spatial and temporal answers agree to rounding; the companion spectrum
//   agrees with it to ~1e-12 (a second discretisation, checked in the tests).
//
// References
//   Baramov, Tutty & Rogers, IEEE TCST 12(5), 2004, eqs. (31)-(32).
//   Orszag, J. Fluid Mech. 50 (1971) 689-703 (reference eigenvalues).
//   Trefethen, Spectral Methods in MATLAB (2000), ch. 14 (clamped collocation).
//   Gaster, J. Fluid Mech. 14 (1962) (temporal -> spatial growth rates).
//
// Numerical aspects (n = 100, one core of the build machine)
//   temporal_mode ~20-30 ms, temporal_spectrum ~15-20 ms; spatial_mode(0.22) ~50 ms (~0.4-0.8 s
//   at omega = 0.6, where the branch passes near a branch point and steps are halved);
//   spatial_spectrum ~0.1 s (even/odd split: two ZGEEV of order ~200); neutral_frequencies ~1.3 s.
//   Eigenvalues are converged to ~1e-12 at Re = 1e4 for n >= 60 (rounding floor ~1e-13).
#include <complex>
#include <limits>
#include <vector>

#include <Eigen/Dense>

namespace hinflow::stability {

using cdouble = std::complex<double>;

struct OrrSommerfeldOptions {
  /// Chebyshev order N (N+1 Lobatto points, N-1 unknowns). 100 gives |d alpha| < 1e-10
  /// at Re = 1e4 (see tests/stability/test_orr_sommerfeld.cpp, ConvergenceInN). Must be >= 20.
  int n = 100;
};

/// One Orr–Sommerfeld mode. The eigenfunction is stored as Chebyshev coefficients.
struct OsMode {
  cdouble alpha, omega;  ///< wavenumber and frequency, eq. (31)
  /// Chebyshev coefficients of phi (T_0 .. T_{N+2}). Normalised so that max_y |phi'(y)| = 1
  /// (max |u| = 1, u = d psi/dy), and phased so that the lower-wall shear phi''(-1) is real
  /// and positive (phi'(-1) itself is zero by the boundary condition).
  Eigen::VectorXcd cheb;
  /// phi and its derivatives (deriv = 0..4) at y in [-1, 1]. InputError otherwise.
  cdouble phi(double y, int deriv = 0) const;
  /// |amplitude ratio| over a streamwise distance 2*pi: exp(-Im(alpha) 2 pi) (spatial modes).
  double growth_per_2pi() const;
};

class OrrSommerfeld {
 public:
  /// Purpose: set up the collocation operators for Reynolds number re (eq. (32)).
  /// Errors: InputError if re <= 0 or not finite ("re"), or opt.n < 20 or > 1000 ("n").
  explicit OrrSommerfeld(double re, OrrSommerfeldOptions opt = {});

  double re() const { return re_; }
  int n() const { return n_; }

  /// Purpose: all temporal eigenvalues omega for wavenumber alpha (real or complex; c = omega/alpha).
  /// Errors: InputError if alpha is not finite ("alpha").
  std::vector<cdouble> temporal_spectrum(cdouble alpha) const;

  /// Purpose: the least stable temporal mode (largest Im omega) at alpha, with eigenfunction.
  /// This is the TS mode for the paper's parameters; note that at Re >~ 5e4 and alpha = 1 the
  /// least stable mode is a centre mode (c_r ~ 0.99), not TS.
  /// Errors: InputError if alpha is not finite.
  OsMode temporal_mode(cdouble alpha) const;

  /// Purpose: all finite spatial eigenvalues alpha at frequency omega (real or complex),
  /// from the companion linearisation (not polished). Errors: InputError if omega not finite.
  std::vector<cdouble> spatial_spectrum(cdouble omega) const;

  /// Purpose: the Tollmien–Schlichting (TS) mode at frequency omega (real or complex).
  /// Criterion: the TS mode is the spatial branch continued from the temporal TS mode (the
  /// least stable temporal mode at alpha = 1 with phase speed c_r < 0.6, i.e. of the wall
  /// family; checked for Re = 300 .. 1e5) along the straight path
  /// omega_T(1) -> omega, by predictor–corrector continuation (steps |d omega| <= 0.01,
  /// halved on a branch jump). This branch is downstream-travelling (d alpha/d omega = 1/c_g,
  /// c_g > 0: Im alpha grows with Im omega, Briggs–Bers). The simpler "smallest Im alpha with
  /// 0 < c_r < 1" is NOT used: outside the unstable band centre modes (c_r ~ 0.9) are less
  /// damped than TS (e.g. omega = 0.30, Re = 1e4: alpha = 0.3194 + 0.0205i vs TS 1.1795 + 0.0212i).
  /// Accuracy: alpha is a root of the temporal collocation problem to ~1e-13.
  /// Errors: InputError if omega not finite or Re omega <= 0 ("omega"); std::runtime_error if
  /// the continuation loses the branch.
  OsMode spatial_mode(cdouble omega) const;

  /// Purpose: the real frequency omega whose TS mode has Re alpha = alpha_r (inlet
  /// disturbances, eq. (31) and the text after eq. (32)); returns that spatial mode.
  /// Method: Gaster's estimate from the temporal TS mode at real alpha_r, then Newton on real
  /// omega along the spatial TS branch of spatial_mode (Re alpha_TS(omega) = alpha_r).
  /// At Re = 1e4 the branch is monotone up to alpha_r ~ 1.38 (omega ~ 0.40), where it passes
  /// close to a branch point; beyond that the answer is not unique.
  /// Errors: InputError if alpha_r <= 0 or not finite ("alpha_r"); runtime_error on failure.
  OsMode spatial_mode_for_alpha_r(double alpha_r) const;

  /// Purpose: the real frequencies in [omega_min, omega_max] where the spatial TS mode is
  /// neutral (Im alpha = 0), in increasing order (empty when the flow is stable there).
  /// Method: the TS branch of spatial_mode followed on a grid of step <= 0.01; each sign change
  /// of Im alpha is refined by safeguarded Newton in omega (d alpha/d omega = 1/c_g); an
  /// extremum of Im alpha inside a cell is located and checked, so a band narrower than the
  /// grid (just above Re_c = 5772.22) is still found.
  /// Errors: InputError unless 0 < omega_min < omega_max (finite).
  std::vector<double> neutral_frequencies(double omega_min = 0.05, double omega_max = 0.6) const;

 private:
  struct Pencil {
    Eigen::MatrixXcd A, B;
  };
  Pencil pencil(cdouble alpha) const;
  Pencil pencil_derivative(cdouble alpha) const;  // dA/dalpha, dB/dalpha
  OsMode make_mode(cdouble alpha, cdouble omega, const Eigen::VectorXcd& v) const;
  struct Local {
    cdouble alpha, omega, domega_dalpha;
    Eigen::VectorXcd v;
  };
  // Temporal eigenpair near (omega_guess, v_guess) at fixed alpha (Newton), with d omega/d alpha.
  Local local_temporal(cdouble alpha, cdouble omega_guess, Eigen::VectorXcd v_guess) const;
  // Solves omega_temporal(alpha) = omega_target near alpha_guess (Newton in alpha).
  Local solve_spatial(cdouble omega_target, cdouble alpha_guess, Eigen::VectorXcd v_guess) const;
  // ZGEEV, least stable among c_r < max_cr, then Newton (with d omega/d alpha)
  Local temporal_ts(cdouble alpha, double max_cr = std::numeric_limits<double>::infinity()) const;
  Local ts_anchor() const;  // temporal TS mode at alpha = 1 (least stable with c_r < 0.6)
  Local follow_alpha(Local from, cdouble alpha_target) const;  // temporal branch continuation
  Local follow_omega(Local from, cdouble omega_target) const;  // spatial branch continuation

  double re_;
  int n_;
  Eigen::VectorXd y_;                  // interior nodes (N-1)
  Eigen::VectorXd u_, upp_;            // U and U'' at the interior nodes
  Eigen::MatrixXd d2_, d4_;            // clamped operators: phi'' and phi'''' at interior nodes
  Eigen::MatrixXd d2full_;             // plain Lobatto D^2 ((N+1)^2), for chi in the spatial system
  Eigen::MatrixXd d2wall_;             // phi'' at y = 1 and y = -1 (2 x (N-1))
  Eigen::MatrixXd to_cheb_;            // interior phi values -> Chebyshev coefficients of phi
};

}  // namespace hinflow::stability
