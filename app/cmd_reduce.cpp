// hinflow reduce --model G.mat --order r --method hankel|balanced --out Gr.mat [--json]
// Model reduction (control::hankel_reduction / balanced_truncation); writes Gr.mat and
// Gr.h5 with the reduced model, its error bounds and provenance.
#include <cstdio>
#include <memory>

#include "command.hpp"
#include "hinflow/control/norms.hpp"
#include "hinflow/control/reduce.hpp"
#include "hinflow/control/statespace.hpp"
#include "hinflow/io/error.hpp"

namespace hinflow::app {
namespace {
std::string h5_sibling(const std::string& path) {
  const auto dot = path.find_last_of('.');
  const auto slash = path.find_last_of('/');
  const bool has_ext = dot != std::string::npos && (slash == std::string::npos || dot > slash);
  return (has_ext ? path.substr(0, dot) : path) + ".h5";
}
struct Args {
  std::string model, out, method = "hankel";
  int order = -1;
  bool json = false;
};
Register reg("reduce", "reduce a state-space model (.mat): Hankel-norm or balanced truncation", [](CLI::App& sub) {
  auto a = std::make_shared<Args>();
  sub.add_option("--model", a->model, ".mat (or .h5) with A, B, C, D")->required();
  sub.add_option("--order", a->order, "order of the reduced model")->required();
  sub.add_option("--method", a->method, "hankel | balanced")->capture_default_str();
  sub.add_option("--out", a->out, "reduced model .mat (an .h5 copy is written next to it)")->required();
  sub.add_flag("--json", a->json, "machine-readable output");
  return [a]() {
    require(a->method == "hankel" || a->method == "balanced",
            "--method: expected 'hankel' or 'balanced', got '" + a->method + "'");
    const control::StateSpace g = control::read_statespace(a->model);
    const control::ReductionResult r =
        a->method == "hankel" ? control::hankel_reduction(g, a->order) : control::balanced_truncation(g, a->order);
    io::Config cfg = load_config("", {});
    cfg.get("reduce.model", a->model);
    cfg.get("reduce.order", a->order);
    cfg.get("reduce.method", a->method);
    const std::string toml = cfg.resolved_toml();
    const std::vector<std::pair<std::string, double>> extra{{"error_bound", r.error_bound},
                                                            {"error_lower_bound", r.error_lower_bound},
                                                            {"unstable_order", double(r.unstable_order)}};
    control::write_statespace_mat(a->out, r.model, toml, extra);
    control::write_statespace_h5(h5_sibling(a->out), r.model, toml, extra);
    if (a->json) {
      io::Json j;
      j["order"] = r.model.states();
      j["requested_order"] = a->order;
      j["method"] = a->method;
      j["error_bound"] = r.error_bound;
      j["error_lower_bound"] = r.error_lower_bound;
      j["unstable_order"] = r.unstable_order;
      j["hankel_singular_values"] =
          std::vector<double>(r.hankel_singular_values.data(),
                              r.hankel_singular_values.data() + r.hankel_singular_values.size());
      j["out"] = a->out;
      j["out_h5"] = h5_sibling(a->out);
      io::add_provenance(j, toml);
      print_json(j);
    } else {
      std::printf("reduced %d -> %d states (%s), error bound %.6g (lower %.6g) -> %s\n", g.states(),
                  r.model.states(), a->method.c_str(), r.error_bound, r.error_lower_bound, a->out.c_str());
    }
    return 0;
  };
});
}  // namespace
}  // namespace hinflow::app
