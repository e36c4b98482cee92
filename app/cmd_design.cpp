// hinflow design CONFIG.toml --out DIR: the robust H-infinity design of Sections II-B to III-B.
#include <filesystem>

#include "command.hpp"
#include "hinflow/channel/freqresp.hpp"
#include "hinflow/design/design.hpp"
#include "hinflow/io/atomic.hpp"
#include "hinflow/io/progress.hpp"
#include "hinflow/report/report.hpp"

namespace hinflow::app {
namespace {
struct Args {
  std::string config, out;
  std::vector<std::string> sets;
  bool json = false, no_figures = false;
};
Register reg("design", "robust H-infinity design from the channel's frequency data (Figs. 6-11)", [](CLI::App& sub) {
  auto a = std::make_shared<Args>();
  sub.add_option("config", a->config, "TOML configuration ([channel], [freqresp], [design]; see examples/paper.toml)");
  sub.add_option("--set", a->sets, "override a configuration key")->type_name("KEY=VALUE");
  sub.add_option("--out", a->out, "output folder")->required();
  sub.add_flag("--json", a->json, "print design.json to stdout");
  sub.add_flag("--no-figures", a->no_figures, "skip the figures");
  describe_keys(sub, {"channel", "freqresp", "design"});
  return [a]() {
    io::Config cfg = load_config(a->config, a->sets);
    validate_config(cfg);
    auto chan = channel::read_model_parameters(cfg);
    auto job = channel::read_freqresp_job(cfg);
    auto p = design::read_design_parameters(cfg);
    io::ensure_directory(a->out);  // an unwritable folder is reported before the work starts
    auto r = design::run_design(chan, p, job.omega, !a->json && !io::Progress::is_quiet());
    design::write_design(a->out, r, cfg.resolved_toml());
    if (!a->no_figures) {
      namespace fs = std::filesystem;
      report::run_plot("plot_design.py", {(fs::path(a->out) / "design_data.h5").string(),
                                          (fs::path(a->out) / "closedloop.h5").string(),
                                          (fs::path(a->out) / "design.json").string(), a->out});
    }
    if (a->json) print_json(design::design_report(r));
    // An amplification that fails the design is said once, as its status (the first warning).
    const bool failed_downstream = r.guaranteed && !r.succeeded();
    for (std::size_t i = failed_downstream ? 1 : 0; i < r.warnings.size(); ++i)
      std::fprintf(stderr, "hinflow: design: warning: %s\n", r.warnings[i].c_str());
    if (!r.succeeded()) {
      // the outputs are written (for diagnosis), but the design failed its purpose
      std::fprintf(stderr, "hinflow: design: %s (outputs in %s)\n", r.status.c_str(), a->out.c_str());
      return 5;
    }
    if (!a->json)
      std::printf("gamma = %.6g < 1: robust stability guaranteed for the model set (rho = %.4g, robust-stability "
                  "margin %.3g), downstream reduction %.3g at omega = 0.22; plant order %d, controller order %d; "
                  "wrote %s\n",
                  r.gamma(), r.performance.rho, 1.0 / r.performance.norms.robust_stability,
                  r.analysis.reduction_022, r.plant.states(),
                  r.controller.states(), a->out.c_str());
    return 0;
  };
});
}  // namespace
}  // namespace hinflow::app
