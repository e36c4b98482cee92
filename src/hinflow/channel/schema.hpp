#pragma once
// hinflow::channel — the [channel] and [freqresp] keys of the configuration.
//
// Purpose
//   model_section() declares the keys of the linear model (read by read_model_parameters,
//   model.hpp), freqresp_section() those of the frequency-response job (read_freqresp_job,
//   freqresp.hpp): type, default, range and a one-line doc each (io/schema.hpp).
// References
//   Baramov, Tutty & Rogers, IEEE TCST 12(1), 2004, Section II-A, eqs. (8)–(20).
#include "hinflow/io/schema.hpp"

namespace hinflow::channel {

/// [channel]: Reynolds number, Galerkin order, grid, panels, pump (eqs. (8)–(20)).
const io::Section& model_section();
/// [freqresp]: frequencies, method, threads.
const io::Section& freqresp_section();

}  // namespace hinflow::channel
