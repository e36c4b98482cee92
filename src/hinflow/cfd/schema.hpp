#pragma once
// hinflow::cfd — the [cfd] keys of the configuration (read by read_simulation_config,
// simulate.hpp; every key also documented in examples/cfd_*.toml).
//
// Purpose
//   config_section() declares each key of the nonlinear simulation (type, default, range,
//   one-line doc; io/schema.hpp). Cross-key checks (sensors inside the channel, routing
//   indices, fringe fractions) are in the reader.
// References
//   Baramov, Tutty & Rogers, IEEE TCST 12(1), 2004, Section III-C, eqs. (18)–(20), (27)–(33).
#include "hinflow/io/schema.hpp"

namespace hinflow::cfd {

/// [cfd] and its subtables grid, fringe, inflow, disturbance_pair, actuators, pump, sensors,
/// control, output, divergence.
const io::Section& config_section();

}  // namespace hinflow::cfd
