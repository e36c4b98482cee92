#pragma once
// hinflow::design — the [design] keys of the configuration (read by read_design_parameters,
// design.hpp; every key also documented in examples/paper.toml).
//
// Purpose
//   config_section() declares each key of the robust design (type, default, range, one-line
//   doc; io/schema.hpp), with the defaults of DesignParameters. Cross-key checks (order_min <=
//   order_max, the error band, omega_lo < omega_hi, one value per sensor or pair) are in the
//   reader.
// References
//   Baramov, Tutty & Rogers, IEEE TCST 12(1), 2004, Sections II-B to III-B, eqs. (21)–(26).
#include "hinflow/io/schema.hpp"

namespace hinflow::design {

/// [design] and its subtables fit, disturbance, weights, lmi, reduction, analysis, robustness.
const io::Section& config_section();
/// [cascade]: N copies of the design's block along the channel (hinflow cascade, cascade.hpp).
const io::Section& cascade_section();

/// A list of lengths written as strings ("10pi", "pi/2", "31.4"); InputError naming the key.
std::vector<double> read_lengths(io::SectionReader& r, const char* key);

}  // namespace hinflow::design
