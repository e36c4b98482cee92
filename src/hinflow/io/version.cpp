#include "hinflow/io/version.hpp"

namespace hinflow::io {
namespace detail {
extern const char* const kVersion;
extern const char* const kGitRevision;
}  // namespace detail
std::string version() { return detail::kVersion; }
std::string git_revision() { return detail::kGitRevision; }
std::string version_string() { return "hinflow " + version() + " (git " + git_revision() + ")"; }
}  // namespace hinflow::io
