#pragma once
// hinflow::numerics — Chebyshev polynomials and quadrature on [-1, 1].
//
// chebyshev_T(m, y, d): d-th derivative (d = 0..4) of T_m at y, by the
//   three-term recurrences for T and its derivatives (exact up to rounding).
// gauss_legendre(n): nodes and weights, exact for polynomials of degree 2n-1.
// chebyshev_lobatto(N): y_j = cos(pi j / N), j = 0..N (y_0 = 1).
// chebyshev_diff(N): the (N+1)x(N+1) collocation differentiation matrix on those
//   nodes (Trefethen, Spectral Methods in MATLAB, 2000, cheb.m), with the
//   negative-sum trick for the diagonal.
#include <Eigen/Dense>

namespace hinflow::numerics {

double chebyshev_T(int m, double y, int deriv = 0);
/// Values T_0..T_M and derivatives up to order `deriv` at y: result(d, m).
Eigen::MatrixXd chebyshev_T_all(int M, double y, int deriv);

struct Quadrature {
  Eigen::VectorXd nodes, weights;
};
Quadrature gauss_legendre(int n);

Eigen::VectorXd chebyshev_lobatto(int N);
Eigen::MatrixXd chebyshev_diff(int N);

/// Evaluates the Chebyshev series sum_m c_m T_m^{(deriv)}(y).
double chebyshev_series(const Eigen::VectorXd& c, double y, int deriv = 0);

}  // namespace hinflow::numerics
