#pragma once
// hinflow::io — JSON output (nlohmann::json), with provenance and atomic writes.
#include <string>

#include <nlohmann/json.hpp>

namespace hinflow::io {
using Json = nlohmann::ordered_json;
/// Adds "hinflow_version", "git_revision" (and "configuration" when given).
void add_provenance(Json& j, const std::string& resolved_toml = "");
/// Writes j (indented) to path via a temporary file.
void write_json(const std::string& path, const Json& j);
/// Reads a JSON file; InputError "cannot read 'path'" or "'path' is not valid JSON: ...".
Json read_json(const std::string& path);
}  // namespace hinflow::io
