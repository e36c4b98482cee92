#pragma once
#include <string>

namespace hinflow::io {
/// Semantic version of hinflow, e.g. "0.1.0".
std::string version();
/// Short git revision of the source tree at build time ("-dirty" when modified, "unknown" outside git).
std::string git_revision();
/// "hinflow 0.1.0 (git abc123)".
std::string version_string();
}  // namespace hinflow::io
