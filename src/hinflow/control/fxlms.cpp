#include "hinflow/control/fxlms.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>
#include <unsupported/Eigen/MatrixFunctions>

#include "hinflow/io/error.hpp"

namespace hinflow::control {

DiscreteStateSpace c2d_zoh(const StateSpace& g, double ts) {
  require(ts > 0 && std::isfinite(ts), fmt::format("c2d_zoh: the sample period must be positive, got {}", ts));
  try {
    g.check();
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("c2d_zoh: inconsistent model: ") + e.what());
  }
  require(g.A.allFinite() && g.B.allFinite() && g.C.allFinite() && g.D.allFinite(),
          "c2d_zoh: the model holds numbers that are not finite");
  const int n = g.states(), m = g.inputs();
  // exp([A B; 0 0] ts) = [Ad Bd; 0 I]
  Eigen::MatrixXd aug = Eigen::MatrixXd::Zero(n + m, n + m);
  aug.topLeftCorner(n, n) = g.A * ts;
  aug.topRightCorner(n, m) = g.B * ts;
  const Eigen::MatrixXd e = aug.exp();
  DiscreteStateSpace d;
  d.A = e.topLeftCorner(n, n);
  d.B = e.topRightCorner(n, m);
  d.C = g.C;
  d.D = g.D;
  d.ts = ts;
  return d;
}

std::vector<Eigen::MatrixXd> impulse_response(const DiscreteStateSpace& g, int samples) {
  // unit impulse at n = 0 held over one interval: h[0] = 0 (C x[0], x[0] = 0), h[1] = C B + D, ...
  std::vector<Eigen::MatrixXd> h;
  h.reserve(std::size_t(std::max(samples, 0)));
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(g.states(), g.inputs());
  for (int n = 0; n < samples; ++n) {
    if (n == 0) {
      h.push_back(Eigen::MatrixXd::Zero(g.outputs(), g.inputs()));
      x = g.B;
    } else {
      h.push_back(g.C * x + (n == 1 ? g.D : Eigen::MatrixXd::Zero(g.outputs(), g.inputs())));
      x = g.A * x;
    }
  }
  return h;
}

PathTiming path_timing(const DiscreteStateSpace& g, int samples, double fraction) {
  const auto h = impulse_response(g, samples);
  double e = 0, c = 0;
  for (int n = 0; n < samples; ++n) {
    const double a = h[std::size_t(n)].squaredNorm();
    e += a;
    c += n * a;
  }
  PathTiming t;
  if (!(e > 0)) return t;
  t.delay = c / e;
  double acc = 0;
  for (int n = 0; n < samples; ++n) {
    acc += h[std::size_t(n)].squaredNorm();
    if (acc >= fraction * e) {
      t.settling = n + 1;
      break;
    }
  }
  return t;
}

double step_bound(int taps, double delta) {
  const double d = std::max(delta, 0.0);
  return std::min(2.0 * taps / (taps + d), 4.0 * std::sin(3.14159265358979323846 / (4.0 * d + 2.0)));
}

Fxlms::Fxlms(DiscreteStateSpace secondary, const DiscreteStateSpace* neutralise, const FxlmsOptions& opt)
    : s_(std::move(secondary)), neutral_(neutralise != nullptr), opt_(opt) {
  require(opt_.taps >= 1, fmt::format("fxlms: taps must be >= 1, got {}", opt_.taps));
  require(opt_.step_size > 0 && std::isfinite(opt_.step_size),
          fmt::format("fxlms: step_size must be positive, got {}", opt_.step_size));
  require(opt_.leakage >= 0 && opt_.leakage < 1, fmt::format("fxlms: leakage must lie in [0, 1), got {}", opt_.leakage));
  require(opt_.eps >= 0, "fxlms: eps must be >= 0");
  require(opt_.warmup >= -1, "fxlms: warmup must be >= 0 (or -1: taps)");
  const int n = s_.states();
  require(s_.A.rows() == n && s_.A.cols() == n && s_.B.rows() == n && s_.C.cols() == n && s_.D.rows() == s_.C.rows() &&
              s_.D.cols() == s_.B.cols(),
          "fxlms: the secondary path model has inconsistent sizes");
  require(s_.A.allFinite() && s_.B.allFinite() && s_.C.allFinite() && s_.D.allFinite(),
          "fxlms: the secondary path model holds numbers that are not finite");
  l_ = s_.outputs();
  m_ = s_.inputs();
  require(l_ >= 1 && m_ >= 1, fmt::format("fxlms: the secondary path model is {} x {}; at least one error and one "
                                          "output are needed",
                                          l_, m_));
  if (neutral_) {
    f_ = *neutralise;
    const int nf = f_.states();
    require(f_.A.rows() == nf && f_.A.cols() == nf && f_.B.rows() == nf && f_.C.cols() == nf && f_.C.rows() == 1 &&
                f_.D.rows() == 1 && f_.D.cols() == f_.B.cols(),
            "fxlms: the neutralisation model has inconsistent sizes (it must have one output)");
    require(f_.inputs() == m_, fmt::format("fxlms: the neutralisation model has {} inputs, the controller {} outputs",
                                           f_.inputs(), m_));
    require(f_.A.allFinite() && f_.B.allFinite() && f_.C.allFinite() && f_.D.allFinite(),
            "fxlms: the neutralisation model holds numbers that are not finite");
  }
  rest();
}

void Fxlms::rest() {
  const int n = opt_.taps;
  st_.w = Eigen::MatrixXd::Zero(m_, n);
  st_.r = Eigen::VectorXd::Zero(n);
  st_.x = Eigen::MatrixXd::Zero(l_ * m_, n);
  st_.z = Eigen::MatrixXd::Zero(s_.states(), m_);
  st_.r_prev = 0;
  st_.zf = Eigen::VectorXd::Zero(neutral_ ? f_.states() : 0);
  st_.u_prev = Eigen::VectorXd::Zero(m_);
  st_.power = 0;
  st_.samples = 0;
}

void Fxlms::check_state(const FxlmsState& s, const std::string& what) const {
  const int n = opt_.taps;
  auto dims = [](const Eigen::MatrixXd& a) { return fmt::format("{} x {}", a.rows(), a.cols()); };
  require(s.w.rows() == m_ && s.w.cols() == n,
          fmt::format("{}: weights are {}, this controller has {} outputs x {} taps", what, dims(s.w), m_, n));
  require(s.r.size() == n, fmt::format("{}: reference delay line has {} entries, taps is {}", what, s.r.size(), n));
  require(s.x.rows() == l_ * m_ && s.x.cols() == n,
          fmt::format("{}: filtered references are {}, {} x {} needed", what, dims(s.x), l_ * m_, n));
  require(s.z.rows() == s_.states() && s.z.cols() == m_,
          fmt::format("{}: model states are {}, {} x {} needed", what, dims(s.z), s_.states(), m_));
  require(s.zf.size() == (neutral_ ? f_.states() : 0),
          fmt::format("{}: neutralisation state has {} entries, {} needed", what, s.zf.size(), neutral_ ? f_.states() : 0));
  require(s.u_prev.size() == m_, fmt::format("{}: last output has {} entries, {} needed", what, s.u_prev.size(), m_));
  require(s.w.allFinite() && s.r.allFinite() && s.x.allFinite() && s.z.allFinite() && s.zf.allFinite() &&
              s.u_prev.allFinite() && std::isfinite(s.r_prev) && std::isfinite(s.power) && s.power >= 0 &&
              std::isfinite(s.samples) && s.samples >= 0 && s.samples == std::floor(s.samples),
          what + ": holds numbers that are not finite or out of range");
}

const Eigen::VectorXd& Fxlms::step(double y_ref, const Eigen::VectorXd& e, bool adapt) {
  require(e.size() == l_, fmt::format("fxlms: {} error samples given, the model has {} error outputs", e.size(), l_));
  const int n = opt_.taps;
  // 1. reference, the actuators' own contribution removed
  double r = y_ref;
  if (neutral_) r -= (f_.C * st_.zf)(0) + (f_.D * st_.u_prev)(0);
  if (n > 1) st_.r.tail(n - 1) = st_.r.head(n - 1).eval();
  st_.r(0) = r;
  // 2. filtered references x_lm(n) = C z_m(n) + D_{:,m} r(n-1), then the models advance with r(n)
  if (n > 1) st_.x.rightCols(n - 1) = st_.x.leftCols(n - 1).eval();
  const Eigen::MatrixXd xs = s_.C * st_.z;  // L x M
  for (int m = 0; m < m_; ++m) st_.x.col(0).segment(m * l_, l_) = xs.col(m) + s_.D.col(m) * st_.r_prev;
  st_.z = s_.A * st_.z + s_.B * r;  // column m: input m driven by r
  st_.r_prev = r;
  // 3. power of the filtered references, exponential window of N samples
  const double lambda = 1.0 - 1.0 / n;
  st_.power = lambda * st_.power + (1.0 - lambda) * st_.x.col(0).squaredNorm();
  st_.samples += 1;
  const double pw = st_.power / (1.0 - std::pow(lambda, st_.samples));
  // 4. normalised, leaky update: w_m <- (1 - leak) w_m - mu sum_l e_l x_lm, once the delay lines are full
  if (adapt && st_.samples > (opt_.warmup < 0 ? n : opt_.warmup)) {
    const double mu = opt_.step_size / (opt_.eps + n * pw);
    for (int m = 0; m < m_; ++m) {
      Eigen::RowVectorXd grad = e.transpose() * st_.x.middleRows(m * l_, l_);
      if (std::isfinite(mu) && n * pw > 0) st_.w.row(m) = (1.0 - opt_.leakage) * st_.w.row(m) - mu * grad;
    }
  }
  // 5. output, then the neutralisation model advances with it
  Eigen::VectorXd u = st_.w * st_.r;
  if (neutral_) st_.zf = f_.A * st_.zf + f_.B * u;
  st_.u_prev = u;
  return st_.u_prev;
}

}  // namespace hinflow::control
