#include "hinflow/control/lmi.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "hinflow/io/error.hpp"

extern "C" {
#include <dsdp5.h>
}

namespace hinflow::control {

namespace {

std::string num(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

const char* reason_text(DSDPTerminationReason r) {
  switch (r) {
    case DSDP_CONVERGED: return "converged";
    case DSDP_INFEASIBLE_START: return "infeasible start";
    case DSDP_SMALL_STEPS: return "short steps (numerical difficulties)";
    case DSDP_INDEFINITE_SCHUR_MATRIX: return "indefinite Schur matrix";
    case DSDP_MAX_IT: return "iteration limit reached";
    case DSDP_NUMERICAL_ERROR: return "numerical error";
    case DSDP_UPPERBOUND: return "objective bound reached";
    case DSDP_USER_TERMINATION: return "user termination";
    default: return "not finished";
  }
}

const char* type_text(DSDPSolutionType t) {
  switch (t) {
    case DSDP_PDFEASIBLE: return "primal and dual feasible";
    case DSDP_UNBOUNDED: return "dual unbounded";
    case DSDP_INFEASIBLE: return "dual infeasible";
    default: return "feasibility unknown";
  }
}

void dsdp_check(int info, const char* call) {
  if (info != 0) throw std::runtime_error(std::string("minimize_scalings: DSDP ") + call + " returned " + std::to_string(info));
}

// The affine pieces of Lambda_i(S) = F0 + sum_v s_v F_v, variables ordered
// s1 (k), s2 (k), s3 (m).
struct Pieces {
  Eigen::MatrixXcd F0;
  std::vector<Eigen::MatrixXcd> Fv;
};

Pieces pieces(const UncertaintyData& d, int i) {
  const int k = d.outputs(), m = d.inputs(), n = m + k;
  Pieces p;
  const Eigen::MatrixXcd E = d.M[i] * d.G[i] - d.N[i];
  p.F0 = Eigen::MatrixXcd::Zero(n, n);
  p.F0.topRightCorner(m, k) = E.adjoint();
  p.F0.bottomLeftCorner(k, m) = E;
  for (int l = 0; l < k; ++l) {  // S1: W1' S1 W1'^*
    Eigen::MatrixXcd F = Eigen::MatrixXcd::Zero(n, n);
    F(m + l, m + l) = std::norm(d.W1[i](l));
    p.Fv.push_back(F);
  }
  for (int l = 0; l < k; ++l) {  // S2: G^* W2'^* S2 W2' G = sum_l s2_l |w2'_l|^2 g_l^* g_l
    Eigen::MatrixXcd F = Eigen::MatrixXcd::Zero(n, n);
    const Eigen::RowVectorXcd g = d.G[i].row(l);
    F.topLeftCorner(m, m) = std::norm(d.W2[i](l)) * (g.adjoint() * g);
    p.Fv.push_back(F);
  }
  for (int l = 0; l < m; ++l) {  // S3: W3'^* S3 W3'
    Eigen::MatrixXcd F = Eigen::MatrixXcd::Zero(n, n);
    F(l, l) = std::norm(d.W3[i](l));
    p.Fv.push_back(F);
  }
  return p;
}

// Packed lower-triangular sparse form of the real embedding [[Hr, -Hi], [Hi, Hr]]
// of T H T (T = diag(t)), times sign. DSDP's packed index of (r, c), r >= c, is r(r+1)/2 + c.
void embed(const Eigen::MatrixXcd& H, const Eigen::VectorXd& t, double sign, std::vector<int>& ind,
           std::vector<double>& val) {
  const int n = static_cast<int>(H.rows());
  const Eigen::MatrixXcd S = t.asDiagonal() * H * t.asDiagonal();
  Eigen::MatrixXd R(2 * n, 2 * n);
  R << S.real(), -S.imag(), S.imag(), S.real();
  const double tiny = 1e-300;
  for (int r = 0; r < 2 * n; ++r)
    for (int c = 0; c <= r; ++c) {
      const double v = 0.5 * (R(r, c) + R(c, r));
      if (std::abs(v) > tiny) {
        ind.push_back(r * (r + 1) / 2 + c);
        val.push_back(sign * v);
      }
    }
}

}  // namespace

UncertaintyData apply_scalings(const UncertaintyData& primed, const ScalingResult& s) {
  UncertaintyData d = primed;
  for (std::size_t i = 0; i < d.omega.size(); ++i) {
    d.W1[i] = d.W1[i].cwiseProduct(s.Q1.cast<std::complex<double>>());
    d.W2[i] = d.W2[i].cwiseProduct(s.Q2.cast<std::complex<double>>());
    d.W3[i] = d.W3[i].cwiseProduct(s.Q3.cast<std::complex<double>>());
  }
  return d;
}

ScalingResult minimize_scalings(const UncertaintyData& d, const std::array<double, 3>& alpha,
                                const ScalingOptions& opt) {
  d.check();
  for (int g = 0; g < 3; ++g)
    require(std::isfinite(alpha[g]) && alpha[g] >= 0,
            "minimize_scalings: alpha" + std::to_string(g + 1) + " = " + num(alpha[g]) + " must be finite and >= 0");
  require(opt.epsilon > 0 && opt.epsilon < 1, "minimize_scalings: epsilon = " + num(opt.epsilon) + " must be in (0, 1)");
  const int K = static_cast<int>(d.omega.size()), k = d.outputs(), m = d.inputs(), n = m + k, nall = 2 * k + m;
  require(opt.free[0] || opt.free[1] || opt.free[2], "minimize_scalings: no scaling group is free");
  // all variables ordered s1 (k), s2 (k), s3 (m); the free ones are the SDP's unknowns
  auto group = [&](int v) { return v < k ? 0 : (v < 2 * k ? 1 : 2); };
  std::vector<int> vars;  // SDP unknown -> index into all variables
  for (int v = 0; v < nall; ++v)
    if (opt.free[group(v)]) vars.push_back(v);
  const int nv = static_cast<int>(vars.size());

  // feasibility at S = I (the most favourable point: Lambda is increasing in S)
  {
    const ConsistencyResult c = validate_consistency(d, ConsistencyOptions{opt.feasibility_tolerance});
    for (int i = 0; i < K; ++i)
      if (!c.consistent[i])
        throw InputError("minimize_scalings: data at omega[" + std::to_string(i) + "] = " + num(d.omega[i]) +
                         " are inconsistent with the model even with S1 = S2 = S3 = I (normalised min eigenvalue " +
                         num(c.normalized_min_eigenvalue[i]) + "); enlarge W1', W2' or W3'");
  }

  DSDP dsdp = nullptr;
  dsdp_check(DSDPCreate(nv, &dsdp), "DSDPCreate");
  struct Guard {
    DSDP p;
    ~Guard() { DSDPDestroy(p); }
  } guard{dsdp};
  for (int v = 0; v < nv; ++v)
    dsdp_check(DSDPSetDualObjective(dsdp, v + 1, -alpha[group(vars[v])]), "DSDPSetDualObjective");
  SDPCone cone = nullptr;
  dsdp_check(DSDPCreateSDPCone(dsdp, K, &cone), "DSDPCreateSDPCone");
  // DSDP keeps pointers to the data arrays: they live here until DSDPDestroy.
  std::vector<std::vector<int>> inds;
  std::vector<std::vector<double>> vals;
  inds.reserve(static_cast<std::size_t>(K) * (nv + 1));
  vals.reserve(static_cast<std::size_t>(K) * (nv + 1));
  for (int i = 0; i < K; ++i) {
    Pieces p = pieces(d, i);
    Eigen::MatrixXcd F1 = p.F0;
    for (const auto& F : p.Fv) F1 += F;
    for (int v = 0; v < nall; ++v)  // fixed groups at S = I are constants
      if (!opt.free[group(v)]) p.F0 += p.Fv[v];
    Eigen::VectorXd t(n);
    for (int a = 0; a < n; ++a) t(a) = F1(a, a).real() > 0 ? 1.0 / std::sqrt(F1(a, a).real()) : 1.0;
    dsdp_check(SDPConeSetBlockSize(cone, i, 2 * n), "SDPConeSetBlockSize");
    dsdp_check(SDPConeSetSparsity(cone, i, nv + 1), "SDPConeSetSparsity");
    for (int v = 0; v <= nv; ++v) {
      inds.emplace_back();
      vals.emplace_back();
      if (v == 0)
        embed(p.F0, t, 1.0, inds.back(), vals.back());
      else
        embed(p.Fv[vars[v - 1]], t, -1.0, inds.back(), vals.back());
      if (inds.back().empty()) continue;
      dsdp_check(SDPConeSetASparseVecMat(cone, i, v, 2 * n, 1.0, 0, inds.back().data(), vals.back().data(),
                                         static_cast<int>(inds.back().size())),
                 "SDPConeSetASparseVecMat");
    }
  }
  BCone bcone = nullptr;
  dsdp_check(DSDPCreateBCone(dsdp, &bcone), "DSDPCreateBCone");
  dsdp_check(BConeAllocateBounds(bcone, 2 * nv), "BConeAllocateBounds");
  for (int v = 0; v < nv; ++v) {
    dsdp_check(BConeSetLowerBound(bcone, v + 1, opt.epsilon), "BConeSetLowerBound");
    dsdp_check(BConeSetUpperBound(bcone, v + 1, 1.0), "BConeSetUpperBound");
  }
  dsdp_check(DSDPSetGapTolerance(dsdp, opt.gap_tolerance), "DSDPSetGapTolerance");
  dsdp_check(DSDPSetMaxIts(dsdp, opt.max_iterations), "DSDPSetMaxIts");
  dsdp_check(DSDPSetup(dsdp), "DSDPSetup");
  dsdp_check(DSDPSolve(dsdp), "DSDPSolve");

  ScalingResult r;
  DSDPTerminationReason reason = CONTINUE_ITERATING;
  DSDPSolutionType type = DSDP_PDUNKNOWN;
  DSDPStopReason(dsdp, &reason);
  DSDPGetSolutionType(dsdp, &type);
  DSDPGetIts(dsdp, &r.iterations);
  DSDPGetDualityGap(dsdp, &r.duality_gap);
  std::vector<double> yfree(nv), y(nall, 1.0);
  dsdp_check(DSDPGetY(dsdp, yfree.data(), nv), "DSDPGetY");
  for (int v = 0; v < nv; ++v) {
    const double x = std::min(1.0, std::max(opt.epsilon, yfree[v]));
    y[vars[v]] = x;
    const int g = group(vars[v]), j = vars[v] - (g == 0 ? 0 : (g == 1 ? k : 2 * k));
    const std::string name = "S" + std::to_string(g + 1) + "[" + std::to_string(j + 1) + "]";
    if (x <= opt.epsilon * (1 + opt.active_tolerance)) r.active_bounds.push_back(name + " >= eps");
    if (x >= 1 - opt.active_tolerance) r.active_bounds.push_back(name + " <= 1");
  }
  r.S1 = Eigen::Map<Eigen::VectorXd>(y.data(), k);
  r.S2 = Eigen::Map<Eigen::VectorXd>(y.data() + k, k);
  r.S3 = Eigen::Map<Eigen::VectorXd>(y.data() + 2 * k, m);
  r.Q1 = r.S1.cwiseSqrt();
  r.Q2 = r.S2.cwiseSqrt();
  r.Q3 = r.S3.cwiseSqrt();
  r.cost = alpha[0] * r.S1.sum() + alpha[1] * r.S2.sum() + alpha[2] * r.S3.sum();
  const ConsistencyResult c = validate_consistency(apply_scalings(d, r));
  r.normalized_min_eigenvalue = c.normalized_min_eigenvalue;
  r.worst_min_eigenvalue = 1e300;
  for (int i = 0; i < K; ++i) {
    r.worst_min_eigenvalue = std::min(r.worst_min_eigenvalue, c.normalized_min_eigenvalue[i]);
    if (c.normalized_min_eigenvalue[i] < opt.binding_tolerance) r.binding_frequencies.push_back(i);
  }
  r.solver_status = std::string("DSDP: ") + reason_text(reason) + ", " + type_text(type) + ", " +
                    std::to_string(r.iterations) + " iterations, duality gap " + num(r.duality_gap);
  r.converged = reason == DSDP_CONVERGED && type == DSDP_PDFEASIBLE &&
                r.worst_min_eigenvalue >= -opt.feasibility_tolerance;
  return r;
}

}  // namespace hinflow::control
