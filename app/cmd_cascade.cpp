// hinflow cascade CONFIG.toml --out DIR: N copies of the design's control block along the channel,
// the coupled linear closed loop of all of them (docs/design.md "Cascaded blocks").
#include <filesystem>

#include "command.hpp"
#include "hinflow/channel/freqresp.hpp"
#include "hinflow/design/cascade.hpp"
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
Register reg("cascade", "linear closed loop of N control blocks cascaded along the channel", [](CLI::App& sub) {
  auto a = std::make_shared<Args>();
  sub.add_option("config", a->config, "TOML configuration ([channel], [freqresp], [design], [cascade])");
  sub.add_option("--set", a->sets, "override a configuration key")->type_name("KEY=VALUE");
  sub.add_option("--out", a->out, "output folder")->required();
  sub.add_flag("--json", a->json, "print cascade.json to stdout");
  sub.add_flag("--no-figures", a->no_figures, "skip the figure");
  describe_keys(sub, {"channel", "freqresp", "design", "cascade"});
  return [a]() {
    io::Config cfg = load_config(a->config, a->sets);
    validate_config(cfg);
    auto chan = channel::read_model_parameters(cfg);
    auto job = channel::read_freqresp_job(cfg);
    auto p = design::read_design_parameters(cfg);
    auto c = design::read_cascade_parameters(cfg, chan, p);
    const auto blocks = design::load_cascade_blocks(c);
    const auto g = design::design_geometry(p);
    design::check_cascade(chan, g, p, blocks, c.x_end);
    io::ensure_directory(a->out);  // an unwritable folder is reported before the work starts
    const bool progress = !a->json && !io::Progress::is_quiet();
    const auto band = design::design_growth_band(chan, p, job.omega, progress);
    const auto r = design::cascade_analysis(chan, g, p, blocks, band, c.x_end, progress);
    design::write_cascade(a->out, r, cfg.resolved_toml());
    if (!a->no_figures) {
      namespace fs = std::filesystem;
      report::run_plot("plot_cascade.py", {(fs::path(a->out) / "cascade.h5").string(),
                                           (fs::path(a->out) / "cascade.json").string(), a->out});
    }
    if (a->json) {
      print_json(design::cascade_report(r));
    } else {
      std::printf("%zu block(s): at x_end = %.4g pi the shear is reduced %.4g times at omega = 0.22, at least %.4g "
                  "times in the growth band (band rms %.4g); coupling %.3g at 0.22, max |log10| %.3g in the band; "
                  "wrote %s\n",
                  blocks.size(), r.x_end / M_PI, r.total.at_reference, r.total.worst, r.total.band_rms,
                  r.coupling.at_reference, r.coupling.max_log10, a->out.c_str());
    }
    return 0;
  };
});
}  // namespace
}  // namespace hinflow::app
