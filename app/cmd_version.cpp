// hinflow version [--json]: the version and git revision of this build.
#include "command.hpp"
#include "hinflow/io/version.hpp"

namespace hinflow::app {
namespace {
Register reg("version", "print the version and git revision", [](CLI::App& sub) {
  auto json = std::make_shared<bool>(false);
  sub.add_flag("--json", *json, "machine-readable output");
  return [json]() {
    if (*json) {
      io::Json j;
      j["version"] = io::version();
      j["git_revision"] = io::git_revision();
      print_json(j);
    } else {
      std::printf("%s\n", io::version_string().c_str());
    }
    return 0;
  };
});
}  // namespace
}  // namespace hinflow::app
