#pragma once
// hinflow::control::Fxlms — multi-channel filtered-x LMS feedforward controller (adaptive).
//
// Generic: one scalar reference, M control outputs, L error signals and a model of the secondary
// path (outputs -> errors); nothing here knows about channels.
//
// Purpose
//   c2d_zoh(): zero-order-hold discretisation of a continuous StateSpace at sample period ts,
//     x[n+1] = Ad x[n] + Bd u[n], Ad = e^{A ts}, Bd = int_0^ts e^{A s} ds B (one exponential of the
//     augmented matrix [A B; 0 0] ts), C and D unchanged.
//   Fxlms: u_m(n) = sum_{k<N} w_mk r(n-k) (an FIR filter of N taps per output), adapted to minimise
//     sum_l e_l(n)^2 with the secondary path model S (L x M, discrete).
// Method (one call of step() per sample n)
//   1. Reference. r(n) = y_ref(n), or with feedback neutralisation r(n) = y_ref(n) - (S_ref * u)(n),
//      S_ref the 1 x M path from the outputs to the reference sensor (the sensor also sees the
//      actuators' own contribution, which would otherwise close a feedback loop through the filter).
//   2. Filtered references x_lm(n) = (S_lm * r)(n): the discrete model run once per output channel m
//      with r on its input m (M copies of its state), all L outputs read.
//   3. Power estimate p(n) = lambda p(n-1) + (1 - lambda) sum_{l,m} x_lm(n)^2, an exponential window
//      of time constant N samples (lambda = 1 - 1/N), bias-corrected by 1 - lambda^(n+1) so that it
//      is the windowed mean from the first sample on.
//   4. Update (when adapting, and only after a warm-up, by default the first N samples: the delay
//      lines and the power window full; a caller that knows the secondary path's settling may take
//      that instead): w_mk <- (1 - leakage) w_mk - mu sum_l e_l(n) x_lm(n-k), normalised:
//      mu = step_size / (eps + N p(n)). N p is the trace of the Hessian of the error power
//      with respect to the weights, so step_size < 2 is the normalised-LMS bound without delay.
//      A secondary path of delay delta samples lowers it (step_bound() below): broadband, to about
//      2 N / (N + delta) (Elliott 2001, Sec. 3.4); for a tone, whose two weight directions carry
//      eigenvalues N p / 2 each, the weight error along them is a delayed integrator of gain
//      step_size / 2 per sample, stable for step_size / 2 < 2 sin(pi / (2 (2 delta + 1))),
//      i.e. step_size < 4 sin(pi / (4 delta + 2)) (about pi / delta): far below 2 for long delays.
//      The warm-up matters: while the filtered references are still building up (the first samples
//      after rest, x_lm << S r in steady state) a normalised step scaled by their small power would
//      give weights, and outputs W r, far beyond what the error calls for.
//   5. Output u(n) = W [r(n) ... r(n-N+1)], held over the next sample; the neutralisation model
//      advances with it.
//   Model outputs at sample n are C z(n) + D v(n-1) (z after the inputs up to n-1, v the input held
//   over the last interval): the measurement at t_n is taken before the new output is applied, so
//   the errors, the filtered references and the neutralisation agree on what the sample sees.
// In the channel (cfd.control.type = "fxlms"; the rules for taps and step size: cfd/schema.cpp)
//   The TS wave is a tone, so the single-tone bound governs; the delta used is the energy centroid
//   of the secondary path's impulse response, not its phase delay at the wave's frequency, so the
//   bound is approximate: in the paper layout (768 x 49) 0.5 of it grew slowly, 0.1-0.25 converged.
//   Measured there with the defaults: 13.8x less rms shear at sensor 4, 7.9x 20 pi past it, against
//   about 150x of the H-infinity design (tests/design/test_pipeline.cpp).
// Errors
//   InputError for sizes that do not match (L, M, the neutralisation model), taps < 1, step_size or
//   leakage out of range, a model that is not finite.
// References
//   Elliott & Nelson, Active Control of Sound (1992); Elliott, Signal Processing for Active Control
//   (2001), Ch. 3 and 5. Fabbiane, Semeraro, Bagheri & Henningson, Appl. Mech. Rev. 66 (2014)
//   060801 (adaptive and model-based control of convectively unstable flows, FXLMS for TS waves);
//   Fabbiane, Simon, Fischer, Grundmann, Bagheri & Henningson, J. Fluid Mech. 767 (2015) R1 (the role
//   of adaptivity for robust laminar flow control); Simon, Fabbiane, Nemitz, Bagheri, Henningson &
//   Grundmann, Exp. Fluids 57 (2016) 160 (delayed-x LMS in flight).
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "hinflow/control/statespace.hpp"

namespace hinflow::control {

/// A discrete-time LTI model x[n+1] = A x[n] + B u[n], y[n] = C x[n] + D u[n-1] (see above).
struct DiscreteStateSpace {
  Eigen::MatrixXd A, B, C, D;
  double ts = 0;
  int states() const { return static_cast<int>(A.rows()); }
  int inputs() const { return static_cast<int>(B.cols()); }
  int outputs() const { return static_cast<int>(C.rows()); }
};

/// ZOH discretisation at ts > 0 (InputError for ts <= 0 or an inconsistent / non-finite model).
DiscreteStateSpace c2d_zoh(const StateSpace& g, double ts);

/// Impulse response of rows x cols of a discrete model: h[n] (n = 0 .. samples-1), each outputs x inputs.
std::vector<Eigen::MatrixXd> impulse_response(const DiscreteStateSpace& g, int samples);

/// Energy-centroid delay (samples) of the impulse response over `samples` samples,
/// sum n |h[n]|_F^2 / sum |h[n]|_F^2, and the length holding `fraction` of its energy.
struct PathTiming {
  double delay = 0;
  int settling = 0;
};
PathTiming path_timing(const DiscreteStateSpace& g, int samples, double fraction = 0.99);

/// Stability bound of step_size for N taps and a secondary path delay of delta samples, the lower
/// of the broadband and the single-tone bounds (Method 4): min(2 N / (N + delta), 4 sin(pi / (4 delta + 2))).
double step_bound(int taps, double delta);

struct FxlmsOptions {
  int taps = 64;           ///< N: FIR length per output
  double step_size = 0.1;  ///< normalised step (see Method 4)
  double leakage = 0;      ///< per-sample weight leakage, in [0, 1)
  double eps = 1e-30;      ///< regularisation of the normalisation
  int warmup = -1;         ///< samples after rest before the first update (-1: taps; see Method 4)
};

/// The complete state (public for checkpoints: restoring it continues bit-identically).
struct FxlmsState {
  Eigen::MatrixXd w;       ///< M x N weights
  Eigen::VectorXd r;       ///< N: r(n), r(n-1), ...
  Eigen::MatrixXd x;       ///< (L M) x N filtered references, row l + L m, column k = lag
  Eigen::MatrixXd z;       ///< states x M: model state per output channel
  double r_prev = 0;       ///< last r fed to the models
  Eigen::VectorXd zf;      ///< neutralisation model state
  Eigen::VectorXd u_prev;  ///< M: last output (input of the neutralisation model)
  double power = 0;        ///< exponentially windowed sum_{l,m} x_lm^2 (not bias-corrected)
  double samples = 0;      ///< samples seen (for the bias correction)
};

class Fxlms {
 public:
  /// secondary: L x M discrete model (outputs -> errors). neutralise: nullptr, or the 1 x M path
  /// outputs -> reference sensor at the same ts.
  Fxlms(DiscreteStateSpace secondary, const DiscreteStateSpace* neutralise, const FxlmsOptions& opt);

  /// One sample: the reference sensor y_ref(n) and the errors e(n) (L); adapt: update the weights.
  /// Returns u(n) (M), to be held over the next sample.
  const Eigen::VectorXd& step(double y_ref, const Eigen::VectorXd& e, bool adapt);
  /// Back to rest (weights, delay lines, models, power zero).
  void rest();

  int outputs() const { return m_; }
  int errors() const { return l_; }
  int taps() const { return opt_.taps; }
  const FxlmsOptions& options() const { return opt_; }
  const Eigen::VectorXd& output() const { return st_.u_prev; }
  /// The last reference r(n) (after neutralisation).
  double reference() const { return st_.r.size() ? st_.r(0) : 0.0; }
  bool neutralising() const { return neutral_; }

  FxlmsState& state() { return st_; }
  const FxlmsState& state() const { return st_; }
  /// InputError(what + ...) unless s has the sizes of this controller and is finite.
  void check_state(const FxlmsState& s, const std::string& what) const;

 private:
  DiscreteStateSpace s_, f_;
  bool neutral_ = false;
  FxlmsOptions opt_;
  int l_ = 0, m_ = 0;
  FxlmsState st_;
};

}  // namespace hinflow::control
