// run_study(): plan, skip what is finished, uncontrolled runs, points, gather, table (study.hpp).
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>

#include "hinflow/cfd/probes.hpp"
#include "hinflow/io/atomic.hpp"
#include "hinflow/io/error.hpp"
#include "hinflow/io/interrupt.hpp"
#include "hinflow/io/progress.hpp"
#include "hinflow/study/study.hpp"

namespace fs = std::filesystem;

namespace hinflow::study {
namespace {

using clock_type = std::chrono::steady_clock;
double since(clock_type::time_point t) { return std::chrono::duration<double>(clock_type::now() - t).count(); }

// cfd::run_simulation with RunOptions::progress = false still prints its bar's final line; the
// study's nonlinear runs are silent (its own lines report them).
// A nonlinear run with cfd.threads > 0 sets the process's OpenMP thread count
// (omp_set_num_threads); the study restores its own for the designs that follow.
struct SilentProgress {
  bool was = io::Progress::is_quiet();
  int threads = omp_get_max_threads();
  SilentProgress() { io::Progress::set_quiet(true); }
  ~SilentProgress() {
    io::Progress::set_quiet(was);
    omp_set_num_threads(threads);
  }
};
cfd::RunResult simulate_silently(const cfd::SimulationConfig& sim, const std::string& out, const std::string& toml) {
  SilentProgress quiet;
  cfd::RunOptions ro;
  ro.out_dir = out;
  ro.progress = false;
  return cfd::run_simulation(sim, ro, toml);
}

std::optional<io::Json> read_json_file(const fs::path& p) {
  std::ifstream in(p);
  if (!in) return std::nullopt;
  try {
    return io::Json::parse(in);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

// A hidden temporary folder next to final, renamed onto it when complete (a SIGKILL leaves only
// hidden leftovers, removed by the next run of the same point).
std::string hidden(const fs::path& final, const char* what) {
  std::string s(".");  // built step by step: GCC 12 warns (-Wrestrict, a false positive) on "." + string + ...
  s += final.filename().string();
  s += what;
  return s;
}
fs::path temporary_folder(const fs::path& final) {
  return final.parent_path() / (hidden(final, ".tmp.") + std::to_string(::getpid()));
}
void remove_leftovers(const fs::path& final) {
  std::error_code ec;
  const std::string prefix = hidden(final, ".");
  for (const auto& e : fs::directory_iterator(final.parent_path(), ec))
    if (e.path().filename().string().rfind(prefix, 0) == 0) fs::remove_all(e.path(), ec);
}
void commit_folder(const fs::path& tmp, const fs::path& final) {
  std::error_code ec;
  fs::path old;  // the earlier version, moved aside until the new one is in place
  if (fs::exists(final)) {
    old = final.parent_path() / (hidden(final, ".old.") + std::to_string(::getpid()));
    fs::remove_all(old, ec);
    fs::rename(final, old, ec);
    if (ec) throw InputError("cannot replace '" + final.string() + "': " + ec.message());
  }
  fs::rename(tmp, final, ec);
  if (ec) throw InputError("cannot move '" + tmp.string() + "' into place: " + ec.message());
  if (!old.empty()) fs::remove_all(old, ec);
}

io::Json poles_json(const std::vector<std::vector<std::complex<double>>>& rows) {
  io::Json j = io::Json::array();
  for (const auto& r : rows) {
    io::Json a = io::Json::array();
    for (const auto& z : r) a.push_back({z.real(), z.imag()});
    j.push_back(a);
  }
  return j;
}
std::vector<std::vector<std::complex<double>>> poles_from(const io::Json& j) {
  std::vector<std::vector<std::complex<double>>> rows;
  for (const auto& r : j) {
    rows.emplace_back();
    for (const auto& z : r) rows.back().emplace_back(z[0].get<double>(), z[1].get<double>());
  }
  return rows;
}

io::Json base_record(const PointPlan& p, int rank) {
  io::Json r;
  r["id"] = p.id;
  r["name"] = p.name;
  r["parameters"] = p.parameters;
  r["status"] = "pending";
  r["error"] = "";
  r["rank"] = rank;
  return r;
}

io::Json design_json(const DesignNumbers& n) {
  return {{"gamma", n.gamma},
          {"rho", n.rho},
          {"rs_norm", n.rs_norm},
          {"closed_loop_stable", n.closed_loop_stable},
          {"closed_loop_abscissa", n.closed_loop_abscissa},
          {"theorem1_ratio", n.theorem1_ratio},
          {"reduction_022", n.reduction_022},
          {"reduction_band_min", n.reduction_band_min},
          {"reduction_band_max", n.reduction_band_max},
          {"reduction_peak", n.reduction_peak},
          {"growth_peak_omega", n.growth_peak_omega},
          {"far_reduction_band_min", n.far_reduction_band_min},
          {"far_reduction_band_rms", n.far_reduction_band_rms},
          {"peak_control", n.peak_control},
          {"model_order", n.model_order},
          {"plant_order", n.plant_order},
          {"controller_order", n.controller_order},
          {"fits_converged", n.fits_converged},
          {"reduced_orders", n.reduced_orders},
          {"reduced_gamma", n.reduced_gamma},
          {"seconds", n.seconds},
          {"note", n.note},
          {"warnings", n.warnings}};
}

// The stored record of a finished point, or nothing (absent, other configuration, retry).
std::optional<io::Json> finished(const fs::path& dir, const PointPlan& p, bool retry_failed) {
  if (!p.valid) return std::nullopt;  // invalid points are re-checked (cheaply) on every run
  auto j = read_json_file(dir / "points" / p.name / "point.json");
  if (!j || !j->is_object() || j->value("configuration", std::string()) != p.resolved_toml) return std::nullopt;
  if (retry_failed && j->value("status", std::string()) == "failed") return std::nullopt;
  return j;
}

std::optional<io::Json> uncontrolled_result(const fs::path& dir, const PointPlan& p) {
  auto j = read_json_file(dir / "uncontrolled" / p.uncontrolled_key / "result.json");
  if (!j || j->value("configuration", std::string()) != p.uncontrolled_toml) return std::nullopt;
  return j;
}

void run_uncontrolled(const fs::path& dir, const PointPlan& p) {
  const fs::path final = dir / "uncontrolled" / p.uncontrolled_key;
  io::ensure_directory(final.parent_path().string());
  remove_leftovers(final);
  const fs::path tmp = temporary_folder(final);
  io::ensure_directory(tmp.string());
  const auto t0 = clock_type::now();
  io::Json r;
  r["key"] = p.uncontrolled_key;
  try {
    const auto res = simulate_silently(p.uncontrolled, tmp.string(), p.uncontrolled_toml);
    r["status"] = res.diverged ? "diverged" : "ok";
    r["error"] = res.message;
    r["sensor_x"] = p.uncontrolled.sensor_x;
    r["sensor_rms_last_quarter"] = res.sensor_rms;
    r["forcing_omega"] = res.forcing_omega;
    r["sensor_amplitude_last_quarter"] = cfd::amplitude_rows(res.sensor_amplitude);
    r["max_wall_shear"] = res.max_wall_shear;
  } catch (const io::Interrupted&) {
    std::error_code ec;
    fs::remove_all(tmp, ec);
    throw;
  } catch (const std::exception& e) {
    r["status"] = "failed";
    r["error"] = e.what();
  }
  r["seconds"] = since(t0);
  io::add_provenance(r, p.uncontrolled_toml);
  io::write_json((tmp / "result.json").string(), r);
  commit_folder(tmp, final);
}

// The cascade of a finished design in folder tmp: the coupled linear loop of the point's
// controller in every block (points/<name>/cascade/). Returns the record's "cascade".
io::Json run_cascade(const fs::path& tmp, const PointPlan& p, const design::DesignResult& r,
                     design::CascadeAnalysis& a) {
  auto c = p.cascade_params;
  for (auto& f : c.controllers) f = (tmp / f).string();
  const auto blocks = design::load_cascade_blocks(c);
  a = design::cascade_analysis(p.channel, r.geometry, p.design, blocks, r.disturbance.band(), c.x_end, false);
  design::write_cascade((tmp / "cascade").string(), a, p.resolved_toml);
  double spacing = NAN;
  for (std::size_t b = 1; b < c.shifts.size(); ++b)
    spacing = std::isnan(spacing) ? c.shifts[b] - c.shifts[b - 1] : std::min(spacing, c.shifts[b] - c.shifts[b - 1]);
  return {{"blocks", static_cast<int>(blocks.size())},
          {"spacing", spacing},
          {"x_end", a.x_end},
          {"reduction_022", a.total.at_reference},
          {"reduction_worst", a.total.worst},
          {"worst_omega", a.total.worst_omega},
          {"band_rms", a.total.band_rms},
          {"coupling_022", a.coupling.at_reference},
          {"coupling_max_log10", a.coupling.max_log10}};
}

// At the cascade's probe (x_end): the measured reduction of the forced content,
// sqrt(sum_f |A_u,f|^2 / sum_f |A_c,f|^2), and the linear prediction of the same quantity,
// sqrt(sum_f |A_u,f|^2 / sum_f |A_u,f|^2 / R(omega_f)^2) with R = |Zu| / |Zc| at x_end
// interpolated in omega (cfd/probes.hpp: the weighting of the design's probes' predictions too).
void forced_at_probe(io::Json& c, const io::Json& u, std::size_t iu, const cfd::RunResult& res, std::size_t k,
                     const design::CascadeAnalysis& a) {
  const auto omega = u.at("forcing_omega").get<std::vector<double>>();
  const auto au = u.at("sensor_amplitude_last_quarter")[iu].get<std::vector<double>>();
  std::vector<double> ratio(a.omega.size());
  const auto last = a.Zu.cols() - 1;
  for (std::size_t w = 0; w < a.omega.size(); ++w) {
    const auto i = static_cast<Eigen::Index>(w);
    ratio[w] = std::abs(a.Zu(i, last)) / std::abs(a.Zc(i, last));
  }
  std::vector<double> predicted(omega.size());
  double su = 0, sc = 0;
  for (std::size_t f = 0; f < omega.size(); ++f) {
    const double ac = res.sensor_amplitude(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(f));
    predicted[f] = cfd::interpolate_linear(a.omega, ratio, omega[f]);
    su += au[f] * au[f];
    sc += ac * ac;
  }
  c["forcing_omega"] = omega;
  c["reduction_forced"] = std::sqrt(su / sc);
  c["predicted_forced"] = cfd::predicted_forced_rms(au, predicted);
}

int most_downstream(const std::vector<double>& x) {
  int k = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (x[i] > x[static_cast<std::size_t>(k)]) k = static_cast<int>(i);
  return k;
}

// The nonlinear check of a finished design in folder tmp (controller files there).
io::Json run_check(const fs::path& dir, const fs::path& tmp, const PointPlan& p, const design::CascadeAnalysis* cascade) {
  const auto t0 = clock_type::now();
  io::Json c;
  c["uncontrolled"] = p.uncontrolled_key;
  const int k = most_downstream(p.controlled.sensor_x);
  c["sensor_x"] = p.controlled.sensor_x[static_cast<std::size_t>(k)];
  try {
    const auto u = uncontrolled_result(dir, p);
    if (!u) throw std::runtime_error("the uncontrolled run " + p.uncontrolled_key + " is missing");
    if (u->value("status", std::string()) != "ok")
      throw std::runtime_error("the uncontrolled run " + p.uncontrolled_key + " " + u->value("status", std::string()) +
                               ": " + u->value("error", std::string()));
    auto sim = p.controlled;
    const std::string file = sim.control_file;
    sim.control_file = (tmp / file).string();
    for (auto& b : sim.blocks) b.file = (tmp / b.file).string();  // study.cascade: every block's file is the point's
    if (!fs::exists(sim.control_file))
      throw InputError("study.check.controller_order: the design wrote no " + file +
                       " (the order must be one of design.reduction.orders below the full order)");
    const auto res = simulate_silently(sim, (tmp / "check").string(), p.resolved_toml);
    // the same x in the uncontrolled run (the controlled one has every block's sensors too)
    const auto xu = (*u)["sensor_x"].get<std::vector<double>>();
    std::size_t iu = 0;
    while (iu < xu.size() && std::abs(xu[iu] - p.controlled.sensor_x[static_cast<std::size_t>(k)]) > 1e-9) ++iu;
    if (iu == xu.size()) throw std::runtime_error("the uncontrolled run " + p.uncontrolled_key + " has no sensor at the check's x");
    const double ru = (*u)["sensor_rms_last_quarter"][iu].get<double>();
    c["rms_uncontrolled"] = ru;
    c["max_wall_velocity"] = res.max_wall_velocity;
    if (res.diverged) {
      c["status"] = "diverged";
      c["error"] = res.message;
    } else {
      const double rc = res.sensor_rms[static_cast<std::size_t>(k)];
      c["status"] = "ok";
      c["error"] = "";
      c["rms_controlled"] = rc;
      c["reduction"] = ru / rc;
      if (cascade) forced_at_probe(c, *u, iu, res, static_cast<std::size_t>(k), *cascade);
    }
  } catch (const io::Interrupted&) {
    throw;
  } catch (const std::exception& e) {
    c["status"] = "failed";
    c["error"] = e.what();
  }
  c["seconds"] = since(t0);
  return c;
}

// Computes one point into its temporary folder and commits it; returns its record.
io::Json compute_point(const fs::path& dir, const PointPlan& p, const io::Json* warm, int rank) {
  const auto t0 = clock_type::now();
  const fs::path final = dir / "points" / p.name;
  remove_leftovers(final);
  const fs::path tmp = temporary_folder(final);
  io::ensure_directory(tmp.string());
  io::Json rec = base_record(p, rank);
  rec["warm_start"] = {{"used", false}, {"from", ""}};
  rec["check"] = {{"status", p.check ? "skipped" : "off"}, {"error", ""}};
  try {
    if (!p.valid) throw InputError(p.error);
    design::DesignParameters dp = p.design;
    if (warm) {
      dp.warm_start_poles = poles_from((*warm)["row_poles"]);
      rec["warm_start"] = {{"used", true}, {"from", (*warm)["name"]}};
    }
    const auto r = design::run_design(p.channel, dp, p.job.omega, false);
    design::write_design(tmp.string(), r, p.resolved_toml);
    const auto n = design_numbers(r);
    rec["status"] = n.status;
    rec["error"] = n.note;
    rec["design"] = design_json(n);
    rec["row_orders"] = p.design.row_orders;
    rec["row_poles"] = poles_json(r.row_poles());
    design::CascadeAnalysis cascade;
    if (p.cascade) rec["cascade"] = run_cascade(tmp, p, r, cascade);
    if (p.check) rec["check"] = run_check(dir, tmp, p, p.cascade ? &cascade : nullptr);
  } catch (const io::Interrupted&) {
    std::error_code ec;
    fs::remove_all(tmp, ec);
    throw;
  } catch (const std::exception& e) {
    rec["status"] = "failed";
    rec["error"] = e.what();
  }
  rec["seconds"] = since(t0);
  io::add_provenance(rec, p.valid ? p.resolved_toml : "");
  if (!p.valid) rec["configuration"] = "";
  io::write_json((tmp / "point.json").string(), rec);
  commit_folder(tmp, final);
  return rec;
}

std::string describe(const io::Json& rec) {
  std::string s = rec["name"].get<std::string>();
  for (auto& [k, v] : rec["parameters"].items()) s += " " + k + "=" + (v.is_string() ? v.get<std::string>() : v.dump());
  s += ": " + rec["status"].get<std::string>();
  char buf[160];
  if (rec.contains("design")) {
    const auto& d = rec["design"];
    std::snprintf(buf, sizeof buf, ", gamma %.4g, reduction %.3g", d.value("gamma", NAN), d.value("reduction_022", NAN));
    s += buf;
  }
  if (rec.contains("check") && rec["check"].contains("reduction") && rec["check"]["reduction"].is_number()) {
    std::snprintf(buf, sizeof buf, " (nonlinear %.3g)", rec["check"]["reduction"].get<double>());
    s += buf;
  } else if (rec.contains("check") && rec["check"].value("status", "") != "off" && rec["check"].value("status", "") != "skipped") {
    s += " (nonlinear check " + rec["check"].value("status", std::string()) + ")";
  }
  if (rec["status"] != "ok" && !rec.value("error", std::string()).empty()) s += " — " + rec["error"].get<std::string>();
  if (rec.contains("design") && !rec["design"].value("warnings", std::string()).empty())
    s += " — warning: " + rec["design"]["warnings"].get<std::string>();
  if (rec.contains("warm_start") && rec["warm_start"].value("used", false))
    s += ", warm start from " + rec["warm_start"]["from"].get<std::string>();
  std::snprintf(buf, sizeof buf, ", %.1f s", rec.value("seconds", 0.0));
  return s + buf;
}

io::Json pending_record(const PointPlan& p) {
  io::Json r = base_record(p, -1);
  r["rank"] = nullptr;
  return r;
}

// The records as the output folder holds them now (for the table written after every point).
std::vector<io::Json> interim_records(const fs::path& dir, const std::vector<PointPlan>& plans) {
  std::vector<io::Json> out;
  for (const auto& p : plans) {
    std::optional<io::Json> r = p.valid ? finished(dir, p, false) : read_json_file(dir / "points" / p.name / "point.json");
    out.push_back(r ? *r : pending_record(p));
  }
  return out;
}

// Everything a run decides before any work: the points, the warm-start chains, which points are
// finished (their stored records), the unfinished points of each chain and the rank of each.
struct Plan {
  std::vector<PointPlan> points;
  std::vector<std::vector<int>> chains;
  std::vector<std::optional<io::Json>> stored;
  std::vector<int> work, owner;
  const std::optional<io::Json>& stored_of(int id) const { return stored[static_cast<std::size_t>(id)]; }
};

Plan make_plan(const StudySpec& spec, const fs::path& dir, Parallel& par) {
  Plan plan;
  for (int i = 0, n = grid_size(spec); i < n; ++i) plan.points.push_back(plan_point(spec, i));
  plan.chains = warm_start_chains(spec);
  // What is finished? Every rank looks before any rank writes (the barrier), so all agree.
  for (const auto& p : plan.points) plan.stored.push_back(finished(dir, p, spec.retry_failed));
  par.barrier();
  for (const auto& c : plan.chains)
    plan.work.push_back(static_cast<int>(std::count_if(c.begin(), c.end(), [&](int id) { return !plan.stored_of(id); })));
  plan.owner = deal_chains(plan.work, par.size());
  return plan;
}

// This rank's share: the records of its points (computed now or stored), in chain order.
struct RankWork {
  std::vector<io::Json> mine;
  int computed = 0, skipped = 0;
  bool stopped = false;
};

// Runs f. No exception may skip a collective (the other ranks would wait for ever): a stop ends
// the work loops inside f, any other error ends every rank.
template <class F>
void or_abort_every_rank(Parallel& par, F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    if (par.size() > 1) {
      std::fprintf(stderr, "hinflow: study: rank %d: %s\n", par.rank(), e.what());
      par.abort(3);
    }
    throw;
  }
}

// The missing uncontrolled runs, one per flow and sensor layout, dealt round robin.
void run_uncontrolled_share(const fs::path& dir, const Plan& plan, Parallel& par, bool talk, RankWork& w) {
  std::vector<const PointPlan*> todo;
  std::set<std::string> seen;
  for (const auto& p : plan.points)
    if (p.valid && p.check && !plan.stored_of(p.id) && seen.insert(p.uncontrolled_key).second && !uncontrolled_result(dir, p))
      todo.push_back(&p);
  try {
    for (std::size_t i = 0; i < todo.size(); ++i) {
      if (static_cast<int>(i % static_cast<std::size_t>(par.size())) != par.rank()) continue;
      if (io::stop_requested()) {
        w.stopped = true;
        return;
      }
      const auto t0 = clock_type::now();
      run_uncontrolled(dir, *todo[i]);
      if (talk)
        std::fprintf(stderr, "study: uncontrolled run %s (Re %g) done in %.1f s [rank %d]\n", todo[i]->uncontrolled_key.c_str(),
                     todo[i]->uncontrolled.dns.re, since(t0), par.rank());
    }
  } catch (const io::Interrupted&) {
    w.stopped = true;
  }
}

// The points of this rank's chains. A point warm-starts from the nearest earlier finished design
// of its chain with the same row orders; after a stop only the stored records are collected.
void run_chain_share(const StudySpec& spec, const StudyOptions& opt, const Plan& plan, Parallel& par, RankWork& w) {
  const fs::path dir(opt.out_dir);
  long todo = 0;
  for (std::size_t c = 0; c < plan.chains.size(); ++c)
    if (plan.owner[c] == par.rank()) todo += plan.work[c];
  std::optional<io::Progress> bar;
  if (opt.progress && par.rank() == 0 && todo > 0) bar.emplace(todo, par.size() > 1 ? "study (rank 0)" : "study");
  for (std::size_t c = 0; c < plan.chains.size(); ++c) {
    if (plan.owner[c] != par.rank()) continue;
    std::optional<std::size_t> warm;  // index in w.mine of the warm-start source
    for (int id : plan.chains[c]) {
      const auto& p = plan.points[static_cast<std::size_t>(id)];
      if (const auto& stored = plan.stored_of(id)) {
        w.mine.push_back(*stored);
        ++w.skipped;
      } else {
        if (w.stopped || io::stop_requested()) {
          w.stopped = true;
          continue;
        }
        const io::Json* from = warm ? &w.mine[*warm] : nullptr;
        const bool same_rows = from && p.valid && (*from)["row_orders"].get<std::vector<int>>() == p.design.row_orders;
        try {
          w.mine.push_back(compute_point(dir, p, spec.warm_start && same_rows ? from : nullptr, par.rank()));
        } catch (const io::Interrupted&) {
          w.stopped = true;
          continue;
        }
        ++w.computed;
        if (opt.progress) std::fprintf(stderr, "study: %s [rank %d]\n", describe(w.mine.back()).c_str(), par.rank());
        if (bar) bar->tick();
        if (par.rank() == 0) write_table(opt.out_dir, spec, interim_records(dir, plan.points));  // a table at every point
      }
      if (w.mine.back().contains("row_poles") && w.mine.back().contains("row_orders")) warm = w.mine.size() - 1;
    }
  }
  if (bar) bar->finish();
}

// Every rank's records on rank 0, in id order (pending where no rank has one), and the totals;
// empty on the other ranks.
struct Gathered {
  std::vector<io::Json> records;
  int computed = 0, skipped = 0;
};
Gathered gather_records(const Plan& plan, RankWork& w, Parallel& par) {
  io::Json payload = {{"records", io::Json::array()}, {"computed", w.computed}, {"skipped", w.skipped}};
  for (auto& r : w.mine) {
    r.erase("row_poles");  // only the owning rank needs them (they stay in point.json)
    payload["records"].push_back(r);
  }
  const auto all = par.gather(payload.dump());
  Gathered g;
  if (par.rank() != 0) return g;
  for (const auto& p : plan.points) g.records.push_back(pending_record(p));
  for (const auto& s : all) {
    const auto j = io::Json::parse(s);
    g.computed += j["computed"].get<int>();
    g.skipped += j["skipped"].get<int>();
    for (const auto& r : j["records"]) g.records[r["id"].get<std::size_t>()] = r;
  }
  return g;
}

// study.json: counts, times, ranks and the table's rows (with the resolved configuration).
io::Json summary_of(const StudySpec& spec, const Plan& plan, const Gathered& g, const fs::path& dir, Parallel& par,
                    double wall_seconds, int stop) {
  std::map<std::string, int> counts{{"ok", 0}, {"no_guarantee", 0}, {"amplifies", 0}, {"failed", 0}, {"pending", 0}};
  for (const auto& r : g.records) counts[r["status"].get<std::string>()]++;
  io::Json summary;
  summary["study"] = spec.source;
  summary["points"] = plan.points.size();
  summary["counts"] = counts;
  summary["computed"] = g.computed;
  summary["skipped"] = g.skipped;
  summary["ranks"] = par.size();
  summary["threads_per_rank"] = par.threads_per_rank();
  summary["warm_start_chains"] = plan.chains.size();
  summary["wall_seconds"] = wall_seconds;
  summary["stopped_by_signal"] = stop;
  summary["table"] = (dir / "study.h5").string();
  summary["csv"] = (dir / "study.csv").string();
  const auto columns = table_columns(spec);
  io::Json rows = io::Json::array();
  for (const auto& r : g.records) {
    const auto row = table_row(spec, r, columns);
    io::Json o;
    for (std::size_t c = 0; c < columns.size(); ++c) o[columns[c]] = row[c];
    rows.push_back(o);
  }
  summary["rows"] = rows;
  io::add_provenance(summary, spec.resolved_toml);
  return summary;
}

}  // namespace

void check_writable(const std::string& dir) {
  try {
    io::ensure_directory(dir);
    io::ensure_directory((fs::path(dir) / "points").string());
    const std::string probe = (fs::path(dir) / (".write_test." + std::to_string(::getpid()))).string();
    io::write_text_atomic(probe, "hinflow\n");
    std::remove(probe.c_str());
  } catch (const InputError& e) {
    throw InputError("study: the output folder '" + dir + "' cannot be written (" + e.what() + ")");
  }
}

StudyResult run_study(const StudySpec& spec, const StudyOptions& opt, Parallel& par) {
  const auto t_start = clock_type::now();
  const fs::path dir(opt.out_dir);
  const Plan plan = make_plan(spec, dir, par);
  RankWork w;
  or_abort_every_rank(par, [&] { run_uncontrolled_share(dir, plan, par, opt.progress, w); });
  par.barrier();
  or_abort_every_rank(par, [&] { run_chain_share(spec, opt, plan, par, w); });

  const int stop = par.max(io::stop_signal());
  const Gathered g = gather_records(plan, w, par);
  StudyResult out;
  if (par.rank() != 0) {
    if (stop) throw io::Interrupted(stop, "study: rank " + std::to_string(par.rank()) + " stopped after its current point");
    return out;
  }
  write_table(opt.out_dir, spec, g.records);
  io::Json summary = summary_of(spec, plan, g, dir, par, since(t_start), stop);
  io::write_json((dir / "study.json").string(), summary);
  summary.erase("configuration");
  out.records = g.records;
  out.summary = summary;
  out.table_h5 = (dir / "study.h5").string();
  out.table_csv = (dir / "study.csv").string();
  if (stop) {
    const int n = static_cast<int>(plan.points.size()), pending = summary["counts"]["pending"].get<int>();
    throw io::Interrupted(stop, "study: stopped after the current point; table written (" + std::to_string(n - pending) +
                                    " of " + std::to_string(n) +
                                    (pending > 0 ? " points finished; run the same command again to continue)"
                                                 : " points finished)"));
  }
  return out;
}

}  // namespace hinflow::study
