#pragma once
// hinflow::channel::SpatialModes — discrete spatial modes of the 5-point recurrence.
//
// Purpose
//   Away from the panels every grid point obeys the same recurrence
//       sum_{k=-2}^{2} A_k(s) X_{n+k} = 0,
//   whose solutions are X_n = sum_j c_j lambda_j^n v_j with (lambda_j, v_j) the eigenpairs
//   of the matrix polynomial P(lambda) = sum_k A_k lambda^{k+2} (4K of them, A_{±2}
//   nonsingular). SpatialModes computes them, the residues of P(lambda)^{-1}, and splits
//   them into downstream (D) and upstream (U) modes. This gives the Green's function of the
//   infinitely long channel,
//       G_d =  sum_{j in D} lambda_j^{d+1} R_j   (d >= 0),
//       G_d = -sum_{j in U} lambda_j^{d+1} R_j   (d <  0),   R_j = v_j w_j^T / (w_j^T P'(lambda_j) v_j),
//   (contour integral of lambda^{n+1} P(lambda)^{-1} around the origin and the D modes), and
//   the discrete Tollmien–Schlichting wavenumber of the x-discretisation.
// Method
//   Block companion linearisation of the monic A_2^{-1} P, ZGEEV with left and right
//   eigenvectors; R_j from the left/right eigenvectors of the companion matrix (its (1,4)
//   resolvent block is P^{-1}A_2). Classification (Briggs–Bers): for Re s -> +inf exactly 2K
//   eigenvalues lie inside the unit circle, and none crosses it while Re s exceeds the
//   largest temporal growth rate; the causal D set at Re s = 0 is the continuation of those
//   2K. Modes far from the unit circle keep their side; for those near it (the growing TS
//   mode, and the slowly decaying grid-scale saw-tooth modes lambda ~ -1 of central
//   differences, which on coarse grids come closer to the circle than the TS mode) the sign
//   of d|lambda|/d(Re s) decides. The count 2K is checked; a failure throws.
// References
//   Gohberg, Lancaster & Rodman, Matrix Polynomials (1982) for the residue formula;
//   Briggs (1964), Bers (1983) for the causality criterion.
#include <complex>

#include <Eigen/Dense>

#include "hinflow/channel/model.hpp"

namespace hinflow::channel {

class SpatialModes {
 public:
  SpatialModes(const ChannelModel& model, int parity, cd s);  // std::runtime_error if the causal split fails
  int count() const { return static_cast<int>(lambda_.size()); }
  const Eigen::VectorXcd& lambda() const { return lambda_; }
  bool downstream(int j) const { return down_[static_cast<std::size_t>(j)]; }
  /// rho_j (row j, length K): R_j r = v_j (rho_j . r).
  const Eigen::MatrixXcd& rho() const { return rho_; }
  /// gamma_j = c^T v_j: wall shear of mode j.
  const Eigen::VectorXcd& gamma() const { return gamma_; }
  const Eigen::MatrixXcd& vectors() const { return v_; }
  /// The downstream mode with the largest |lambda| (the TS mode where it exists).
  int least_stable_downstream() const;
  /// Wavenumber in the convention of Orr–Sommerfeld, exp(i(alpha x - omega t)), omega = Im s:
  /// lambda = exp(-i conj(alpha) delta) for the paper's exp(+j omega t) responses.
  cd alpha(int j) const;
  /// |lambda_{2K+1}| / |lambda_{2K}| (sorted moduli): the separation of D and U.
  double gap() const { return gap_; }
  /// d ln|lambda_j| / d(Re s): negative for downstream modes near the unit circle.
  double drift(int j) const { return drift_(j); }

 private:
  Eigen::VectorXcd lambda_, gamma_;
  Eigen::VectorXd drift_;
  Eigen::MatrixXcd rho_, v_;
  std::vector<bool> down_;
  double delta_ = 0, gap_ = 0;
};

}  // namespace hinflow::channel
