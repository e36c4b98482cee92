#pragma once
// hinflow::study — the [study] keys of a study file (read by read_study_spec, study.hpp; every
// key also documented in examples/study_re_pairs.toml).
//
// Purpose
//   config_section() declares the study's options (type, default, range, one-line doc;
//   io/schema.hpp) with the defaults of StudySpec and CheckOptions. [study.grid] is an open
//   table: its entries are the axes (one key with a list of values, or a linked axis), which
//   read_study_spec interprets.
#include "hinflow/io/schema.hpp"

namespace hinflow::study {

/// [study], [study.check] and the open table [study.grid].
const io::Section& config_section();

}  // namespace hinflow::study
