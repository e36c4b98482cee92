#pragma once
// hinflow::control — weighted rational fitting of frequency data.
//
// Section II-B of the paper fits each row of the k x m frequency response
// G_uz(j w) (eq. (21)) by a proper, stable rational function with a common
// denominator per row (MATLAB mu-toolbox "fitsys" in the paper), and the
// disturbance model F_2pi (eq. (25)) by a 4th-order SISO fit on [0.15, 0.3].
// Here the fitting is done by relaxed vector fitting.
//
// Data convention: a row fit takes a K x m complex matrix, data(k, j) being the
// response from input j at s = j omega[k]. Weights are one nonnegative real value
// per frequency (|W(j omega_k)|), the least-squares weight on that frequency; a
// zero weight masks a frequency out of the fit (it is still reported in RowFit::fitted).
#include <complex>
#include <limits>
#include <vector>

#include "hinflow/control/statespace.hpp"

namespace hinflow::control {

struct FitOptions {
  int iterations = 30;          ///< maximum pole-relocation iterations
  double pole_tolerance = 1e-13;///< stop when the relative pole change drops below this
  /// Also stop (converged) when the weighted error of the last `stall_window` iterates
  /// varies by less than this (relative): the poles then wander along a flat valley of the
  /// error (relaxed VF with nearly cancelling pole-zero pairs) without changing the fit.
  double error_tolerance = 1e-10;
  int stall_window = 4;
  /// Starting poles (size = order, closed under conjugation); empty: complex pairs
  /// -b/100 +- j b with b log-spaced over the fitting range (Gustavsen's choice),
  /// plus one real pole for odd orders.
  std::vector<std::complex<double>> initial_poles;
  /// fit_mimo only: starting poles of each row (warm start from a neighbouring fit, e.g. the
  /// previous point of a design study). Row i uses row_initial_poles[i] when it has exactly
  /// orders[i] entries, otherwise the default start; empty: the default start for every row.
  std::vector<std::vector<std::complex<double>>> row_initial_poles;
  double omega_min = 0.0;       ///< fitting range [omega_min, omega_max]; data outside are ignored
  double omega_max = std::numeric_limits<double>::infinity();
  bool strictly_proper = false; ///< true: D = 0
  bool relaxed = true;          ///< relaxed non-triviality constraint (Gustavsen 2006); false: classic VF
  double negligible_residue = 1e-10;  ///< |r|/|Re p| below this times max|data| is reported as negligible
};

struct RowFit {
  std::vector<std::complex<double>> poles;  ///< N poles, Re < 0; a complex pair is stored as p (Im > 0), conj(p)
  Eigen::MatrixXcd residues;                ///< N x m: residues(i, j) of input j at poles[i]
  Eigen::RowVectorXd d;                     ///< 1 x m direct term (zero if strictly proper)
  StateSpace model;                         ///< real realisation: N states, m inputs, 1 output
  std::vector<double> omega;                ///< all frequencies given (fitted or not)
  Eigen::MatrixXcd data;                    ///< K x m data as given
  Eigen::MatrixXcd fitted;                  ///< K x m model response at j omega
  int fitted_points = 0;                    ///< frequencies inside the fitting range
  double weighted_rms_error = 0.0;          ///< sqrt(sum w^2 |e|^2 / (K_fit m)) over the fitting range
  double relative_error = 0.0;              ///< sqrt(sum w^2 |e|^2 / sum w^2 |data|^2) over the fitting range
  int iterations = 0;                       ///< pole relocations performed
  bool converged = false;                   ///< poles settled below pole_tolerance, or the error stalled
  std::string convergence;                  ///< "poles settled", "error stalled" or "iteration limit"
  double last_pole_change = 0.0;            ///< relative pole change of the last relocation
  std::vector<double> error_history;        ///< relative weighted error after each relocation
  std::vector<int> negligible_residues;     ///< indices into poles whose residues are negligible
  /// Unweighted relative error sqrt(sum |e|^2 / sum |data|^2) over data with omega in [lo, hi].
  double relative_error_in(double lo, double hi) const;
};

struct MimoFit {
  StateSpace model;           ///< stacked rows: sum N_i states, m inputs, k outputs (block-diagonal A)
  std::vector<RowFit> rows;   ///< one fit per output row
  double weighted_rms_error = 0.0;  ///< over all rows and inputs, fitting range
  double relative_error = 0.0;      ///< weighted, over all rows and inputs, fitting range
};

/// Purpose
///   Weighted least-squares fit of one row of frequency data (1 x m at each
///   frequency) by a proper rational row with a common denominator,
///     f(s) = sum_i r_i / (s - p_i) + d,   Re p_i < 0,
///   and its real state-space realisation.
/// Arguments
///   omega  K frequencies (rad/time, >= 0);  data  K x m;
///   weight K nonnegative values (least-squares weight of each frequency);
///   order  N >= 1;  options  see FitOptions.
/// Errors
///   InputError: order < 1; empty or mis-sized weight; sizes of omega and data
///   disagree; non-finite data/omega/weight; fewer than N + 1 frequencies with
///   positive weight inside the fitting range ("fit order 60 needs at least 61
///   frequencies ..."); the least-squares problem is rank deficient.
/// Method
///   Relaxed vector fitting: poles are relocated by solving the linearised
///   problem sigma(s) f(s) ~ (sigma f)(s) with sigma = sum c~_i/(s - p_i) + d~
///   (d~ free, non-triviality fixed by Re sum_k sigma(j w_k) = K), the zeros of
///   sigma being the new poles; unstable new poles are flipped into the left
///   half-plane. Complex pairs use the real basis 1/(s-p) + 1/(s-p*),
///   j/(s-p) - j/(s-p*), so all unknowns are real. The common denominator of the
///   m inputs is enforced by eliminating each input's residues through a QR
///   factorisation (fast VF). After each relocation the residues are solved by
///   weighted linear least squares; the iterate with the smallest weighted error
///   is returned. Stable by construction, so no unstable near pole–zero
///   cancellations can occur; negligible residues are reported.
/// References
///   B. Gustavsen, A. Semlyen, IEEE Trans. Power Del. 14 (1999) 1052–1061;
///   B. Gustavsen, IEEE Trans. Power Del. 21 (2006) 1587–1592 (relaxation);
///   D. Deschrijver et al., IEEE MWCL 18 (2008) 383–385 (fast VF). Paper: Section II-B, eq. (21).
RowFit fit_row(const std::vector<double>& omega, const Eigen::MatrixXcd& data, const std::vector<double>& weight,
               int order, const FitOptions& options = {});

/// Purpose
///   Fit every row i of a k x m frequency response with its own order N_i and
///   stack the rows into one k-output model (paper: orders 8, 10, 12, 16, total
///   46, weight |(30 j w + 1)/(2.5 j w + 1)^2|).
/// Arguments
///   data  FrequencyResponse (k x m at each frequency);  orders  k values;
///   weight one value per frequency, shared by all rows;  options as fit_row.
/// Errors
///   InputError: orders.size() != k, empty data, inconsistent matrix sizes, and
///   everything fit_row reports (prefixed with the row number).
/// Method / References
///   fit_row per row; A = blkdiag(A_i), B = [B_1; ...; B_k], C = blkdiag(C_i), D = [d_1; ...].
MimoFit fit_mimo(const FrequencyResponse& data, const std::vector<int>& orders, const std::vector<double>& weight,
                 const FitOptions& options = {});

/// Purpose
///   SISO fit restricted to a frequency interval [omega_lo, omega_hi], e.g. the
///   4th-order disturbance model F_2pi of eq. (25) on [0.15, 0.3].
/// Arguments
///   omega, data  K values;  weight K values;  order N;  omega_lo < omega_hi;
///   options (its omega_min / omega_max are overridden by the interval).
/// Errors / Method
///   As fit_row.
RowFit fit_siso(const std::vector<double>& omega, const std::vector<std::complex<double>>& data,
                const std::vector<double>& weight, int order, double omega_lo, double omega_hi,
                FitOptions options = {});

/// |w(j omega_k)| of a SISO weight model, the usual way to build a fit weight
/// (InputError unless w is 1 x 1).
std::vector<double> magnitude_weight(const StateSpace& w, const std::vector<double>& omega);

}  // namespace hinflow::control
