#pragma once
// hinflow::control — model (in)validation for left-coprime-factor uncertainty.
//
// The model set of the paper, eq. (22):
//   { (M + W1 D1 W2)^{-1} (N + W1 D2 W3) : D1, D2 stable, ||[D1 D2]||_inf < 1 },
// with G = M^{-1} N the normalised left-coprime factors of the fitted model and
// diagonal weights W1 (k x k), W2 (k x k), W3 (m x m). Theorem 1 (eq. (24)) turns
// the consistency of frequency data G_i with (22) into one Hermitian
// positive-semidefiniteness test per frequency.
//
// Reading of eq. (24). The printed off-diagonal blocks "M_i^* G_uzi^* - N_i^*" and
// "G_uzi M_i - N_i" do not conform (G is k x m, M is k x k). From (23),
//   (M + W1 D1 W2) G = N + W1 D2 W3  <=>  M G - N = W1 [D1 D2] [-W2 G; W3],
// so the blocks are E = M_i G_i - N_i (k x m, lower left) and E^* (upper right):
//   Lambda_i = [[W3^* W3 + G^* W2^* W2 G, (M G - N)^*], [M G - N, W1 W1^*]] >= 0.
// This is the reading implemented; it is equivalent (Schur complement) to
//   ||W1^{-1} (M G - N) (W3^* W3 + G^* W2^* W2 G)^{-1/2}|| <= 1,
// the smallest ||[D1 D2]|| that reproduces G_i exactly.
#include <vector>

#include "hinflow/control/coprime.hpp"
#include "hinflow/control/statespace.hpp"

namespace hinflow::control {

/// Everything Theorem 1 needs, evaluated on a frequency grid. Weights are diagonal
/// and stored as their diagonals.
struct UncertaintyData {
  std::vector<double> omega;
  std::vector<Eigen::MatrixXcd> G;   ///< k x m data (the "true" response) at j omega_i
  std::vector<Eigen::MatrixXcd> M;   ///< k x k left factor at j omega_i
  std::vector<Eigen::MatrixXcd> N;   ///< k x m right factor at j omega_i
  std::vector<Eigen::VectorXcd> W1;  ///< k diagonal entries of W1(j omega_i)
  std::vector<Eigen::VectorXcd> W2;  ///< k diagonal entries of W2(j omega_i)
  std::vector<Eigen::VectorXcd> W3;  ///< m diagonal entries of W3(j omega_i)
  int outputs() const { return G.empty() ? 0 : static_cast<int>(G[0].rows()); }
  int inputs() const { return G.empty() ? 0 : static_cast<int>(G[0].cols()); }
  /// InputError naming the first array/frequency whose size is wrong or whose entries are not finite.
  void check() const;
};

/// Purpose
///   Evaluate data, factors and diagonal weights on the data's frequency grid.
/// Arguments
///   data  k x m FrequencyResponse;  factors  normalized_lcf of the nominal model
///   (k outputs, m inputs);  w1, w2, w3  diagonal weights given by their SISO
///   entries: k, k and m models respectively, or one model used for every entry.
/// Errors
///   InputError on size mismatches or a weight that is not 1 x 1.
UncertaintyData evaluate_uncertainty_data(const FrequencyResponse& data, const CoprimeFactors& factors,
                                          const std::vector<StateSpace>& w1, const std::vector<StateSpace>& w2,
                                          const std::vector<StateSpace>& w3);

struct ConsistencyOptions {
  double tolerance = 1e-10;  ///< a frequency passes when its normalised min eigenvalue >= -tolerance
};

struct ConsistencyResult {
  std::vector<double> omega;
  std::vector<double> min_eigenvalue;             ///< lambda_min(Lambda_i), unscaled
  std::vector<double> normalized_min_eigenvalue;  ///< lambda_min(D Lambda_i D), D = diag(Lambda_i)^{-1/2}
  std::vector<double> norm_ratio;                 ///< ||W1^{-1}(MG - N)(W3^*W3 + G^*W2^*W2G)^{-1/2}|| (inf if singular)
  std::vector<bool> consistent;                   ///< per frequency
  bool all_consistent = false;
  int worst_index = -1;        ///< frequency with the largest norm_ratio
  double worst_norm_ratio = 0; ///< max_i norm_ratio_i: the data need ||[D1 D2]|| >= this
  double margin = 0;           ///< 1 - worst_norm_ratio (> 0: consistent with room to spare)
};

/// Purpose
///   Theorem 1 of the paper: are the data consistent with the model set (22)?
/// Arguments
///   d  UncertaintyData (k outputs, m inputs, K frequencies);  options  tolerance.
/// Errors
///   InputError from d.check().
/// Method
///   Per frequency, the (m + k) x (m + k) Hermitian matrix Lambda_i of eq. (24)
///   (reading above) is formed and its eigenvalues computed (Eigen's
///   SelfAdjointEigenSolver); the Jacobi-scaled minimum eigenvalue decides. The
///   equivalent norm test is computed independently by an SVD of
///   W1^{-1} E P^{-1/2}, P^{-1/2} from the eigendecomposition of P.
/// References
///   Paper: Section II-B, eqs. (22)–(24), Theorem 1; Chen & Wang / Poolla et al.
///   model validation ([8] of the paper).
ConsistencyResult validate_consistency(const UncertaintyData& d, const ConsistencyOptions& options = {});

/// Lambda_i of eq. (24) at frequency index i (Hermitian, (m + k) x (m + k)).
Eigen::MatrixXcd consistency_matrix(const UncertaintyData& d, int i);

}  // namespace hinflow::control
