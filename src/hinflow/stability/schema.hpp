#pragma once
// hinflow::stability — the [stability] keys of the configuration (read by `hinflow os`).
//
// Purpose
//   config_section() declares the keys (schema.hpp of io: type, default, range, doc);
//   read_os_config() reads them. The CLI options --re and --n override stability.re and
//   stability.n.
// Errors
//   InputError naming the key (out of range, wrong type).
#include "hinflow/io/schema.hpp"
#include "hinflow/stability/orr_sommerfeld.hpp"

namespace hinflow::stability {

/// [stability]: re, n.
const io::Section& config_section();

struct OsConfig {
  double re = 1e4;               ///< Reynolds number U0 h / nu
  OrrSommerfeldOptions options;  ///< Chebyshev order n
};
OsConfig read_os_config(io::Config& cfg);

}  // namespace hinflow::stability
