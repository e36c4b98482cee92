#include "hinflow/report/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "hinflow/channel/freqresp.hpp"
#include "hinflow/io/atomic.hpp"
#include "hinflow/io/error.hpp"
#include "hinflow/io/h5.hpp"
#include "hinflow/io/json.hpp"
#include "hinflow/io/version.hpp"

namespace fs = std::filesystem;

namespace hinflow::report {
namespace {

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

io::Json read_json(const fs::path& p) {
  std::ifstream in(p);
  if (!in) throw InputError("cannot read '" + p.string() + "'");
  try {
    return io::Json::parse(in);
  } catch (const std::exception& e) {
    throw InputError("'" + p.string() + "' is not valid JSON: " + e.what());
  }
}

}  // namespace

std::string plots_dir() {
  if (const char* e = std::getenv("HINFLOW_PLOTS_DIR")) return e;
  return HINFLOW_DEFAULT_PLOTS_DIR;
}

void run_plot(const std::string& script, const std::vector<std::string>& args) {
  std::string path = (fs::path(plots_dir()) / script).string();
  if (!fs::exists(path)) throw InputError("plotting script not found: '" + path + "'");
  std::string cmd = "/usr/bin/python3 " + quote(path);
  for (const auto& a : args) {
    cmd += ' ';
    cmd += quote(a);
  }
  int rc = std::system(cmd.c_str());
  if (rc != 0) throw InputError("plotting script " + script + " failed (status " + std::to_string(rc) + ")");
}

ReportResult make_report(const std::string& dir_in) {
  fs::path dir(dir_in);
  if (!fs::is_directory(dir)) throw InputError("results folder not found: '" + dir_in + "'");
  ReportResult res;
  std::ostringstream md;
  md << "# hinflow results\n\n" << io::version_string() << ", report made " << io::utc_timestamp()
     << " from the data in `" << dir.string() << "`.\n\n";
  bool any = false;

  // ---- stability -----------------------------------------------------------------------
  if (fs::exists(dir / "os_temporal_alpha1.json") || fs::exists(dir / "os_w022.json")) {
    any = true;
    md << "## Orr–Sommerfeld (stability stage)\n\n";
    if (fs::exists(dir / "os_temporal_alpha1.json")) {
      auto j = read_json(dir / "os_temporal_alpha1.json");
      md << "- temporal, Re = " << j.value("re", 0.0) << ", alpha = 1: c = " << j["c"][0].get<double>() << " + "
         << j["c"][1].get<double>() << "i (Orszag 1971: 0.23752649 + 0.00373967i)\n";
    }
    if (fs::exists(dir / "os_w022.json")) {
      auto j = read_json(dir / "os_w022.json");
      md << "- spatial, omega = 0.22: alpha = " << j["alpha"][0].get<double>() << " " << j["alpha"][1].get<double>()
         << "i, growth " << j["growth_per_2pi"].get<double>() << " per 2 pi (paper: about 1.08)\n";
    }
    if (fs::exists(dir / "os_neutral.json")) {
      auto j = read_json(dir / "os_neutral.json");
      md << "- neutral frequencies:";
      for (auto& w : j["neutral_frequencies"]) md << " " << w.get<double>();
      md << " (paper: about 0.17 and 0.27)\n";
    }
    md << "\n";
  }

  // ---- channel frequency responses -------------------------------------------------------
  if (fs::exists(dir / "freqresp.h5") && fs::exists(dir / "freqresp_w022.h5") && fs::exists(dir / "os_w022.json")) {
    any = true;
    run_plot("plot_freqresp.py", {(dir / "freqresp.h5").string(), (dir / "freqresp_w022.h5").string(),
                                  (dir / "os_w022.json").string(), dir.string()});
    for (const char* f : {"fig3_magnitude_map.png", "fig4_bode.png", "fig5_along_x.png"})
      res.figures.push_back((dir / f).string());
    io::H5Reader r((dir / "freqresp_w022.h5").string());
    auto x = r.read("x");
    auto g = r.read_complex("G_uz");
    const auto fit = channel::fit_downstream(x, g, 40 * M_PI, 90 * M_PI);
    const double growth = fit.growth_per_2pi, ar = fit.alpha_r;
    io::H5Reader rf((dir / "freqresp.h5").string());
    md << "## Frequency responses of the channel (Figs. 3–5)\n\n"
       << "- " << rf.dims("omega")[0] << " frequencies x " << rf.dims("x")[0] << " points, method "
       << rf.attr_string("/", "method") << "\n"
       << "- omega = 0.22, x - x0 in [40 pi, 90 pi]: growth " << growth << " per 2 pi, alpha_r " << ar
       << ", phase change over x = 170: " << ar * 170 * 180 / M_PI << " degrees (paper: about 9240)\n"
       << "- figures: fig3_magnitude_map.png, fig4_bode.png, fig5_along_x.png\n\n";
    if (fs::exists(dir / "freqresp.json")) {
      auto j = read_json(dir / "freqresp.json");
      md << "- wall time of the 320-frequency run: " << j.value("seconds", 0.0) << " s\n\n";
    }
  }

  // ---- design --------------------------------------------------------------------------
  if (fs::exists(dir / "design" / "design.json")) {
    any = true;
    auto j = read_json(dir / "design" / "design.json");
    md << "## Robust H-infinity design (design/design.json)\n\n";
    try {
      const auto& s = j.at("synthesis");
      md << "- gamma = " << s.at("gamma").get<double>() << " (closed loop "
         << (s.at("closed_loop_stable").get<bool>() ? "stable" : "UNSTABLE") << "; robust stability guaranteed: "
         << (s.at("robust_stability_guaranteed").get<bool>() ? "yes" : "no") << "; paper: 0.945) at the performance level rho = "
         << s.at("rho").get<double>() << " (" << s.at("rho_rule").get<std::string>() << ")\n";
      md << "- robust-stability channel alone: " << s.at("robust_stability_norm").get<double>()
         << " (margin " << s.at("robust_stability_margin").get<double>() << ")\n";
      if (j.contains("control_penalty_search")) {
        const auto& c = j.at("control_penalty_search").at("c");  // one number, or one per pair
        md << "- control penalty c = " << (c.is_number() ? fmt::format("{:.3g}", c.get<double>()) : c.dump()) << " ("
           << j.at("control_penalty_search").at("rule").get<std::string>() << ")\n";
      }
      md << "- plant order " << j.at("plant").at("order").get<int>() << " (paper: 142), controller order "
         << s.at("controller_order").get<int>() << "\n- row fits (orders";
      for (const auto& r : j.at("fit").at("rows")) md << " " << r.at("order").get<int>();
      md << "): relative errors in [0.03, 0.4]:";
      for (const auto& r : j.at("fit").at("rows")) md << " " << r.at("relative_error_in_band").get<double>();
      md << "\n- model set consistent with the data (Theorem 1): "
         << (j.at("validation").at("final_consistent").get<bool>() ? "yes" : "no") << "\n";
      const auto& a = j.at("closed_loop_analysis");
      md << "- downstream shear reduction at omega = 0.22: " << a.at("reduction_factor_at_0.22").get<double>()
         << "x (full controller), peak control effort |v_w| / |tau_upstream| = " << a.at("peak_control_effort").get<double>()
         << "\n";
      if (j.contains("warnings")) {
        md << "- warnings: " << (j.at("warnings").empty() ? "none" : "") << "\n";
        for (const auto& w : j.at("warnings")) md << "  - " << w.get<std::string>() << "\n";
      }
      if (j.contains("seconds_total"))
        md << "- wall time of the design: " << fmt::format("{:.1f}", j.at("seconds_total").get<double>()) << " s\n";
      md << "\n| reduced controller | states | closed-loop gamma | guarantee (gamma < 1) | reduction at 0.22 |\n|---|---|---|---|---|\n";
      for (const auto& r : j.at("reduction")) {
        md << "| " << r.at("method").get<std::string>()
           << (r.contains("gamma_p") ? fmt::format(" (gamma_p {:.4g})", r.at("gamma_p").get<double>()) : std::string())
           << " | " << r.at("order").get<int>() << " | ";
        if (r.contains("error")) {
          md << "failed: " << r.at("error").get<std::string>() << " | | |\n";
          continue;
        }
        const auto& g = r.at("gamma");  // a number, or "inf" for a loop the controller does not stabilise
        md << (g.is_number() ? fmt::format("{:.4g}", g.get<double>()) : "∞ (closed loop unstable)") << " | "
           << (r.at("robust_stability_guaranteed").get<bool>() ? "yes" : "no") << " | "
           << (r.contains("reduction_factor_at_0.22") ? fmt::format("{:.3g}", r.at("reduction_factor_at_0.22").get<double>())
                                                      : std::string("–"))
           << " |\n";
      }
      md << "\n";
      if (j.contains("reynolds_robustness")) {
        const auto& rr = j.at("reynolds_robustness");
        md << "The controller at other Reynolds numbers (" << rr.at("rule").get<std::string>() << "; b(P, K) = "
           << fmt::format("{:.3g}", rr.at("stability_margin_b").get<double>()) << "):\n\n"
           << "| Re | Theorem-1 ratio of its data | nu-gap | stability certified | reduction at 0.22 | min over its growth band |\n"
           << "|---|---|---|---|---|---|\n";
        for (const auto& r : rr.at("reynolds")) {
          auto f = [&](const char* k) { return r.contains(k) ? fmt::format("{:.3g}", r.at(k).get<double>()) : std::string("–"); };
          md << "| " << r.at("re").get<double>() << " | " << f("model_set_worst_ratio") << " | " << f("nu_gap") << " | "
             << (r.at("certified_stable").get<bool>() ? "yes" : "no") << " | " << f("reduction_factor_at_0.22") << " | "
             << f("reduction_factor_min_in_growth_band") << " |\n";
        }
        md << "\n";
      }
    } catch (const std::exception& e) {
      md << "(design.json lacks an expected entry: " << e.what() << ")\n\n";
    }
    for (auto& e : fs::directory_iterator(dir / "design"))
      if (e.path().extension() == ".png") res.figures.push_back(e.path().string());
  }

  // ---- closed loop against open loop: cfd_<case>_uncontrolled vs cfd_<case>_<controller> ----
  {
    std::ostringstream tab;
    std::vector<fs::path> runs;
    for (auto& e : fs::directory_iterator(dir))
      if (e.is_directory() && fs::exists(e.path() / "summary.json")) runs.push_back(e.path());
    std::sort(runs.begin(), runs.end());
    const std::string suffix = "_uncontrolled";
    auto num = [](const io::Json& j, const char* key) {  // "–" for summaries written before the key existed
      return j.contains(key) ? fmt::format("{:.2e}", j.at(key).get<double>()) : std::string("–");
    };
    for (const auto& u : runs) {
      const std::string un = u.filename().string();
      if (un.rfind("cfd_", 0) != 0 || un.size() <= suffix.size() || un.substr(un.size() - suffix.size()) != suffix) continue;
      const std::string prefix = un.substr(0, un.size() - suffix.size() + 1);
      const auto ju = read_json(u / "summary.json");
      if (ju.value("status", "") != "ok") continue;
      const auto ru = ju.at("sensor_rms_last_quarter").get<std::vector<double>>();
      const auto xs = ju.at("sensor_x").get<std::vector<double>>();
      for (const auto& c : runs) {
        const std::string cn = c.filename().string();
        if (cn == un || cn.rfind(prefix, 0) != 0) continue;
        const auto jc = read_json(c / "summary.json");
        if (jc.value("status", "") != "ok") {
          tab << "| `" << cn << "` vs `" << un << "` | " << jc.value("status", "?") << " | | | |\n";
          continue;
        }
        const auto rc = jc.at("sensor_rms_last_quarter").get<std::vector<double>>();
        const auto xc = jc.at("sensor_x").get<std::vector<double>>();
        // sensors common to both runs (same x); the most downstream one is reported separately
        std::vector<std::pair<std::size_t, std::size_t>> common;  // (index in open loop, in closed loop)
        for (std::size_t i = 0; i < xs.size() && i < ru.size(); ++i)
          for (std::size_t q = 0; q < xc.size() && q < rc.size(); ++q)
            if (std::abs(xs[i] - xc[q]) < 1e-6) common.emplace_back(i, q);
        if (common.empty()) continue;
        std::size_t last = 0;
        for (std::size_t i = 1; i < common.size(); ++i)
          if (xs[common[i].first] > xs[common[last].first]) last = i;
        auto factor = [&](const std::pair<std::size_t, std::size_t>& p) {
          return rc[p.second] > 0 ? ru[p.first] / rc[p.second] : 0.0;
        };
        std::ostringstream fac;
        for (std::size_t i = 0; i < common.size(); ++i)
          fac << (i ? ", " : "") << fmt::format("{:.3g} (x = {:.1f})", factor(common[i]), xs[common[i].first]);
        tab << "| `" << cn << "` vs `" << un << "` | " << fmt::format("{:.3g}", factor(common[last]))
            << " (x = " << fmt::format("{:.2f}", xs[common[last].first]) << ") | " << fac.str() << " | "
            << num(jc, "max_abs_wall_velocity_last_quarter") << " | " << num(ju, "max_abs_wall_shear_last_quarter")
            << " → " << num(jc, "max_abs_wall_shear_last_quarter") << " |\n";
      }
    }
    if (!tab.str().empty()) {
      md << "## Closed loop against open loop (nonlinear runs)\n\n"
         << "Reduction factor = rms of the sensor shear over the last quarter of the run, uncontrolled / controlled "
            "(at the sensors both runs have); max |v_w| and max |wall shear| over x < L, same interval.\n\n"
         << "| runs | reduction at the most downstream sensor | all sensors | max abs v_w | max abs shear, open → closed |\n"
         << "|---|---|---|---|---|\n"
         << tab.str() << "\n";
    }
  }

  // ---- cfd (runs in name order) ---------------------------------------------------------
  std::vector<fs::directory_entry> cfd_runs;
  for (auto& e : fs::directory_iterator(dir))
    if (e.is_directory() && e.path().filename().string().rfind("cfd", 0) == 0) cfd_runs.push_back(e);
  std::sort(cfd_runs.begin(), cfd_runs.end());
  for (auto& e : cfd_runs) {
    any = true;
    md << "## Nonlinear simulation `" << e.path().filename().string() << "`\n\n";
    if (fs::exists(e.path() / "summary.json")) {
      auto j = read_json(e.path() / "summary.json");
      j.erase("configuration");  // the resolved TOML stays in the file; here it would bury the numbers
      md << "```json\n" << j.dump(2) << "\n```\n\n(the resolved configuration: `" << e.path().filename().string()
         << "/summary.json` and every HDF5 file of the run)\n\n";
    }
    if (fs::exists(e.path() / "simulation.h5")) {
      // a controlled run cfd_<case>_<controller> is drawn against its cfd_<case>_uncontrolled sibling
      const std::string name = e.path().filename().string();
      const auto cut = name.rfind('_');
      const fs::path open_loop = cut == std::string::npos ? fs::path() : dir / (name.substr(0, cut) + "_uncontrolled");
      if (cut != std::string::npos && name.substr(cut) != "_uncontrolled" && fs::exists(open_loop / "simulation.h5"))
        run_plot("plot_cfd.py", {e.path().string(), "--compare", open_loop.string()});
      else
        run_plot("plot_cfd.py", {e.path().string()});
    }
    for (auto& f : fs::directory_iterator(e.path()))
      if (f.path().extension() == ".png") res.figures.push_back(f.path().string());
  }

  if (!any) throw InputError("'" + dir_in + "' holds no hinflow results (os_*.json, freqresp.h5, design/, cfd*/)");
  md << "## Figures\n\n";
  for (const auto& f : res.figures) md << "- " << fs::path(f).lexically_relative(dir).string() << "\n";
  res.summary = (dir / "summary.md").string();
  io::write_text_atomic(res.summary, md.str());
  return res;
}

}  // namespace hinflow::report
