// hinflow tune --plant P1.mat [--plant P2.mat ...] --start K.mat --out K_tuned.mat [--json]
// One fixed-order controller for a set of generalised plants (control::refine_controller over
// the set: the multi-model descent, as MATLAB's hinfstruct over an array of plants). Every plant
// holds A, B, C, D and the scalars nmeas, ncon (as `hinflow design` writes plant.mat), all with
// the same nmeas, ncon and in the units of the starting controller. Writes K_tuned.mat and
// K_tuned.h5 with the verified closed-loop norm on each plant.
#include <cmath>
#include <cstdio>
#include <memory>

#include <fmt/format.h>

#include "command.hpp"
#include "hinflow/control/fixed_order.hpp"
#include "hinflow/control/norms.hpp"
#include "hinflow/control/statespace.hpp"
#include "hinflow/io/error.hpp"
#include "hinflow/io/matfile.hpp"
#include "hinflow/io/progress.hpp"

namespace hinflow::app {
namespace {

struct Args {
  std::vector<std::string> plants;
  std::string start, out;
  int rounds = 6, iterations = 80;
  bool json = false;
};

Register reg("tune", "one fixed-order controller for a set of generalised plants (multi-model H-infinity descent)",
             [](CLI::App& sub) {
  auto a = std::make_shared<Args>();
  sub.add_option("--plant", a->plants, "generalised plant .mat (A, B, C, D, nmeas, ncon); repeat for each plant")
      ->required();
  sub.add_option("--start", a->start, "stabilising starting controller .mat (A, B, C, D); its order is kept")
      ->required();
  sub.add_option("--out", a->out, "tuned controller .mat (an .h5 copy is written next to it)")->required();
  sub.add_option("--rounds", a->rounds, "descent restarts")->capture_default_str();
  sub.add_option("--iterations", a->iterations, "descent iterations per round")->capture_default_str();
  sub.add_flag("--json", a->json, "machine-readable output");
  return [a]() {
    require(a->rounds >= 1, "--rounds must be at least 1");
    require(a->iterations >= 1, "--iterations must be at least 1");
    std::vector<control::StateSpace> plants;
    int nmeas = -1, ncon = -1;
    for (const auto& path : a->plants) {
      plants.push_back(control::read_statespace_mat(path));
      const io::MatReader r(path);
      const auto size = [&](const std::string& name) {
        return read_size(r, name, "--plant " + path, "no variable '" + name + "' (the design's plant.mat has it)");
      };
      const int nm = size("nmeas"), nc = size("ncon");
      require(nmeas < 0 || (nm == nmeas && nc == ncon),
              fmt::format("--plant {}: nmeas = {}, ncon = {}, the first plant has {}, {}", path, nm, nc, nmeas, ncon));
      nmeas = nm, ncon = nc;
    }
    const control::StateSpace k0 = control::read_statespace_mat(a->start);
    require(k0.inputs() == nmeas && k0.outputs() == ncon,
            fmt::format("--start {}: {} inputs, {} outputs; the plants have nmeas = {}, ncon = {}", a->start,
                        k0.inputs(), k0.outputs(), nmeas, ncon));
    for (std::size_t i = 0; i < plants.size(); ++i)
      require(std::isfinite(control::closed_loop_hinf_norm(plants[i], k0, nmeas, ncon)),
              fmt::format("--start {}: the controller does not stabilise --plant {}", a->start, a->plants[i]));
    io::Config cfg = load_config("", {});
    cfg.get("tune.plants", a->plants);
    cfg.get("tune.start", a->start);
    cfg.get("tune.rounds", a->rounds);
    cfg.get("tune.iterations", a->iterations);
    control::RefineOptions o;
    o.rounds = a->rounds;
    o.iterations = a->iterations;
    io::Progress bar(static_cast<long>(o.rounds) * o.iterations, "tune");
    long shown = 0;
    o.progress = [&](long done, long) {
      bar.tick(done - shown);
      shown = done;
    };
    const control::MultiRefineResult res = control::refine_controller(plants, nmeas, ncon, k0, o);
    bar.finish();
    std::vector<std::pair<std::string, double>> extra{{"gamma", res.worst}, {"gamma_start", res.worst_start}};
    for (std::size_t i = 0; i < plants.size(); ++i) extra.emplace_back(fmt::format("gamma_plant_{}", i + 1), res.gamma[i]);
    const std::string toml = cfg.resolved_toml();
    control::write_statespace_mat(a->out, res.controller, toml, extra);
    control::write_statespace_h5(h5_sibling(a->out), res.controller, toml, extra);
    if (a->json) {
      io::Json j;
      j["worst_gamma_start"] = res.worst_start;
      j["worst_gamma"] = res.worst;
      io::Json rows = io::Json::array();
      for (std::size_t i = 0; i < plants.size(); ++i)
        rows.push_back({{"plant", a->plants[i]}, {"gamma_start", res.gamma_start[i]}, {"gamma", res.gamma[i]}});
      j["plants"] = rows;
      j["order"] = res.controller.states();
      j["evaluations"] = res.evaluations;
      j["out"] = a->out;
      j["out_h5"] = h5_sibling(a->out);
      io::add_provenance(j, toml);
      print_json(j);
    } else {
      for (std::size_t i = 0; i < plants.size(); ++i)
        std::printf("%s: gamma %.6g -> %.6g\n", a->plants[i].c_str(), res.gamma_start[i], res.gamma[i]);
      std::printf("worst gamma %.6g -> %.6g, order %d -> %s\n", res.worst_start, res.worst, res.controller.states(),
                  a->out.c_str());
    }
    return 0;
  };
});

}  // namespace
}  // namespace hinflow::app
