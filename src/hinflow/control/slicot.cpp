#include "hinflow/control/slicot.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstddef>
#include <limits>
#include <vector>

extern "C" {
void ab13dd_(const char* dico, const char* jobe, const char* equil, const char* jobd, const int* n, const int* m,
             const int* p, double* fpeak, double* a, const int* lda, double* e, const int* lde, double* b,
             const int* ldb, double* c, const int* ldc, double* d, const int* ldd, double* gpeak, const double* tol,
             int* iwork, double* dwork, const int* ldwork, std::complex<double>* cwork, const int* lcwork, int* info,
             std::size_t, std::size_t, std::size_t, std::size_t);
void sb10fd_(const int* n, const int* m, const int* np, const int* ncon, const int* nmeas, const double* gamma,
             double* a, const int* lda, double* b, const int* ldb, double* c, const int* ldc, double* d,
             const int* ldd, double* ak, const int* ldak, double* bk, const int* ldbk, double* ck, const int* ldck,
             double* dk, const int* lddk, double* rcond, const double* tol, int* iwork, double* dwork,
             const int* ldwork, int* bwork, int* info);
void ab09md_(const char* dico, const char* job, const char* equil, const char* ordsel, const int* n, const int* m,
             const int* p, int* nr, const double* alpha, double* a, const int* lda, double* b, const int* ldb,
             double* c, const int* ldc, int* ns, double* hsv, const double* tol, int* iwork, double* dwork,
             const int* ldwork, int* iwarn, int* info, std::size_t, std::size_t, std::size_t, std::size_t);
void ab09ed_(const char* dico, const char* equil, const char* ordsel, const int* n, const int* m, const int* p,
             int* nr, const double* alpha, double* a, const int* lda, double* b, const int* ldb, double* c,
             const int* ldc, double* d, const int* ldd, int* ns, double* hsv, const double* tol1,
             const double* tol2, int* iwork, double* dwork, const int* ldwork, int* iwarn, int* info, std::size_t,
             std::size_t, std::size_t);
void tb01pd_(const char* job, const char* equil, const int* n, const int* m, const int* p, double* a,
             const int* lda, double* b, const int* ldb, double* c, const int* ldc, int* nr, const double* tol,
             int* iwork, double* dwork, const int* ldwork, int* info, std::size_t, std::size_t);
void tb01kd_(const char* dico, const char* stdom, const char* joba, const int* n, const int* m, const int* p,
             const double* alpha, double* a, const int* lda, double* b, const int* ldb, double* c, const int* ldc,
             int* ndim, double* u, const int* ldu, double* wr, double* wi, double* dwork, const int* ldwork,
             int* info, std::size_t, std::size_t, std::size_t);
void sb16ad_(const char* dico, const char* jobc, const char* jobo, const char* jobmr, const char* weight,
             const char* equil, const char* ordsel, const int* n, const int* m, const int* p, const int* nc, int* ncr,
             const double* alpha, double* a, const int* lda, double* b, const int* ldb, double* c, const int* ldc,
             const double* d, const int* ldd, double* ac, const int* ldac, double* bc, const int* ldbc, double* cc,
             const int* ldcc, double* dc, const int* lddc, int* ncs, double* hsvc, const double* tol1,
             const double* tol2, int* iwork, double* dwork, const int* ldwork, int* iwarn, int* info, std::size_t,
             std::size_t, std::size_t, std::size_t, std::size_t, std::size_t, std::size_t);
void sb03md_(const char* dico, const char* job, const char* fact, const char* trana, const int* n, double* a,
             const int* lda, double* u, const int* ldu, double* c, const int* ldc, double* scale, double* sep,
             double* ferr, double* wr, double* wi, int* iwork, double* dwork, const int* ldwork, int* info,
             std::size_t, std::size_t, std::size_t, std::size_t);
void tb01id_(const char* job, const int* n, const int* m, const int* p, double* maxred, double* a, const int* lda,
             double* b, const int* ldb, double* c, const int* ldc, double* scale, int* info, std::size_t);
}

namespace hinflow::control::slicot {
namespace {
// Column-major copy with a leading dimension of at least one (Fortran requires LD >= 1).
struct Mat {
  std::vector<double> v;
  int ld = 1;
  Mat(const Eigen::MatrixXd& m, int ld_min, int cols_min) {
    ld = std::max<int>({1, static_cast<int>(m.rows()), ld_min});
    const int cols = std::max<int>({1, static_cast<int>(m.cols()), cols_min});
    v.assign(static_cast<std::size_t>(ld) * cols, 0.0);
    for (Eigen::Index j = 0; j < m.cols(); ++j)
      for (Eigen::Index i = 0; i < m.rows(); ++i) v[static_cast<std::size_t>(j) * ld + i] = m(i, j);
  }
  explicit Mat(const Eigen::MatrixXd& m) : Mat(m, 1, 1) {}
  Eigen::MatrixXd take(int rows, int cols) const {
    Eigen::MatrixXd m(rows, cols);
    for (int j = 0; j < cols; ++j)
      for (int i = 0; i < rows; ++i) m(i, j) = v[static_cast<std::size_t>(j) * ld + i];
    return m;
  }
  double* data() { return v.data(); }
};
}  // namespace

Ab13ddResult ab13dd(const StateSpace& g, double tol, double fpeak_guess) {
  const int n = g.states(), m = g.inputs(), p = g.outputs();
  Ab13ddResult r;
  if (m == 0 || p == 0) return r;
  Mat a(g.A), b(g.B), c(g.C), d(g.D), e(Eigen::MatrixXd::Identity(1, 1));
  double fpeak[2] = {0.0, 1.0}, gpeak[2] = {0.0, 0.0};
  if (fpeak_guess >= 0.0) {
    if (std::isinf(fpeak_guess)) {
      fpeak[0] = 1.0;
      fpeak[1] = 0.0;
    } else {
      fpeak[0] = fpeak_guess;
    }
  }
  const int minpm = std::min(p, m), maxpm = std::max(p, m);
  const long lw = std::max<long>(1, 15L * n * n + p * p + m * m + (6L * n + 3) * (p + m) + 4L * p * m + n * m +
                                        22L * n + 7L * minpm) +
                  64L * (n + m + p) + 1000;
  const long lcw = std::max<long>(1, (long)(n + m) * (n + p) + 2L * minpm + maxpm) + 64L * (n + m + p);
  std::vector<int> iwork(std::max(1, n));
  std::vector<double> dwork(lw);
  std::vector<std::complex<double>> cwork(lcw);
  const int ldwork = static_cast<int>(lw), lcwork = static_cast<int>(lcw), lde = 1;
  ab13dd_("C", "I", "S", "D", &n, &m, &p, fpeak, a.data(), &a.ld, e.data(), &lde, b.data(), &b.ld, c.data(), &c.ld,
          d.data(), &d.ld, gpeak, &tol, iwork.data(), dwork.data(), &ldwork, cwork.data(), &lcwork, &r.info, 1, 1,
          1, 1);
  const double inf = std::numeric_limits<double>::infinity();
  r.gpeak = gpeak[1] == 0.0 ? inf : gpeak[0];
  r.fpeak = fpeak[1] == 0.0 ? inf : fpeak[0];
  return r;
}

Sb10fdResult sb10fd(const StateSpace& pl, int nmeas, int ncon, double gamma, double tol) {
  const int n = pl.states(), m = pl.inputs(), np = pl.outputs();
  const int m2 = ncon, np2 = nmeas, m1 = m - m2, np1 = np - np2;
  Mat a(pl.A), b(pl.B), c(pl.C), d(pl.D);
  Mat ak(Eigen::MatrixXd::Zero(n, n)), bk(Eigen::MatrixXd::Zero(n, np2)), ck(Eigen::MatrixXd::Zero(m2, n)),
      dk(Eigen::MatrixXd::Zero(m2, np2));
  // Upper bound on LDWORK from the SB10FD documentation, with Q = max(M1, M2, NP1, NP2).
  const long q = std::max({m1, m2, np1, np2}), nn = n;
  const long t1 = 4 * q * q + std::max(2 * q, 3 * nn * nn + std::max(2 * nn * q, 10 * nn * nn + 12 * nn + 5));
  const long t2 = q * (3 * nn + 3 * q + std::max(2 * nn, 4 * q + std::max(nn, q)));
  const long inner = std::max({1L, (nn + q) * (nn + q + 6), q * (q + std::max({nn, q, 5L}) + 1),
                               2 * nn * (nn + 2 * q) + std::max({1L, t1, t2})});
  const long lw = 2 * q * (3 * q + 2 * nn) + inner + 64 * (nn + q) + 1000;
  std::vector<int> iwork(std::max<long>({1L, 2L * std::max<long>({nn, (long)m1, (long)np1, (long)m2, (long)np2}),
                                         nn * nn}) + 16);
  std::vector<double> dwork(lw);
  std::vector<int> bwork(std::max(1, 2 * n));
  const int ldwork = static_cast<int>(lw);
  Sb10fdResult r;
  double rcond[4] = {0, 0, 0, 0};
  sb10fd_(&n, &m, &np, &ncon, &nmeas, &gamma, a.data(), &a.ld, b.data(), &b.ld, c.data(), &c.ld, d.data(), &d.ld,
          ak.data(), &ak.ld, bk.data(), &bk.ld, ck.data(), &ck.ld, dk.data(), &dk.ld, rcond, &tol, iwork.data(),
          dwork.data(), &ldwork, bwork.data(), &r.info);
  r.rcond << rcond[0], rcond[1], rcond[2], rcond[3];
  if (r.info == 0)
    r.controller = StateSpace(ak.take(n, n), bk.take(n, np2), ck.take(m2, n), dk.take(m2, np2));
  return r;
}

namespace {
long reduction_workspace(int n, int m, int p) {
  const long nn = n, mx = std::max({n, m, p});
  const long ldw1 = nn * (2 * nn + mx + 5) + nn * (nn + 1) / 2;
  const long ldw2 = nn * (m + p + 2) + 2L * m * p + std::min(n, m) + std::max(3L * m + 1, (long)std::min(n, m) + p);
  return std::max({1L, ldw1, ldw2}) * 2 + 1000;
}
}  // namespace

ReductionCall ab09md(const StateSpace& g, int order, double alpha) {
  const int n = g.states(), m = g.inputs(), p = g.outputs();
  Mat a(g.A), b(g.B), c(g.C);
  std::vector<double> hsv(std::max(1, n));
  const long lw = reduction_workspace(n, m, p);
  std::vector<double> dwork(lw);
  std::vector<int> iwork(std::max(1, n) + 16);
  const int ldwork = static_cast<int>(lw);
  const double tol = 0.0;
  int nr = order;
  ReductionCall r;
  ab09md_("C", "B", "S", "F", &n, &m, &p, &nr, &alpha, a.data(), &a.ld, b.data(), &b.ld, c.data(), &c.ld, &r.ns,
          hsv.data(), &tol, iwork.data(), dwork.data(), &ldwork, &r.iwarn, &r.info, 1, 1, 1, 1);
  if (r.info == 0) {
    r.model = StateSpace(a.take(nr, nr), b.take(nr, m), c.take(p, nr), g.D);
    r.hsv = Eigen::Map<Eigen::VectorXd>(hsv.data(), r.ns);
  }
  return r;
}

ReductionCall ab09ed(const StateSpace& g, int order, double alpha) {
  const int n = g.states(), m = g.inputs(), p = g.outputs();
  Mat a(g.A), b(g.B), c(g.C), d(g.D);
  std::vector<double> hsv(std::max(1, n));
  const long lw = reduction_workspace(n, m, p);
  std::vector<double> dwork(lw);
  std::vector<int> iwork(std::max({1, n, m}) + 16);
  const int ldwork = static_cast<int>(lw);
  const double tol1 = 0.0, tol2 = 0.0;
  int nr = order;
  ReductionCall r;
  ab09ed_("C", "S", "F", &n, &m, &p, &nr, &alpha, a.data(), &a.ld, b.data(), &b.ld, c.data(), &c.ld, d.data(),
          &d.ld, &r.ns, hsv.data(), &tol1, &tol2, iwork.data(), dwork.data(), &ldwork, &r.iwarn, &r.info, 1, 1, 1);
  if (r.info == 0) {
    r.model = StateSpace(a.take(nr, nr), b.take(nr, m), c.take(p, nr), d.take(p, m));
    r.hsv = Eigen::Map<Eigen::VectorXd>(hsv.data(), r.ns);
  }
  return r;
}

MinimalCall tb01pd(const StateSpace& g, double tol) {
  const int n = g.states(), m = g.inputs(), p = g.outputs();
  const int mp = std::max({1, m, p});
  Mat a(g.A), b(g.B, n, mp), c(g.C, mp, n);
  const long lw = std::max<long>(1, n + std::max({n, 3 * m, 3 * p})) * 4 + 1000;
  std::vector<double> dwork(lw);
  std::vector<int> iwork(n + mp + 16);
  const int ldwork = static_cast<int>(lw);
  int nr = 0;
  MinimalCall r;
  tb01pd_("M", "S", &n, &m, &p, a.data(), &a.ld, b.data(), &b.ld, c.data(), &c.ld, &nr, &tol, iwork.data(),
          dwork.data(), &ldwork, &r.info, 1, 1);
  if (r.info == 0) r.model = StateSpace(a.take(nr, nr), b.take(nr, m), c.take(p, nr), g.D);
  return r;
}

SplitCall tb01kd(const StateSpace& g, double alpha) {
  const int n = g.states(), m = g.inputs(), p = g.outputs();
  SplitCall r;
  Mat a(g.A), b(g.B), c(g.C), u(Eigen::MatrixXd::Zero(n, n));
  std::vector<double> wr(std::max(1, n)), wi(std::max(1, n));
  const long lw = std::max<long>(1, 3L * n) * 4 + 64L * n + 1000;
  std::vector<double> dwork(lw);
  const int ldwork = static_cast<int>(lw);
  tb01kd_("C", "S", "G", &n, &m, &p, &alpha, a.data(), &a.ld, b.data(), &b.ld, c.data(), &c.ld, &r.ndim, u.data(),
          &u.ld, wr.data(), wi.data(), dwork.data(), &ldwork, &r.info, 1, 1, 1);
  if (r.info == 0) r.model = StateSpace(a.take(n, n), b.take(n, m), c.take(p, n), g.D);
  return r;
}

ReductionCall sb16ad(const StateSpace& g, const StateSpace& k, int order, char weight, char jobc, char jobo,
                     double alpha) {
  const int n = g.states(), m = g.inputs(), p = g.outputs(), nc = k.states();
  Mat a(g.A), b(g.B), c(g.C), d(g.D), ac(k.A), bc(k.B), cc(k.C), dc(k.D);
  std::vector<double> hsv(std::max(1, nc));
  const long nn = n + nc, mp = m + p;
  const long lfreq = nn * (nn + 2 * mp) + std::max(nn * (nn + std::max({nn, (long)m, (long)p}) + 7), mp * (mp + 4));
  const long lw = 2L * nc * nc + std::max({1L, lfreq, 2L * nc * nc + 5L * nc}) + 64L * nn + 1000;
  std::vector<double> dwork(lw);
  std::vector<int> iwork(std::max<long>(1, 2 * nc + 2 * mp) + 16);
  const int ldwork = static_cast<int>(lw);
  const double tol1 = 0.0, tol2 = 0.0;
  const char dico = 'C', jobmr = 'B', equil = 'S', ordsel = 'F';
  int ncr = order;
  ReductionCall r;
  sb16ad_(&dico, &jobc, &jobo, &jobmr, &weight, &equil, &ordsel, &n, &m, &p, &nc, &ncr, &alpha, a.data(), &a.ld,
          b.data(), &b.ld, c.data(), &c.ld, d.data(), &d.ld, ac.data(), &ac.ld, bc.data(), &bc.ld, cc.data(), &cc.ld,
          dc.data(), &dc.ld, &r.ns, hsv.data(), &tol1, &tol2, iwork.data(), dwork.data(), &ldwork, &r.iwarn, &r.info,
          1, 1, 1, 1, 1, 1, 1);
  if (r.info == 0) {
    r.model = StateSpace(ac.take(ncr, ncr), bc.take(ncr, p), cc.take(m, ncr), dc.take(m, p));
    r.hsv = Eigen::Map<Eigen::VectorXd>(hsv.data(), r.ns);
  }
  return r;
}

LyapunovCall sb03md(const Eigen::MatrixXd& A, const Eigen::MatrixXd& C) {
  const int n = static_cast<int>(A.rows());
  LyapunovCall r;
  if (n == 0) return r;
  Mat a(A), u(Eigen::MatrixXd::Zero(n, n)), c(C);
  std::vector<double> wr(n), wi(n), dwork(std::max<long>(1, std::max(3L * n, 1L * n * n)) * 2 + 64L * n);
  std::vector<int> iwork(n * n + 16);
  const int ldwork = static_cast<int>(dwork.size());
  double sep = 0, ferr = 0;
  sb03md_("C", "X", "N", "T", &n, a.data(), &a.ld, u.data(), &u.ld, c.data(), &c.ld, &r.scale, &sep, &ferr, wr.data(),
          wi.data(), iwork.data(), dwork.data(), &ldwork, &r.info, 1, 1, 1, 1);
  if (r.info == 0 || r.info == n + 1) r.X = c.take(n, n);
  r.eig_re = Eigen::Map<Eigen::VectorXd>(wr.data(), n);
  return r;
}

StateSpace tb01id(const StateSpace& g, Eigen::VectorXd* scale) {
  const int n = g.states(), m = g.inputs(), p = g.outputs();
  if (n == 0) return g;
  Mat a(g.A), b(g.B), c(g.C);
  std::vector<double> s(n, 1.0);
  double maxred = 0.0;  // default 10
  int info = 0;
  tb01id_("A", &n, &m, &p, &maxred, a.data(), &a.ld, b.data(), &b.ld, c.data(), &c.ld, s.data(), &info, 1);
  if (info != 0) return g;
  if (scale) *scale = Eigen::Map<Eigen::VectorXd>(s.data(), n);
  return StateSpace(a.take(n, n), b.take(n, m), c.take(p, n), g.D);
}

}  // namespace hinflow::control::slicot
