#include "hinflow/control/validation.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "hinflow/io/error.hpp"

namespace hinflow::control {

namespace {

bool finite(const Eigen::MatrixXcd& m) { return m.real().allFinite() && m.imag().allFinite(); }

std::vector<Eigen::VectorXcd> eval_diag(const std::vector<StateSpace>& w, int n, const std::vector<double>& omega,
                                        const char* name) {
  require(static_cast<int>(w.size()) == n || w.size() == 1,
          std::string(name) + " has " + std::to_string(w.size()) + " diagonal entries, expected " +
              std::to_string(n) + " (or 1 for all)");
  for (const auto& e : w)
    require(e.inputs() == 1 && e.outputs() == 1, std::string(name) + " entries must be SISO (1 x 1) models");
  std::vector<Eigen::VectorXcd> out;
  out.reserve(omega.size());
  for (double x : omega) {
    Eigen::VectorXcd v(n);
    for (int i = 0; i < n; ++i) v(i) = w[w.size() == 1 ? 0 : i].eval({0.0, x})(0, 0);
    out.push_back(v);
  }
  return out;
}

}  // namespace

void UncertaintyData::check() const {
  const std::size_t K = omega.size();
  require(K > 0, "uncertainty data: no frequencies");
  require(G.size() == K && M.size() == K && N.size() == K && W1.size() == K && W2.size() == K && W3.size() == K,
          "uncertainty data: G, M, N, W1, W2, W3 must each have " + std::to_string(K) + " entries (one per frequency)");
  const int k = outputs(), m = inputs();
  require(k > 0 && m > 0, "uncertainty data: G is empty");
  for (std::size_t i = 0; i < K; ++i) {
    const std::string at = " at omega[" + std::to_string(i) + "]";
    require(std::isfinite(omega[i]), "uncertainty data: omega" + at + " is not finite");
    require(G[i].rows() == k && G[i].cols() == m, "uncertainty data: G" + at + " is not " + std::to_string(k) +
                                                      "x" + std::to_string(m));
    require(M[i].rows() == k && M[i].cols() == k, "uncertainty data: M" + at + " is not " + std::to_string(k) +
                                                      "x" + std::to_string(k));
    require(N[i].rows() == k && N[i].cols() == m, "uncertainty data: N" + at + " is not " + std::to_string(k) +
                                                      "x" + std::to_string(m));
    require(W1[i].size() == k, "uncertainty data: W1" + at + " needs " + std::to_string(k) + " diagonal entries");
    require(W2[i].size() == k, "uncertainty data: W2" + at + " needs " + std::to_string(k) + " diagonal entries");
    require(W3[i].size() == m, "uncertainty data: W3" + at + " needs " + std::to_string(m) + " diagonal entries");
    require(finite(G[i]) && finite(M[i]) && finite(N[i]) && finite(W1[i]) && finite(W2[i]) && finite(W3[i]),
            "uncertainty data: non-finite value" + at);
  }
}

UncertaintyData evaluate_uncertainty_data(const FrequencyResponse& data, const CoprimeFactors& f,
                                          const std::vector<StateSpace>& w1, const std::vector<StateSpace>& w2,
                                          const std::vector<StateSpace>& w3) {
  require(!data.data.empty() && data.data.size() == data.omega.size(),
          "evaluate_uncertainty_data: frequency response is empty or inconsistent");
  const int k = static_cast<int>(data.data[0].rows()), m = static_cast<int>(data.data[0].cols());
  require(f.M.outputs() == k && f.M.inputs() == k && f.N.outputs() == k && f.N.inputs() == m,
          "evaluate_uncertainty_data: factors are " + std::to_string(f.N.outputs()) + "x" +
              std::to_string(f.N.inputs()) + ", data " + std::to_string(k) + "x" + std::to_string(m));
  UncertaintyData d;
  d.omega = data.omega;
  d.G = data.data;
  for (double x : data.omega) {
    d.M.push_back(f.M.eval({0.0, x}));
    d.N.push_back(f.N.eval({0.0, x}));
  }
  d.W1 = eval_diag(w1, k, data.omega, "W1");
  d.W2 = eval_diag(w2, k, data.omega, "W2");
  d.W3 = eval_diag(w3, m, data.omega, "W3");
  d.check();
  return d;
}

Eigen::MatrixXcd consistency_matrix(const UncertaintyData& d, int i) {
  const int k = d.outputs(), m = d.inputs();
  const Eigen::MatrixXcd& G = d.G[i];
  const Eigen::MatrixXcd E = d.M[i] * G - d.N[i];
  const Eigen::MatrixXcd W2G = d.W2[i].asDiagonal() * G;
  Eigen::MatrixXcd L(m + k, m + k);
  L.topLeftCorner(m, m) = W2G.adjoint() * W2G;
  L.topLeftCorner(m, m).diagonal() += d.W3[i].cwiseAbs2();
  L.topRightCorner(m, k) = E.adjoint();
  L.bottomLeftCorner(k, m) = E;
  L.bottomRightCorner(k, k) = d.W1[i].cwiseAbs2().asDiagonal();
  return L;
}

ConsistencyResult validate_consistency(const UncertaintyData& d, const ConsistencyOptions& options) {
  d.check();
  const int K = static_cast<int>(d.omega.size()), k = d.outputs(), m = d.inputs();
  ConsistencyResult r;
  r.omega = d.omega;
  r.all_consistent = true;
  for (int i = 0; i < K; ++i) {
    const Eigen::MatrixXcd L = consistency_matrix(d, i);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> es(L, Eigen::EigenvaluesOnly);
    r.min_eigenvalue.push_back(es.eigenvalues()(0));
    Eigen::VectorXd s(m + k);
    for (int a = 0; a < m + k; ++a) s(a) = L(a, a).real() > 0 ? 1.0 / std::sqrt(L(a, a).real()) : 1.0;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> esn(s.asDiagonal() * L * s.asDiagonal(), Eigen::EigenvaluesOnly);
    const double lmin = esn.eigenvalues()(0);
    r.normalized_min_eigenvalue.push_back(lmin);
    const bool ok = lmin >= -options.tolerance;
    r.consistent.push_back(ok);
    r.all_consistent = r.all_consistent && ok;
    // independent norm test
    double ratio = std::numeric_limits<double>::infinity();
    const Eigen::MatrixXcd P = L.topLeftCorner(m, m);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> ep(P);
    const bool w1ok = (d.W1[i].array().abs() > 0).all();
    if (w1ok && ep.eigenvalues()(0) > 1e-14 * std::max(1.0, ep.eigenvalues()(m - 1))) {
      const Eigen::MatrixXcd Pmh = ep.eigenvectors() * ep.eigenvalues().cwiseSqrt().cwiseInverse().asDiagonal() *
                                   ep.eigenvectors().adjoint();
      const Eigen::MatrixXcd X = d.W1[i].cwiseInverse().asDiagonal() * L.bottomLeftCorner(k, m) * Pmh;
      ratio = Eigen::JacobiSVD<Eigen::MatrixXcd>(X).singularValues()(0);
    }
    r.norm_ratio.push_back(ratio);
    if (r.worst_index < 0 || ratio > r.worst_norm_ratio) {
      r.worst_index = i;
      r.worst_norm_ratio = ratio;
    }
  }
  r.margin = 1.0 - r.worst_norm_ratio;
  return r;
}

}  // namespace hinflow::control
