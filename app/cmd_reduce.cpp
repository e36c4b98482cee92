// hinflow reduce --model G.mat --order r --method hankel|balanced --out Gr.mat [--json]
// hinflow reduce --model K.mat --plant P.mat --order r --method performance|closed_loop|sb16ad|hankel|balanced
//                [--gamma-p G | --levels L1,L2,...] [--refine ROUNDS] --out Kr.mat
// Model reduction (control::hankel_reduction / balanced_truncation) or closed-loop-aware
// controller reduction (control/controller_reduction.hpp); writes Kr.mat and Kr.h5 with the
// reduced model and provenance. With --plant (a generalised plant with scalars nmeas, ncon, as
// hinflow design writes it), the closed-loop H-infinity norms of lft(P, K) and lft(P, Kr) are
// verified and reported; --refine then runs the fixed-order descent (control::refine_controller)
// from the reduced controller for that many rounds.
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>

#include "command.hpp"
#include "hinflow/control/controller_reduction.hpp"
#include "hinflow/control/reduce.hpp"
#include "hinflow/control/reduce_model.hpp"
#include "hinflow/control/statespace.hpp"
#include "hinflow/io/error.hpp"
#include "hinflow/io/progress.hpp"
#include "hinflow/io/matfile.hpp"

namespace hinflow::app {
namespace {
struct Args {
  std::string model, plant, out, method = "hankel";
  int order = -1, refine = 0;
  double gamma_p = 0;
  std::vector<double> levels{1.005, 1.01, 1.02, 1.05, 1.1};  // as design.reduction.performance_levels
  bool json = false;
};

void add_options(CLI::App& sub, Args& a) {
  sub.add_option("--model", a.model, ".mat (or .h5) with A, B, C, D (a controller u = K y when --plant is given)")->required();
  sub.add_option("--plant", a.plant,
                 "generalised plant .mat (A, B, C, D, nmeas, ncon; controls and measurements last) for closed-loop "
                 "methods and verification");
  sub.add_option("--order", a.order, "order of the reduced model")->required();
  sub.add_option("--method", a.method,
                 "hankel | balanced (the model alone); performance (reduces the central controller of the "
                 "parametrisation of --plant's controllers with gamma < gamma_p, weighted so that the loop stays "
                 "below gamma_p) | closed_loop (weighted by the closed loop of --plant, first order) | sb16ad "
                 "(SLICOT SB16AD, stability/performance weights from P22)")
      ->capture_default_str();
  sub.add_option("--gamma-p", a.gamma_p,
                 "method performance: the level gamma_p of the parametrisation (default: the best verified of "
                 "--levels x the closed-loop gamma of --model)");
  sub.add_option("--levels", a.levels, "method performance without --gamma-p: the levels gamma_p / gamma tried, each > 1")
      ->delimiter(',')
      ->capture_default_str();
  sub.add_option("--refine", a.refine,
                 "with --plant: rounds of fixed-order H-infinity descent from the reduced controller (0: none; "
                 "minutes per round at the paper's size)")
      ->capture_default_str();
  sub.add_option("--out", a.out, "reduced model .mat (an .h5 copy is written next to it)")->required();
  sub.add_flag("--json", a.json, "machine-readable output");
}

/// The request of the arguments, checked; the plant is read by read_plant.
control::ReduceRequest request(const Args& a) {
  control::ReduceRequest q;
  q.method = control::parse_reduction_method(a.method);
  q.order = a.order;
  q.gamma_p = a.gamma_p;
  q.levels = a.levels;
  q.refine = a.refine;
  q.model_name = a.model;
  q.plant_name = a.plant;
  require(a.gamma_p == 0 || (a.gamma_p > 0 && std::isfinite(a.gamma_p)), "--gamma-p: expected a positive number");
  require(!control::needs_loop(q.method) || !a.plant.empty(),
          "--method " + a.method + " needs --plant P.mat (the loop K sits in)");
  require(a.refine >= 0, "--refine: expected a number of rounds >= 0, got " + std::to_string(a.refine));
  require(a.refine == 0 || !a.plant.empty(), "--refine needs --plant P.mat (the loop K sits in)");
  return q;
}

/// The generalised plant of --plant and its sizes nmeas, ncon, into q.
void read_plant(control::ReduceRequest& q, const std::string& path) {
  q.plant = control::read_statespace_mat(path);
  q.has_plant = true;
  io::MatReader pr(path);
  require(pr.has("nmeas") && pr.has("ncon"), path + ": needs the scalars nmeas and ncon (as hinflow design writes them)");
  q.nmeas = static_cast<int>(pr.scalar("nmeas"));
  q.ncon = static_cast<int>(pr.scalar("ncon"));
}

/// control::reduce_model, with a progress bar over the descent of --refine.
control::ReduceOutcome reduce(const control::StateSpace& g, control::ReduceRequest q) {
  std::optional<io::Progress> bar;
  long shown = 0;
  if (q.refine > 0) {
    bar.emplace(static_cast<long>(q.refine) * control::RefineOptions{}.iterations, "refine");
    q.progress = [&](long done, long) {
      bar->tick(done - shown);
      shown = done;
    };
  }
  control::ReduceOutcome o = control::reduce_model(g, q);
  if (bar) bar->finish();
  return o;
}

/// The configuration stored in the outputs: the arguments as reduce.* keys.
std::string resolved_toml(const Args& a, double gamma_p) {
  io::Config cfg = load_config("", {});
  cfg.get("reduce.model", a.model);
  cfg.get("reduce.order", a.order);
  cfg.get("reduce.method", a.method);
  if (!a.plant.empty()) cfg.get("reduce.plant", a.plant);
  if (gamma_p > 0) cfg.get("reduce.gamma_p", gamma_p);
  if (a.refine > 0) cfg.get("reduce.refine", a.refine);
  return cfg.resolved_toml();
}

/// Writes --out and its .h5 sibling: the reduced model, toml and the scalars of the reduction.
void write_outputs(const Args& a, const control::ReduceOutcome& o, bool closed, const std::string& toml) {
  const control::ReductionResult& r = o.reduced;
  std::vector<std::pair<std::string, double>> extra{{"unstable_order", double(r.unstable_order)}};
  if (!closed) extra.insert(extra.end(), {{"error_bound", r.error_bound}, {"error_lower_bound", r.error_lower_bound}});
  if (!a.plant.empty()) extra.push_back({"closed_loop_gamma", o.gamma});
  if (o.gamma_p > 0) extra.push_back({"gamma_p", o.gamma_p});
  if (a.refine > 0) extra.push_back({"closed_loop_gamma_unrefined", o.gamma_unrefined});
  control::write_statespace_mat(a.out, r.model, toml, extra);
  control::write_statespace_h5(h5_sibling(a.out), r.model, toml, extra);
}

/// A closed-loop gamma for --json: the number, or "unstable".
io::Json gamma_json(double x) { return std::isfinite(x) ? io::Json(x) : io::Json("unstable"); }

/// The output of --json.
io::Json result_json(const Args& a, const control::ReduceOutcome& o, bool closed, const std::string& toml) {
  const control::ReductionResult& r = o.reduced;
  io::Json j;
  j["order"] = r.model.states();
  j["requested_order"] = a.order;
  j["method"] = a.method;
  if (!closed) {
    j["error_bound"] = r.error_bound;
    j["error_lower_bound"] = r.error_lower_bound;
  }
  if (!a.plant.empty()) {
    j["closed_loop_gamma_full"] = gamma_json(o.gamma_full);
    j["closed_loop_gamma"] = gamma_json(o.gamma);
  }
  if (o.gamma_p > 0) j["gamma_p"] = o.gamma_p;
  if (a.refine > 0) {
    j["refine_rounds"] = a.refine;
    j["closed_loop_gamma_unrefined"] = gamma_json(o.gamma_unrefined);
  }
  j["unstable_order"] = r.unstable_order;
  j["hankel_singular_values"] = std::vector<double>(r.hankel_singular_values.data(),
                                                    r.hankel_singular_values.data() + r.hankel_singular_values.size());
  j["out"] = a.out;
  j["out_h5"] = h5_sibling(a.out);
  io::add_provenance(j, toml);
  return j;
}

/// The line printed without --json; states is the order of --model.
void print_result(const Args& a, int states, const control::ReduceOutcome& o) {
  const control::ReductionResult& r = o.reduced;
  if (!a.plant.empty())
    std::printf("reduced %d -> %d states (%s%s): closed-loop gamma %.6g (full order %.6g) -> %s\n", states,
                r.model.states(), a.method.c_str(),
                o.gamma_p > 0 ? (", gamma_p " + std::to_string(o.gamma_p)).c_str() : "", o.gamma, o.gamma_full,
                a.out.c_str());
  else
    std::printf("reduced %d -> %d states (%s), error bound %.6g (lower %.6g) -> %s\n", states, r.model.states(),
                a.method.c_str(), r.error_bound, r.error_lower_bound, a.out.c_str());
}

int run(const Args& a) {
  control::ReduceRequest q = request(a);
  const bool closed = control::needs_loop(q.method);
  const control::StateSpace g = control::read_statespace(a.model);
  if (!a.plant.empty()) read_plant(q, a.plant);
  const control::ReduceOutcome o = reduce(g, std::move(q));
  const std::string toml = resolved_toml(a, o.gamma_p);
  write_outputs(a, o, closed, toml);
  if (a.json)
    print_json(result_json(a, o, closed, toml));
  else
    print_result(a, g.states(), o);
  return 0;
}

Register reg("reduce", "reduce a model (.mat), or a controller in the closed loop of its plant (--plant)",
             [](CLI::App& sub) {
               auto a = std::make_shared<Args>();
               add_options(sub, *a);
               return [a]() { return run(*a); };
             });
}  // namespace
}  // namespace hinflow::app
