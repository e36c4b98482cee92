#include "hinflow/cfd/disturbance.hpp"

namespace hinflow::cfd {

InflowMode inflow_mode(const stability::OsMode& mode, const Eigen::VectorXd& y, cdouble amplitude) {
  InflowMode m;
  m.alpha = mode.alpha;
  m.omega = mode.omega.real();
  m.amplitude = amplitude;
  m.phi.resize(y.size());
  m.phi2.resize(y.size());
  for (int j = 0; j < y.size(); ++j) {
    m.phi(j) = mode.phi(y(j), 0);
    m.phi2(j) = mode.phi(y(j), 2);
  }
  return m;
}

Eigen::MatrixXd mode_field(const ChannelDns& dns, const std::vector<InflowMode>& modes, double t) {
  Eigen::MatrixXd p = Eigen::MatrixXd::Zero(dns.nx(), dns.ny());
  const double L = dns.options().length;
  for (const auto& md : modes)
    for (int i = 0; i < dns.nx(); ++i) {
      const double x = dns.x()(i) < L ? dns.x()(i) : dns.x()(i) - dns.lx();
      const cdouble e = md.amplitude * std::exp(cdouble(0, 1) * (md.alpha * x - md.omega * t));
      for (int j = 0; j < dns.ny(); ++j) p(i, j) += std::real(e * md.phi(j));
    }
  return p;
}

}  // namespace hinflow::cfd
