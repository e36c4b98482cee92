#pragma once
// The program's configuration schema: every stage's section, in pipeline order.
// A stage adds its keys in src/hinflow/<stage>/schema.cpp (see io/schema.hpp) and its
// section here, once.
#include "hinflow/io/schema.hpp"

namespace hinflow::app {

const io::Schema& config_schema();

/// Checks the whole configuration (every section, every key; then each stage's cross-key
/// checks). InputError naming the first culprit.
void validate_config(const io::Config& cfg);

}  // namespace hinflow::app
