#include "hinflow/control/riccati.hpp"

#include <string>
#include <vector>

#include "hinflow/io/error.hpp"

extern "C" {
// SLICOT 5.0, Fortran ABI (hidden CHARACTER lengths appended). LOGICAL is a 4-byte int.
void sb02md_(const char* dico, const char* hinv, const char* uplo, const char* scal, const char* sort,
             const int* n, double* a, const int* lda, double* g, const int* ldg, double* q, const int* ldq,
             double* rcond, double* wr, double* wi, double* s, const int* lds, double* u, const int* ldu,
             int* iwork, double* dwork, const int* ldwork, int* bwork, int* info, std::size_t, std::size_t,
             std::size_t, std::size_t, std::size_t);
}

namespace hinflow::control {

namespace {
const char* sb02md_info(int info) {
  switch (info) {
    case 2: return "the Hamiltonian cannot be reduced to real Schur form";
    case 3: return "the real Schur form of the Hamiltonian cannot be ordered";
    case 4: return "the Hamiltonian has fewer than n stable eigenvalues (eigenvalues on the imaginary axis: "
                   "no stabilising solution; check stabilisability/detectability)";
    case 5: return "the U11 block is singular to working precision";
    default: return "illegal argument";
  }
}
}  // namespace

CareResult solve_care(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G, const Eigen::MatrixXd& Q) {
  const int n = static_cast<int>(A.rows());
  require(A.cols() == n && G.rows() == n && G.cols() == n && Q.rows() == n && Q.cols() == n,
          "solve_care: A, G, Q must all be " + std::to_string(n) + "x" + std::to_string(n));
  require(A.allFinite() && G.allFinite() && Q.allFinite(), "solve_care: A, G or Q has non-finite entries");
  CareResult r;
  if (n == 0) {
    r.X.resize(0, 0);
    return r;
  }
  Eigen::MatrixXd a = A, g = 0.5 * (G + G.transpose()), q = 0.5 * (Q + Q.transpose());
  const int n2 = 2 * n, ldwork = std::max(2, 6 * n) + 64 * n2;
  std::vector<double> wr(n2), wi(n2), s(static_cast<std::size_t>(n2) * n2), u(static_cast<std::size_t>(n2) * n2),
      dwork(ldwork);
  std::vector<int> iwork(n2), bwork(n2);
  int info = 0;
  sb02md_("C", "D", "U", "G", "S", &n, a.data(), &n, g.data(), &n, q.data(), &n, &r.rcond, wr.data(), wi.data(),
          s.data(), &n2, u.data(), &n2, iwork.data(), dwork.data(), &ldwork, bwork.data(), &info, 1, 1, 1, 1, 1);
  if (info != 0)
    throw NumericalError("solve_care: SLICOT SB02MD INFO = " + std::to_string(info) + ": " + sb02md_info(info));
  r.X = 0.5 * (q + q.transpose());
  r.closed_loop.resize(n);
  for (int i = 0; i < n; ++i) r.closed_loop(i) = {wr[i], wi[i]};
  const Eigen::MatrixXd Gs = 0.5 * (G + G.transpose()), Qs = 0.5 * (Q + Q.transpose());
  const Eigen::MatrixXd res = A.transpose() * r.X + r.X * A - r.X * Gs * r.X + Qs;
  const double scale = (A.transpose() * r.X).norm() * 2 + (r.X * Gs * r.X).norm() + Qs.norm();
  r.residual = scale > 0 ? res.norm() / scale : 0.0;
  for (int i = 0; i < n; ++i)
    require(wr[i] < 0.0, "solve_care: closed-loop eigenvalue " + std::to_string(wr[i]) + " is not stable");
  return r;
}

}  // namespace hinflow::control
