// hinflow simulate CONFIG.toml --out DIR [--set key=value]... [--restart CHECKPOINT] [--json]
//
// Nonlinear 2-D Navier–Stokes simulation of the non-periodic channel with wall panels,
// shear sensors and a controller in the loop (Section III-C, eqs. (27)–(33)).
// Exit status: 0 done; 2 bad input; 4 the flow diverged (time and place printed, the last
// checkpoint kept in DIR/checkpoint.h5).
#include "command.hpp"
#include "hinflow/cfd/simulate.hpp"
#include "hinflow/io/error.hpp"

namespace hinflow::app {
namespace {

struct Args {
  std::string config, out, restart;
  std::vector<std::string> sets;
  bool json = false;
};

Register reg("simulate", "nonlinear Navier-Stokes simulation of the channel with controllers in the loop (Sec. III-C)",
             [](CLI::App& sub) {
  auto a = std::make_shared<Args>();
  sub.add_option("config", a->config, "TOML configuration with a [cfd] section (see examples/cfd_*.toml)")->required();
  sub.add_option("--out", a->out, "output directory (simulation.h5, fields.h5/.xmf, checkpoint.h5, summary.json)")
      ->required();
  sub.add_option("--set", a->sets, "override a configuration key, e.g. --set cfd.t_end=50")->type_name("KEY=VALUE");
  sub.add_option("--restart", a->restart, "continue bit-identically from DIR/checkpoint.h5 of an earlier run");
  sub.add_flag("--json", a->json, "print a JSON summary");
  describe_keys(sub, {"cfd"});
  return [a]() {
    io::Config cfg = load_config(a->config, a->sets);
    validate_config(cfg);
    auto sim = cfd::read_simulation_config(cfg);
    cfd::RunOptions opt;
    opt.out_dir = a->out;
    opt.restart = a->restart;
    for (const auto& w : sim.warnings) std::fprintf(stderr, "hinflow: simulate: warning: %s\n", w.c_str());
    auto res = cfd::run_simulation(sim, opt, cfg.resolved_toml());
    for (std::size_t i = sim.warnings.size(); i < res.warnings.size(); ++i)  // found while running
      std::fprintf(stderr, "hinflow: simulate: warning: %s\n", res.warnings[i].c_str());
    if (a->json) {
      io::Json j;
      j["out"] = a->out;
      j["status"] = res.diverged ? "diverged" : "ok";
      j["steps"] = res.steps;
      j["ms_per_step"] = res.ms_per_step;
      j["sensor_rms_last_quarter"] = res.sensor_rms;
      if (res.diverged) j["t_fail"] = res.t_fail, j["x_fail"] = res.x_fail;
      io::add_provenance(j);
      print_json(j);
    } else if (!res.diverged) {
      std::printf("wrote %s: %ld steps, %.3f ms/step\n", a->out.c_str(), res.steps, res.ms_per_step);
    }
    if (res.diverged) {
      std::fprintf(stderr, "hinflow: simulate: %s\n", res.message.c_str());
      return 4;
    }
    return 0;
  };
});

}  // namespace
}  // namespace hinflow::app
