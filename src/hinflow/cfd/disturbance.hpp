#pragma once
// hinflow::cfd — inlet Orr–Sommerfeld disturbances (paper eq. (31), Figs. 12–16).
//
// Purpose
//   inflow_mode(): samples an Orr–Sommerfeld spatial mode (phi, phi'') at the solver's
//   Chebyshev nodes, with a complex amplitude, as the fringe's inlet target.
//   mode_field(): the same mode as a streamfunction field Re[a phi(y) e^{i(alpha x - omega t)}]
//   on the physical part of the grid (x < L); used as an initial condition so that runs
//   start near their time-periodic state.
// References
//   Baramov, Tutty & Rogers, IEEE TCST 12(5), 2004, eqs. (31)–(32) and the text after (32).
#include <vector>

#include "hinflow/cfd/solver.hpp"
#include "hinflow/stability/orr_sommerfeld.hpp"

namespace hinflow::cfd {

InflowMode inflow_mode(const stability::OsMode& mode, const Eigen::VectorXd& y, cdouble amplitude);

/// psi'(x_i, y_j, t) of the inlet modes continued downstream (x < L) and, in the fringe,
/// upstream of the inlet (x - Lx), i.e. exactly the fringe target there.
Eigen::MatrixXd mode_field(const ChannelDns& dns, const std::vector<InflowMode>& modes, double t);

}  // namespace hinflow::cfd
