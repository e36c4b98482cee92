// hinflow synth --plant P.mat --nmeas N --ncon M --out K.mat [--gamma-tol 1e-4] [--json]
// gamma-optimal H-infinity controller for a generalised plant (control::hinf_synthesis).
// P.mat holds A, B, C, D (and optionally scalars nmeas, ncon); the last ncon inputs are
// the controls, the last nmeas outputs the measurements. Writes K.mat and K.h5
// (A, B, C, D of the controller, gamma, closed-loop norm, provenance).
#include <cmath>
#include <cstdio>
#include <memory>

#include "command.hpp"
#include "hinflow/control/hinf.hpp"
#include "hinflow/control/statespace.hpp"
#include "hinflow/io/error.hpp"
#include "hinflow/io/matfile.hpp"

namespace hinflow::app {
namespace {
struct Args {
  std::string plant, out;
  int nmeas = -1, ncon = -1;
  double gamma_tol = 1e-4, gamma_max = 1e8;
  bool json = false;
};

Register reg("synth", "gamma-optimal H-infinity controller for a generalised plant (.mat)", [](CLI::App& sub) {
  auto a = std::make_shared<Args>();
  sub.add_option("--plant", a->plant, "generalised plant .mat with A, B, C, D")->required();
  sub.add_option("--nmeas", a->nmeas, "number of measurements (last outputs); default: variable nmeas in the file");
  sub.add_option("--ncon", a->ncon, "number of controls (last inputs); default: variable ncon in the file");
  sub.add_option("--out", a->out, "controller .mat (an .h5 copy is written next to it)")->required();
  sub.add_option("--gamma-tol", a->gamma_tol, "relative tolerance on the optimal gamma")->capture_default_str();
  sub.add_option("--gamma-max", a->gamma_max, "largest gamma tried")->capture_default_str();
  sub.add_flag("--json", a->json, "machine-readable output");
  return [a]() {
    require(a->gamma_tol > 0 && a->gamma_tol < 1, "--gamma-tol must lie in (0, 1)");
    require(a->gamma_max > 0, "--gamma-max must be positive");
    const control::StateSpace p = control::read_statespace_mat(a->plant);
    io::MatReader r(a->plant);
    const auto size = [&](const std::string& name, int given) {
      return given >= 0 ? given
                        : read_size(r, name, a->plant, "no --" + name + " given and no variable '" + name + "' in the file");
    };
    const int nmeas = size("nmeas", a->nmeas), ncon = size("ncon", a->ncon);
    io::Config cfg = load_config("", {});
    cfg.get("synth.plant", a->plant);
    cfg.get("synth.nmeas", nmeas);
    cfg.get("synth.ncon", ncon);
    cfg.get("synth.gamma_tol", a->gamma_tol);
    cfg.get("synth.gamma_max", a->gamma_max);
    control::HinfOptions o;
    o.gamma_tolerance = a->gamma_tol;
    o.gamma_max = a->gamma_max;
    const control::HinfResult res = control::hinf_synthesis(p, nmeas, ncon, o);
    const std::vector<std::pair<std::string, double>> extra{{"gamma", res.gamma},
                                                            {"gamma_lower", res.gamma_lower},
                                                            {"closed_loop_norm", res.closed_loop_norm},
                                                            {"closed_loop_stable", res.closed_loop_stable ? 1.0 : 0.0}};
    const std::string toml = cfg.resolved_toml();
    control::write_statespace_mat(a->out, res.controller, toml, extra);
    control::write_statespace_h5(h5_sibling(a->out), res.controller, toml, extra);
    if (a->json) {
      io::Json j;
      j["gamma"] = res.gamma;
      j["gamma_lower"] = res.gamma_lower;
      j["closed_loop_norm"] = res.closed_loop_norm;
      j["closed_loop_stable"] = res.closed_loop_stable;
      j["peak_frequency"] = std::isfinite(res.peak_frequency) ? io::Json(res.peak_frequency) : io::Json("inf");
      j["order"] = res.controller.states();
      j["iterations"] = res.iterations;
      j["out"] = a->out;
      j["out_h5"] = h5_sibling(a->out);
      io::add_provenance(j, toml);
      print_json(j);
    } else {
      std::printf("gamma = %.6g (rejected below %.6g), closed-loop norm %.6g, stable %s, controller order %d -> %s\n",
                  res.gamma, res.gamma_lower, res.closed_loop_norm, res.closed_loop_stable ? "yes" : "no",
                  res.controller.states(), a->out.c_str());
    }
    return 0;
  };
});
}  // namespace
}  // namespace hinflow::app
