#pragma once
// hinflow::channel — the paper's linearised model of the non-periodic channel (Section II-A).
//
// Purpose
//   Builds, for one frequency s, the constant-coefficient 5-point recurrence
//       sum_{k=-2}^{2} A_k(s) X_{n+k} = q r_n(s)                         (eq. (11) in frequency form)
//   for the Chebyshev–Galerkin coefficients X_n of the modified streamfunction Phi at
//   grid point x_n (eqs. (4)–(10)), and the wall-shear output
//       z_n = c^T X_n + f''(-1) l(x_n) q                                  (eqs. (7), (12)).
//   The system splits exactly into an even and an odd part in y (U = 1 - y^2 is even);
//   each Parity holds its own matrices.
// Method
//   - Space: the polynomials of degree <= M + 4 that satisfy Phi = Phi_y = 0 at y = ±1, i.e.
//     the paper's Chebyshev expansion (8) with the four coefficients xi_{M+1..M+4} eliminated
//     by (9). The Galerkin model does not depend on the basis of this space; for conditioning
//     we use Shen's Legendre basis (model.cpp), M + 1 functions with the parity of their index.
//   - Galerkin with the same functions as test functions and the unweighted L2 product,
//     integrals by Gauss–Legendre quadrature (exact). Integration by parts moves at most two
//     y-derivatives onto each factor: G = (phi, phi), S = (phi', phi'), H = (phi'', phi''),
//     P0 = (phi, U phi), P2 = (phi, U phi''). These are valid for the lifting f too, because
//     the test functions vanish with their first derivative at the walls.
//   - x-derivatives: the central differences (10); the printed fourth difference has a typo
//     and is (Phi_{i+2} - 4 Phi_{i+1} + 6 Phi_i - 4 Phi_{i-1} + Phi_{i-2}) / delta^4.
//   - Lifting f(y): f(-1) = 1, f(1) = f'(±1) = 0. "cubic": f = (1 - y)^2 (2 + y) / 4;
//     "quartic": cubic + (1 - y^2)^2 / 2 (a second valid lifting, for checks). The lifting
//     enters through l(x) sampled on the grid, differenced with the same stencils (so the
//     total streamfunction Phi + q l f is discretised consistently, as in the paper where
//     B_1n, B_2n depend on l(x_{n-2..n+2})).
//   - Equation at grid point n, projected on phi_k (linearised vorticity equation for
//     psi = Phi + q l f, eq. (6) with "nabla(fl)" read as nabla^2(fl)):
//       s (-S X + G d2 X) + P2 d1 X + P0 d3 X + 2 G d1 X - (G d4 X - 2 S d2 X + H X)/Re = -q (same with f l).
//   - Pump (eqs. (18)–(19)): q = Cp Bp / (s - Ap) u; q' = s q.
// References
//   Baramov, Tutty & Rogers, IEEE TCST 12(1):111–122, 2004, eqs. (4)–(12), (18)–(20).
#include <array>
#include <complex>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "hinflow/io/config.hpp"

namespace hinflow::channel {

using cd = std::complex<double>;

/// Lower-wall actuator layout: one input q drives dl/dx = +1 / -1 on these intervals.
struct PanelInterval {
  double begin, end;  ///< absolute x
  double slope;       ///< dl/dx on [begin, end] (eq. (20): +1 then -1 for a pair)
};

/// int_{-inf}^x of a unit step of dl/dx at `edge`: max(x - edge, 0) for width 0; for width > 0
/// the step spread over [edge - width/2, edge + width/2] by the C2 ramp S(t) = t - sin(2 pi t)/(2 pi),
/// t = (x - edge)/width + 1/2 in [0, 1]: width I(t), I(t) = t^2/2 + (cos 2 pi t - 1)/(4 pi^2). A panel
/// [a, b] of slope s gives l(x) = s (R(x, a) - R(x, b)): its flux and centre do not depend on width.
double panel_ramp_integral(double x, double edge, double width);

struct Pump {
  double Ap = -1.0, Bp = 100.0, Cp = 1.0;  ///< eqs. (18)–(19)
  cd transfer(cd s) const { return Cp * Bp / (s - Ap); }
};

struct ModelParameters {
  double re = 1e4;                  ///< Reynolds number U0 h / nu
  int chebyshev_order = 40;         ///< M in eq. (8)
  double delta = M_PI / 50;         ///< grid spacing in x (eq. (10))
  double x0 = 9 * M_PI;             ///< reference position of the panel pair (eq. (20))
  double data_begin = 0.0;          ///< first output point (absolute x)
  double data_end = 100 * M_PI;     ///< last output point (absolute x)
  int sample_every = 5;             ///< output spacing in grid points (one per 5-point segment)
  double padding = 100 * M_PI;      ///< extra channel at each end, zero end conditions
  std::string actuator = "pair";    ///< "pair" (eq. (20), zero net flux) or "single"
  double panel_length = M_PI / 2;   ///< length of one panel
  double panel_gap = M_PI / 2;      ///< gap between the two panels of a pair (centres pi apart)
  /// 0: eq. (20), dl/dx a top hat on each panel. > 0: each edge spread over this width, centred on
  /// it (panel_ramp_integral); the same profile as cfd.actuators.edge_width in the nonlinear solver.
  double panel_edge_width = 0;
  std::string lifting = "cubic";    ///< lifting function f(y): "cubic" or "quartic"
  Pump pump;
  int quadrature_points = 0;        ///< 0: M + 10 Gauss–Legendre points

  /// Panels of the actuator for a pair/single at x0.
  std::vector<PanelInterval> panels() const;
  /// Throws InputError naming the first non-physical value.
  void validate() const;
};

/// Reads section [channel] of a configuration (keys documented in examples/paper.toml).
ModelParameters read_model_parameters(io::Config& cfg);

/// Grid of the finite channel: x_n = x_begin + n delta, n = 0..points-1; points is a multiple
/// of 5 and every output point is the first point of a 5-point segment.
struct ChannelGrid {
  double x_begin = 0, delta = 0;
  int points = 0;
  int first_sample = 0;   ///< grid index of the first output point
  int samples = 0;        ///< number of output points
  int sample_every = 5;
  double x(int n) const { return x_begin + n * delta; }
  int sample_index(int p) const { return first_sample + p * sample_every; }
};

/// Lifting function f and its derivatives.
struct Lifting {
  std::string kind;
  double f(double y, int deriv) const;
};

/// Galerkin matrices of one parity block (size K x K) and the lifting projections (K).
struct Parity {
  int parity = 0;                                  ///< 0 even, 1 odd
  std::vector<int> modes;                          ///< Chebyshev indices m of this block
  Eigen::MatrixXd G, S, H, P0, P2;                 ///< (phi,phi), (phi',phi'), (phi'',phi''), (phi,U phi), (phi,U phi'')
  Eigen::VectorXd Gf, Sf, Hf, P0f, P2f;            ///< the same forms with f in place of phi_m
  Eigen::VectorXd c;                               ///< shear output: phi_m''(-1)
  int size() const { return static_cast<int>(modes.size()); }
};

class ChannelModel {
 public:
  explicit ChannelModel(const ModelParameters& p);
  const ModelParameters& parameters() const { return p_; }
  const ChannelGrid& grid() const { return grid_; }
  const std::array<Parity, 2>& parities() const { return par_; }
  /// Sample points relative to x0.
  std::vector<double> sample_points() const;

  /// A_k(s), k = -2..2, for one parity: returned as {A_-2, A_-1, A_0, A_1, A_2}.
  std::array<Eigen::MatrixXcd, 5> stencil(int parity, cd s) const;
  /// Forcing r_n(s) of the recurrence at grid point n (per unit q), for one parity.
  Eigen::VectorXcd forcing(int parity, int n, cd s) const;
  /// Grid indices [first, last] where the forcing is nonzero for a compact actuator;
  /// for a "single" panel the forcing is constant (= forcing(last)) downstream of last.
  std::pair<int, int> forcing_window() const { return window_; }
  bool forcing_extends_downstream() const { return p_.actuator == "single"; }
  /// l(x_n) sampled on the grid.
  double l(int n) const;
  /// l far downstream: 0 for a pair (zero net flux), the panel length for a single panel.
  double actuator_far_value() const;
  /// f''(-1): the lifting's direct contribution to the wall shear.
  double lifting_shear() const { return lifting_.f(-1.0, 2); }

 private:
  ModelParameters p_;
  ChannelGrid grid_;
  Lifting lifting_;
  std::array<Parity, 2> par_;
  std::vector<PanelInterval> panels_;
  std::pair<int, int> window_;
};

/// Finite-difference stencil weights of eq. (10) for derivative order d = 1..4 at offsets -2..2.
std::array<double, 5> fd_weights(int d, double delta);

}  // namespace hinflow::channel
