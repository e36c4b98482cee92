#include "hinflow/io/json.hpp"

#include <fstream>

#include "hinflow/io/atomic.hpp"
#include "hinflow/io/error.hpp"
#include "hinflow/io/version.hpp"

namespace hinflow::io {
void add_provenance(Json& j, const std::string& resolved_toml) {
  j["hinflow_version"] = version();
  j["git_revision"] = git_revision();
  if (!resolved_toml.empty()) j["configuration"] = resolved_toml;
}
void write_json(const std::string& path, const Json& j) { write_text_atomic(path, j.dump(2) + "\n"); }
Json read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("cannot read '" + path + "'");
  try {
    return Json::parse(in);
  } catch (const std::exception& e) {
    throw InputError("'" + path + "' is not valid JSON: " + e.what());
  }
}
}  // namespace hinflow::io
