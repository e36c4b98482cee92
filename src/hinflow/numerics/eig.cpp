#include "hinflow/numerics/eig.hpp"

#include <limits>
#include <stdexcept>
#include <vector>

#include "hinflow/numerics/lapack.hpp"

namespace hinflow::numerics {

EigenDecomposition eig(Eigen::MatrixXcd A, bool want_right, bool want_left) {
  const int n = static_cast<int>(A.rows());
  EigenDecomposition out;
  out.values.resize(n);
  if (want_right) out.right.resize(n, n);
  if (want_left) out.left.resize(n, n);
  Eigen::MatrixXcd dummy(1, 1);
  const char jl = want_left ? 'V' : 'N', jr = want_right ? 'V' : 'N';
  int ldvl = want_left ? n : 1, ldvr = want_right ? n : 1, info = 0, lwork = -1;
  std::complex<double> wq;
  std::vector<double> rwork(2 * static_cast<std::size_t>(n));
  auto* vl = want_left ? out.left.data() : dummy.data();
  auto* vr = want_right ? out.right.data() : dummy.data();
  zgeev_(&jl, &jr, &n, A.data(), &n, out.values.data(), vl, &ldvl, vr, &ldvr, &wq, &lwork, rwork.data(), &info, 1, 1);
  lwork = static_cast<int>(wq.real());
  std::vector<std::complex<double>> work(static_cast<std::size_t>(lwork));
  zgeev_(&jl, &jr, &n, A.data(), &n, out.values.data(), vl, &ldvl, vr, &ldvr, work.data(), &lwork, rwork.data(),
         &info, 1, 1);
  if (info != 0) throw std::runtime_error("ZGEEV failed, info = " + std::to_string(info));
  return out;
}

EigenDecomposition eig(Eigen::MatrixXcd A, Eigen::MatrixXcd B, bool want_right, bool want_left) {
  const int n = static_cast<int>(A.rows());
  EigenDecomposition out;
  Eigen::VectorXcd alpha(n), beta(n);
  if (want_right) out.right.resize(n, n);
  if (want_left) out.left.resize(n, n);
  Eigen::MatrixXcd dummy(1, 1);
  const char jl = want_left ? 'V' : 'N', jr = want_right ? 'V' : 'N';
  int ldvl = want_left ? n : 1, ldvr = want_right ? n : 1, info = 0, lwork = -1;
  std::complex<double> wq;
  std::vector<double> rwork(8 * static_cast<std::size_t>(n));
  auto* vl = want_left ? out.left.data() : dummy.data();
  auto* vr = want_right ? out.right.data() : dummy.data();
  zggev_(&jl, &jr, &n, A.data(), &n, B.data(), &n, alpha.data(), beta.data(), vl, &ldvl, vr, &ldvr, &wq, &lwork,
         rwork.data(), &info, 1, 1);
  lwork = static_cast<int>(wq.real());
  std::vector<std::complex<double>> work(static_cast<std::size_t>(lwork));
  zggev_(&jl, &jr, &n, A.data(), &n, B.data(), &n, alpha.data(), beta.data(), vl, &ldvl, vr, &ldvr, work.data(),
         &lwork, rwork.data(), &info, 1, 1);
  if (info != 0) throw std::runtime_error("ZGGEV failed, info = " + std::to_string(info));
  out.values.resize(n);
  const double inf = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    bool infinite = std::abs(beta(i)) <= 1e-14 * std::abs(alpha(i)) || std::abs(beta(i)) == 0.0;
    out.values(i) = infinite ? std::complex<double>(inf, 0.0) : alpha(i) / beta(i);
  }
  return out;
}

}  // namespace hinflow::numerics
