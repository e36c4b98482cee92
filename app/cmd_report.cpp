// hinflow report DIR: figures (PNG) and summary.md from the stored data of a results folder.
#include "command.hpp"
#include "hinflow/report/report.hpp"

namespace hinflow::app {
namespace {
Register reg("report", "figures and a summary from the stored data of a results folder", [](CLI::App& sub) {
  auto dir = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  sub.add_option("dir", *dir, "results folder (as written by scripts/run-paper.sh)")->required();
  sub.add_flag("--json", *json, "print the list of files written as JSON");
  return [dir, json]() {
    auto r = report::make_report(*dir);
    if (*json) {
      io::Json j;
      j["summary"] = r.summary;
      j["figures"] = r.figures;
      j["page"] = r.page;
      print_json(j);
    } else {
      std::printf("wrote %s, %s and %zu figures\n", r.summary.c_str(), r.page.c_str(), r.figures.size());
    }
    return 0;
  };
});
}  // namespace
}  // namespace hinflow::app
