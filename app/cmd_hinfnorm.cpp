// hinflow hinfnorm --model G.mat [--json]: peak gain of a state-space model (AB13DD).
#include <cmath>
#include <cstdio>
#include <memory>

#include "command.hpp"
#include "hinflow/control/norms.hpp"
#include "hinflow/control/statespace.hpp"

namespace hinflow::app {
namespace {
Register reg("hinfnorm", "H-infinity norm and peak frequency of a state-space model (.mat)", [](CLI::App& sub) {
  auto model = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  sub.add_option("--model", *model, ".mat (or .h5) with A, B, C, D")->required();
  sub.add_flag("--json", *json, "machine-readable output");
  return [model, json]() {
    const control::StateSpace g = control::read_statespace(*model);
    const control::HinfNormResult r = control::hinf_norm(g);
    auto num = [](double v) { return std::isfinite(v) ? io::Json(v) : io::Json("inf"); };
    if (*json) {
      io::Json j;
      j["hinf_norm"] = r.stable ? num(r.norm) : io::Json("inf");
      j["linf_norm"] = num(r.norm);
      j["peak_frequency"] = num(r.peak_frequency);
      j["stable"] = r.stable;
      j["order"] = g.states();
      io::add_provenance(j);
      print_json(j);
    } else {
      std::printf("hinf_norm = %.10g at omega = %.10g%s\n", r.stable ? r.norm : INFINITY, r.peak_frequency,
                  r.stable ? "" : " (unstable model; the L-infinity norm is shown as linf)");
      if (!r.stable) std::printf("linf_norm = %.10g\n", r.norm);
    }
    return 0;
  };
});
}  // namespace
}  // namespace hinflow::app
