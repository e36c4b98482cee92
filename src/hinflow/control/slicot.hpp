#pragma once
// hinflow::control::slicot — thin Eigen wrappers around the SLICOT 5.0 routines the
// control stage uses (libslicot.so, Fortran ABI, declared by hand in slicot.cpp).
//
// Purpose
//   Each wrapper copies its inputs (SLICOT overwrites arrays), sizes the workspace
//   generously, calls the routine once and returns a named result carrying SLICOT's
//   INFO code unchanged. Interpretation of INFO (which assumption failed, whether a
//   failure is a user error) is left to the callers (hinf.cpp, norms.cpp, reduce.cpp).
// Routines
//   AB13DD  L-infinity norm of a continuous-time standard state-space system.
//   SB10FD  H-infinity (sub)optimal central controller for a given gamma.
//   AB09MD  balanced truncation of the ALPHA-stable part (square-root, JOB='B').
//   AB09ED  optimal Hankel-norm approximation of the ALPHA-stable part.
//   TB01PD  minimal realisation (JOB='M').
//   TB01ID  diagonal balancing of (A, B, C).
//   TB01KD  additive stable/unstable decomposition (block-diagonal A).
//   SB03MD  continuous Lyapunov equation A X + X A^T = scale C (Bartels-Stewart, real Schur).
//   SB16AD  frequency-weighted balancing-related controller reduction (closed-loop weights).
// References
//   SLICOT Library documentation of each routine (src/<NAME>.f, sections ARGUMENTS,
//   ERROR INDICATOR), release 5.0 as shipped by Debian (libslicot0).
#include <Eigen/Dense>

#include "hinflow/control/statespace.hpp"

namespace hinflow::control::slicot {

struct Ab13ddResult {
  double gpeak = 0.0;      ///< L-infinity norm (+inf when GPEAK(2) = 0)
  double fpeak = 0.0;      ///< peak frequency, rad/time (+inf when FPEAK(2) = 0)
  int info = 0;
};
/// AB13DD with DICO='C', JOBE='I', EQUIL='S', JOBD='D'. tol in [0, 1).
/// fpeak_guess: estimate of the peak frequency (< 0: none; +inf: infinite frequency).
Ab13ddResult ab13dd(const StateSpace& g, double tol, double fpeak_guess = -1.0);

struct Sb10fdResult {
  StateSpace controller;   ///< n states, nmeas inputs, ncon outputs (valid when info == 0)
  Eigen::Vector4d rcond = Eigen::Vector4d::Zero();
  int info = 0;
};
/// SB10FD for the plant partitioned with the last ncon inputs as controls and the last
/// nmeas outputs as measurements. tol: SB10PD transformation tolerance (<=0: sqrt(eps)).
Sb10fdResult sb10fd(const StateSpace& p, int nmeas, int ncon, double gamma, double tol);

struct ReductionCall {
  StateSpace model;
  Eigen::VectorXd hsv;     ///< Hankel singular values of the ALPHA-stable part (ns of them)
  int ns = 0;              ///< order of the ALPHA-stable part
  int iwarn = 0;
  int info = 0;
};
/// AB09MD, JOB='B' (square-root balanced truncation), ORDSEL='F', EQUIL='S'.
ReductionCall ab09md(const StateSpace& g, int order, double alpha);
/// AB09ED, ORDSEL='F', EQUIL='S'.
ReductionCall ab09ed(const StateSpace& g, int order, double alpha);

struct MinimalCall {
  StateSpace model;
  int info = 0;
};
/// TB01PD, JOB='M', EQUIL='S'; tol <= 0 selects SLICOT's default.
MinimalCall tb01pd(const StateSpace& g, double tol);

struct SplitCall {
  StateSpace model;  ///< A block-diagonal: leading ndim x ndim block ALPHA-stable, then the rest
  int ndim = 0;
  int info = 0;
};
struct LyapunovCall {
  Eigen::MatrixXd X;
  double scale = 1.0;  ///< X solves A X + X A^T = scale C (scale < 1 only to avoid overflow)
  int info = 0;        ///< n + 1: A and -A^T have (nearly) common eigenvalues, X perturbed
  Eigen::VectorXd eig_re;  ///< real parts of the eigenvalues of A (from its real Schur form)
};
/// SB03MD, DICO='C', JOB='X', FACT='N', TRANA='T'.
LyapunovCall sb03md(const Eigen::MatrixXd& A, const Eigen::MatrixXd& C);
/// TB01KD, DICO='C', STDOM='S', JOBA='G': eigenvalues with Re < alpha first.
SplitCall tb01kd(const StateSpace& g, double alpha);
/// SB16AD, DICO='C', JOBMR='B', EQUIL='S', ORDSEL='F'. g: the open-loop plant G (inputs = controller
/// outputs, outputs = controller inputs), positive feedback u = K y; weight 'N', 'O', 'I' or 'P';
/// jobc, jobo 'S' (Enns) or 'E' (stability-enhanced).
ReductionCall sb16ad(const StateSpace& g, const StateSpace& k, int order, char weight, char jobc, char jobo,
                     double alpha);
/// TB01ID, JOB='A': returns D^{-1} A D, D^{-1} B, C D (D unchanged) and the scaling.
StateSpace tb01id(const StateSpace& g, Eigen::VectorXd* scale = nullptr);

}  // namespace hinflow::control::slicot
