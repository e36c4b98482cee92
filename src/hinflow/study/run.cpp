// run_study(): plan, skip what is finished, uncontrolled runs, points, gather, table (study.hpp).
#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>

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
  if (fs::exists(final)) {
    const fs::path old = final.parent_path() / (hidden(final, ".old.") + std::to_string(::getpid()));
    fs::remove_all(old, ec);
    fs::rename(final, old, ec);
    if (ec) throw InputError("cannot replace '" + final.string() + "': " + ec.message());
    fs::rename(tmp, final, ec);
    if (ec) throw InputError("cannot move '" + tmp.string() + "' into place: " + ec.message());
    fs::remove_all(old, ec);
    return;
  }
  fs::rename(tmp, final, ec);
  if (ec) throw InputError("cannot move '" + tmp.string() + "' into place: " + ec.message());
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

int most_downstream(const std::vector<double>& x) {
  int k = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (x[i] > x[static_cast<std::size_t>(k)]) k = static_cast<int>(i);
  return k;
}

// The nonlinear check of a finished design in folder tmp (controller files there).
io::Json run_check(const fs::path& dir, const fs::path& tmp, const PointPlan& p) {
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
    if (!fs::exists(sim.control_file))
      throw InputError("study.check.controller_order: the design wrote no " + file +
                       " (the order must be one of design.reduction.orders below the full order)");
    const auto res = simulate_silently(sim, (tmp / "check").string(), p.resolved_toml);
    const double ru = (*u)["sensor_rms_last_quarter"][static_cast<std::size_t>(k)].get<double>();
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
    rec["row_poles"] = poles_json(r.row_poles);
    if (p.check) rec["check"] = run_check(dir, tmp, p);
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
  const int n = grid_size(spec);
  const bool talk = opt.progress;
  std::vector<PointPlan> plans;
  for (int i = 0; i < n; ++i) plans.push_back(plan_point(spec, i));
  const auto chains = warm_start_chains(spec);

  // What is finished? Every rank looks before any rank writes (the barrier), so all agree.
  std::vector<std::optional<io::Json>> stored(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) stored[static_cast<std::size_t>(i)] = finished(dir, plans[static_cast<std::size_t>(i)], spec.retry_failed);
  par.barrier();
  std::vector<int> work;
  for (const auto& c : chains) {
    int w = 0;
    for (int id : c) w += stored[static_cast<std::size_t>(id)] ? 0 : 1;
    work.push_back(w);
  }
  const auto owner = deal_chains(work, par.size());

  std::vector<io::Json> mine;  // records of this rank's points (computed now or stored)
  int computed = 0, skipped = 0;
  bool stopped = false;
  // No exception may skip a collective below (the other ranks would wait for ever): a stop ends
  // the work loops, any other error ends every rank.
  auto fatal = [&](const std::exception& e) {
    if (par.size() > 1) {
      std::fprintf(stderr, "hinflow: study: rank %d: %s\n", par.rank(), e.what());
      par.abort(3);
    }
  };

  // ---- uncontrolled runs, shared by the points with the same flow and sensors ----------------------
  try {
    std::vector<const PointPlan*> uncontrolled;
    std::set<std::string> seen;
    for (const auto& p : plans)
      if (p.valid && p.check && !stored[static_cast<std::size_t>(p.id)] && seen.insert(p.uncontrolled_key).second &&
          !uncontrolled_result(dir, p))
        uncontrolled.push_back(&p);
    for (std::size_t i = 0; i < uncontrolled.size() && !stopped; ++i) {
      if (static_cast<int>(i % static_cast<std::size_t>(par.size())) != par.rank()) continue;
      if (io::stop_requested()) {
        stopped = true;
        break;
      }
      const auto t0 = clock_type::now();
      run_uncontrolled(dir, *uncontrolled[i]);
      if (talk)
        std::fprintf(stderr, "study: uncontrolled run %s (Re %g) done in %.1f s [rank %d]\n",
                     uncontrolled[i]->uncontrolled_key.c_str(), uncontrolled[i]->uncontrolled.dns.re, since(t0), par.rank());
    }
  } catch (const io::Interrupted&) {
    stopped = true;
  } catch (const std::exception& e) {
    fatal(e);
    throw;
  }
  par.barrier();

  // ---- the points of this rank's chains -----------------------------------------------------------------
  try {
    long todo = 0;
    for (std::size_t c = 0; c < chains.size(); ++c)
      if (owner[c] == par.rank()) todo += work[c];
    std::optional<io::Progress> bar;
    if (talk && par.rank() == 0 && todo > 0) bar.emplace(todo, par.size() > 1 ? "study (rank 0)" : "study");
    for (std::size_t c = 0; c < chains.size(); ++c) {
      if (owner[c] != par.rank()) continue;
      std::optional<std::size_t> warm;  // index in mine of the nearest earlier finished design of this chain
      for (int id : chains[c]) {
        const auto& p = plans[static_cast<std::size_t>(id)];
        if (stored[static_cast<std::size_t>(id)]) {
          mine.push_back(*stored[static_cast<std::size_t>(id)]);
          ++skipped;
        } else {
          if (stopped || io::stop_requested()) {  // after a stop: only the stored records are collected
            stopped = true;
            continue;
          }
          const io::Json* w = warm ? &mine[*warm] : nullptr;
          const bool same_rows = w && p.valid && (*w)["row_orders"].get<std::vector<int>>() == p.design.row_orders;
          try {
            mine.push_back(compute_point(dir, p, spec.warm_start && same_rows ? w : nullptr, par.rank()));
          } catch (const io::Interrupted&) {
            stopped = true;
            continue;
          }
          ++computed;
          if (talk) std::fprintf(stderr, "study: %s [rank %d]\n", describe(mine.back()).c_str(), par.rank());
          if (bar) bar->tick();
          if (par.rank() == 0) write_table(opt.out_dir, spec, interim_records(dir, plans));  // a table at every point
        }
        if (mine.back().contains("row_poles") && mine.back().contains("row_orders")) warm = mine.size() - 1;
      }
    }
    if (bar) bar->finish();
  } catch (const std::exception& e) {
    fatal(e);
    throw;
  }

  // ---- gather on rank 0, the table, the summary ------------------------------------------------------
  const int stop = par.max(io::stop_signal());
  io::Json payload = {{"records", io::Json::array()}, {"computed", computed}, {"skipped", skipped}};
  for (auto& r : mine) {
    r.erase("row_poles");  // only the owning rank needs them (they stay in point.json)
    payload["records"].push_back(r);
  }
  const auto all = par.gather(payload.dump());
  StudyResult out;
  if (par.rank() != 0) {
    if (stop) throw io::Interrupted(stop, "study: rank " + std::to_string(par.rank()) + " stopped after its current point");
    return out;
  }
  std::vector<io::Json> records(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) records[static_cast<std::size_t>(i)] = pending_record(plans[static_cast<std::size_t>(i)]);
  int total_computed = 0, total_skipped = 0;
  for (const auto& s : all) {
    const auto j = io::Json::parse(s);
    total_computed += j["computed"].get<int>();
    total_skipped += j["skipped"].get<int>();
    for (const auto& r : j["records"]) records[r["id"].get<std::size_t>()] = r;
  }
  write_table(opt.out_dir, spec, records);
  std::map<std::string, int> counts{{"ok", 0}, {"no_guarantee", 0}, {"failed", 0}, {"pending", 0}};
  for (const auto& r : records) counts[r["status"].get<std::string>()]++;
  io::Json summary;
  summary["study"] = spec.source;
  summary["points"] = n;
  summary["counts"] = counts;
  summary["computed"] = total_computed;
  summary["skipped"] = total_skipped;
  summary["ranks"] = par.size();
  summary["threads_per_rank"] = par.threads_per_rank();
  summary["warm_start_chains"] = chains.size();
  summary["wall_seconds"] = since(t_start);
  summary["stopped_by_signal"] = stop;
  summary["table"] = (dir / "study.h5").string();
  summary["csv"] = (dir / "study.csv").string();
  const auto columns = table_columns(spec);
  io::Json rows = io::Json::array();
  for (const auto& r : records) {
    const auto row = table_row(spec, r, columns);
    io::Json o;
    for (std::size_t c = 0; c < columns.size(); ++c) o[columns[c]] = row[c];
    rows.push_back(o);
  }
  summary["rows"] = rows;
  io::add_provenance(summary, spec.resolved_toml);
  io::write_json((dir / "study.json").string(), summary);
  summary.erase("configuration");
  out.records = records;
  out.summary = summary;
  out.table_h5 = (dir / "study.h5").string();
  out.table_csv = (dir / "study.csv").string();
  if (stop)
    throw io::Interrupted(stop, "study: stopped after the current point; table written (" +
                                    std::to_string(n - counts["pending"]) + " of " + std::to_string(n) +
                                    (counts["pending"] > 0 ? " points finished; run the same command again to continue)"
                                                           : " points finished)"));
  return out;
}

}  // namespace hinflow::study
