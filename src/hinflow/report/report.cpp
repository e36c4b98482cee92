#include "hinflow/report/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

#include <fmt/format.h>

#include "hinflow/channel/freqresp.hpp"
#include "hinflow/io/atomic.hpp"
#include "hinflow/io/config.hpp"
#include "hinflow/io/error.hpp"
#include "hinflow/io/h5.hpp"
#include "hinflow/io/json.hpp"
#include "hinflow/io/version.hpp"
#include "hinflow/report/document.hpp"
#include "hinflow/report/downstream.hpp"
#include "hinflow/report/figures.hpp"

namespace fs = std::filesystem;

namespace hinflow::report {
namespace {

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

io::Json read_json(const fs::path& p) { return io::read_json(p.string()); }

/// The values as an output stream writes them (summary.md's number format).
template <class... T>
std::string str(const T&... v) {
  std::ostringstream o;
  (o << ... << v);
  return o.str();
}

/// A row of the page's table of the paper's (or a reference's) values beside hinflow's.
struct PaperRow {
  std::string quantity, paper, hinflow, source;
};

/// `rel` linked to the file when it exists (inline text of Document).
std::string file_link(const fs::path& dir, const fs::path& file) {
  const std::string rel = file.lexically_relative(dir).generic_string();
  return fs::exists(file) ? "[`" + rel + "`](" + url_path(rel) + ")" : "`" + rel + "`";
}

/// The configuration stored in an output file (resolved TOML text), in words; "" when it cannot be read.
std::string describe_configuration(const std::string& toml, const fs::path& source) {
  try {
    auto c = io::Config::from_string(toml, source.string());
    if (c.has("cfd")) {
      std::string s = fmt::format("Run: Re = {:g}, {} × {} grid, dt = {:g}, t = 0 to {:g}; disturbance: ", c.get("cfd.re", 0.0),
                                  c.get_integer("cfd.grid.nx", 0), c.get_integer("cfd.grid.ny", 0), c.get("cfd.dt", 0.0),
                                  c.get("cfd.t_end", 0.0));
      const auto alpha = c.get("cfd.inflow.alpha_r", std::vector<double>{});
      const auto amp = c.get("cfd.inflow.amplitude", std::vector<double>{});
      std::vector<std::string> parts;
      if (!alpha.empty() && !amp.empty() && *std::max_element(amp.begin(), amp.end()) > 0)
        parts.push_back(fmt::format("{} inlet mode(s), alpha_r {}, amplitude {}", alpha.size(), fmt::join(alpha, ", "),
                                    fmt::join(amp, ", ")));
      if (c.get("cfd.disturbance_pair.enabled", false))
        parts.push_back(fmt::format("the upstream panel pair at omega = {:g}, amplitude {:g}, panels {:.3g} long",
                                    c.get("cfd.disturbance_pair.omega", 0.0), c.get("cfd.disturbance_pair.amplitude", 0.0),
                                    c.get_pi("cfd.disturbance_pair.panel_length", 0.0)));
      s += parts.empty() ? std::string("none") : fmt::format("{}", fmt::join(parts, "; "));
      const std::string type = c.get("cfd.control.type", std::string("none"));
      s += "; control: ";
      if (type == "statespace")
        s += "the state-space controller `" + fs::path(c.get("cfd.control.file", std::string())).filename().string() + "`";
      else if (type == "gain")
        s += fmt::format("static panel gains, gain {:g}", c.get("cfd.control.gain", 0.0));
      else if (type == "proportional")
        s += fmt::format("the proportional law (33), k = {:g} over x in [{:.4g}, {:.4g}], {}", c.get("cfd.control.k", 0.0),
                         c.get_pi("cfd.control.x_start", 0.0), c.get_pi("cfd.control.x_end", 0.0),
                         c.get("cfd.control.zero_mass_flux", false) ? "zero net flux" : "with its net flux");
      else if (type == "fxlms")
        s += "the adaptive FXLMS feedforward controller, secondary path from `" +
             fs::path(c.get("cfd.control.fxlms.plant", std::string())).filename().string() + "`";
      else
        s += "none";
      return s + ".";
    }
    if (c.has("design"))
      return fmt::format("Design: Re = {:g}, {} sensors, {} panel pairs", c.get("channel.re", 0.0),
                         c.get_integer("design.sensors", 0), c.get_integer("design.pairs", 0));
    if (c.has("channel"))
      return fmt::format("Linear model: Re = {:g}, Chebyshev order M = {}, grid spacing delta = {:.4g}", c.get("channel.re", 0.0),
                         c.get_integer("channel.chebyshev_order", 0), c.get_pi("channel.delta", 0.0));
  } catch (const std::exception&) {  // an older file without a readable configuration: no description
  }
  return "";
}

/// Adds the figures (on the page only) in the order of figure_rank, then by name; files that do
/// not exist are left out. shown collects their paths relative to dir.
void add_figures(Document& doc, const fs::path& dir, std::vector<fs::path> files, const std::string& context,
                 std::set<std::string>& shown) {
  std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {
    const int ra = figure_rank(a.filename().string()), rb = figure_rank(b.filename().string());
    return ra != rb ? ra < rb : a < b;
  });
  for (const auto& f : files) {
    const std::string rel = f.lexically_relative(dir).generic_string();
    if (!fs::is_regular_file(f) || !shown.insert(rel).second) continue;
    doc.figure(rel, figure_caption(f.filename().string(), context));
  }
}

std::vector<fs::path> pngs_in(const fs::path& d) {
  std::vector<fs::path> v;
  for (auto& e : fs::directory_iterator(d))
    if (e.path().extension() == ".png") v.push_back(e.path());
  return v;
}

/// A study folder (study.json of `hinflow study`): counts, the table of its rows (the grid keys
/// and the main results), its figures.
void add_study(Document& doc, const fs::path& dir, const fs::path& sdir, std::set<std::string>& shown) {
  const auto j = read_json(sdir / "study.json");
  const std::string name = sdir == dir ? std::string(".") : sdir.lexically_relative(dir).generic_string();
  doc.heading(2) << "Design study `" << name << "`";
  const auto& rows = j.contains("rows") ? j.at("rows") : io::Json::array();
  std::ostringstream counts;
  if (j.contains("counts"))
    for (const auto& [k, v] : j.at("counts").items()) counts << (counts.tellp() > 0 ? ", " : "") << v.dump() << " " << k;
  doc.paragraph() << j.value("points", static_cast<int>(rows.size())) << " grid points (" << counts.str() << "), "
                  << fmt::format("{:.0f}", j.value("wall_seconds", 0.0)) << " s on " << j.value("ranks", 1)
                  << " rank(s); from " << file_link(dir, sdir / "study.json") << ", every column in "
                  << file_link(dir, sdir / "study.csv") << ".";
  if (!rows.empty() && rows[0].is_object()) {
    // the grid keys stand between "name" and "status" in the table's column order
    std::vector<std::string> cols{"name"};
    bool grid = false;
    for (const auto& [k, v] : rows[0].items()) {
      if (k == "status") break;
      if (grid) cols.push_back(k);
      if (k == "name") grid = true;
    }
    const std::size_t grid_end = cols.size();  // name and grid values with 6 digits, results with 4
    auto any = [&](const char* k) {
      return std::any_of(rows.begin(), rows.end(), [&](const io::Json& r) {
        return r.contains(k) && !r.at(k).is_null() && !(r.at(k).is_string() && r.at(k).get<std::string>().empty());
      });
    };
    for (const char* k : {"status", "gamma", "rho", "reduction_022", "reduced_orders", "reduced_gamma", "reduction_nonlinear",
                          "error"})
      if (any(k)) cols.emplace_back(k);
    auto& t = doc.table(cols);
    for (const auto& r : rows) {
      std::vector<std::string> cells;
      for (const auto& c : cols) {
        const io::Json v = r.contains(c) ? r.at(c) : io::Json();
        const bool grid_value = cells.size() < grid_end;
        cells.push_back(v.is_number_float() ? (grid_value ? fmt::format("{:g}", v.get<double>())
                                                          : fmt::format("{:.4g}", v.get<double>()))
                        : v.is_string()     ? v.get<std::string>()
                        : v.is_boolean()    ? std::string(v.get<bool>() ? "yes" : "no")
                        : v.is_null()       ? std::string("–")
                                            : v.dump());
      }
      t.rows.push_back(cells);
    }
  }
  add_figures(doc, dir, {sdir / "study_gamma.png", sdir / "study_reduction.png", sdir / "study_band.png"},
              "Study `" + name + "`, " + std::to_string(rows.size()) + " points.", shown);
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

namespace {

/// "Prediction against measurement": downstream.json, its tables and plot_downstream.py's figures.
void add_prediction_section(Document& body, const fs::path& dir, ReportResult& res, std::set<std::string>& shown) {
  const io::Json pm = prediction_against_measurement(dir);
  if (pm.at("runs").empty()) return;
  io::write_json((dir / "downstream.json").string(), pm);
  body.heading(2) << "Prediction against measurement (nonlinear runs)";
  body.paragraph() << "The same quantity from both codes: the reduction factor uncontrolled / controlled of the wall shear "
                      "at each sensor and probe (cfd.sensors.x; probes are not fed back), measured in the nonlinear runs "
                      "(rms and the amplitude at each forcing omega over the last quarter) and predicted by the design's "
                      "closed-loop analysis at the same x − x0 and omega; the predicted rms weighs the prediction per omega "
                      "with the uncontrolled run's measured amplitudes. From "
                   << file_link(dir, dir / "downstream.json") << ".";
  auto cell = [](const io::Json& v) { return v.is_number() ? fmt::format("{:.3g}", v.get<double>()) : std::string("–"); };
  // overview: the three most downstream points of every run (sensor 4 and the two probes in the main job)
  auto& ov = body.table({"run", "controller, Re",
                         "most downstream points: measured / predicted reduction of the forced content (rms over the forcing omegas)"});
  for (const auto& r : pm.at("runs")) {
    const auto& ps = r.at("probes");
    std::string cells;
    for (std::size_t i = ps.size() > 3 ? ps.size() - 3 : 0; i < ps.size(); ++i)
      cells += fmt::format("{}{} (x = {:.1f}): {} / {}", cells.empty() ? "" : "; ", ps[i].at("name").get<std::string>(),
                           ps[i].at("x").get<double>(), cell(ps[i].at("measured_forced_rms")),
                           ps[i].contains("predicted_rms") ? cell(ps[i].at("predicted_rms")) : "–");
    ov.rows.push_back({"`" + r.at("run").get<std::string>() + "`",
                       r.at("controller").get<std::string>() + fmt::format(", {:g}", r.at("re").get<double>()), cells});
  }
  for (const auto& r : pm.at("runs")) {
    body.heading(3) << "`" << r.at("run").get<std::string>() << "` against `" << r.at("reference").get<std::string>() << "`";
    body.paragraph() << "Controller " << r.at("controller").get<std::string>() << ", Re = " << r.at("re").get<double>()
                     << "; prediction: " << r.at("prediction").get<std::string>() << ".";
    const auto w = r.at("omega").get<std::vector<double>>();
    auto& t = body.table({"point", "x", "x − x0", "fed back", "measured rms (whole signal)", "measured, forced content",
                          "predicted, forced content", "per omega: measured / predicted"});
    for (const auto& p : r.at("probes")) {
      std::string per;
      for (std::size_t k = 0; k < w.size(); ++k)
        per += fmt::format("{}ω = {:.4f}: {} / {}", k ? "; " : "", w[k], cell(p.at("measured")[k]),
                           p.contains("predicted") ? cell(p.at("predicted")[k]) : std::string("–"));
      t.rows.push_back({p.at("name").get<std::string>(), fmt::format("{:.2f}", p.at("x").get<double>()),
                        fmt::format("{:.2f}", p.at("x_minus_x0").get<double>()), p.at("fed_back").get<bool>() ? "yes" : "no",
                        cell(p.at("measured_rms")), cell(p.at("measured_forced_rms")),
                        p.contains("predicted_rms") ? cell(p.at("predicted_rms")) : "–", per});
    }
  }
  run_plot("plot_downstream.py", {dir.string()});
  std::vector<fs::path> figs;
  for (const char* f : {"downstream_reduction.png", "downstream_wall_shear.png"})
    if (fs::exists(dir / f)) figs.push_back(dir / f), res.figures.push_back((dir / f).string());
  add_figures(body, dir, figs, "From " + file_link(dir, dir / "downstream.json") + ".", shown);
}


/// The title of summary.md and of the page: the version, the time and the folder.
Document report_head(const fs::path& dir) {
  Document head;
  head.heading(1) << "hinflow results";
  head.paragraph() << io::version_string() << ", report made " << io::utc_timestamp() << " from the data in `" << dir.string()
                   << "`.";
  return head;
}

/// The folders in dir (not below) for which keep(path) holds, in name order.
template <class Keep>
std::vector<fs::path> subfolders(const fs::path& dir, Keep keep) {
  std::vector<fs::path> v;
  for (auto& e : fs::directory_iterator(dir))
    if (e.is_directory() && keep(e.path())) v.push_back(e.path());
  std::sort(v.begin(), v.end());
  return v;
}

/// The PNG files of folder: figures of the report (res.figures) and on the page with context.
void add_folder_figures(Document& body, const fs::path& dir, const fs::path& folder, const std::string& context,
                        ReportResult& res, std::set<std::string>& shown) {
  const auto figs = pngs_in(folder);
  for (const auto& f : figs) res.figures.push_back(f.string());
  add_figures(body, dir, figs, context, shown);
}

/// "Orr–Sommerfeld (stability stage)": the eigenvalues of os_*.json beside Orszag's and the
/// paper's values. False when dir holds neither os_temporal_alpha1.json nor os_w022.json.
bool add_stability(Document& body, const fs::path& dir, std::vector<PaperRow>& paper) {
  if (!fs::exists(dir / "os_temporal_alpha1.json") && !fs::exists(dir / "os_w022.json")) return false;
  body.heading(2) << "Orr–Sommerfeld (stability stage)";
  auto& l = body.list();
  if (fs::exists(dir / "os_temporal_alpha1.json")) {
    auto j = read_json(dir / "os_temporal_alpha1.json");
    const std::string re = str(j.value("re", 0.0)), c = str(j["c"][0].get<double>(), " + ", j["c"][1].get<double>(), "i");
    const std::string orszag = "0.23752649 + 0.00373967i";
    l.item() << "temporal, Re = " << re << ", alpha = 1: c = " << c << " (Orszag 1971: " << orszag << ")";
    paper.push_back({"temporal eigenvalue c, Re = " + re + ", alpha = 1", orszag + " (Orszag 1971)", c,
                     file_link(dir, dir / "os_temporal_alpha1.json")});
  }
  if (fs::exists(dir / "os_w022.json")) {
    auto j = read_json(dir / "os_w022.json");
    const std::string growth = str(j["growth_per_2pi"].get<double>());
    l.item() << "spatial, omega = 0.22: alpha = " << j["alpha"][0].get<double>() << " " << j["alpha"][1].get<double>()
             << "i, growth " << growth << " per 2 pi (paper: about 1.08)";
    paper.push_back({"spatial TS mode, omega = 0.22: growth per 2 pi", "about 1.08", growth,
                     file_link(dir, dir / "os_w022.json")});
  }
  if (fs::exists(dir / "os_neutral.json")) {
    auto j = read_json(dir / "os_neutral.json");
    std::string w;
    for (auto& v : j["neutral_frequencies"]) w += str(" ", v.get<double>());
    l.item() << "neutral frequencies:" << w << " (paper: about 0.17 and 0.27)";
    paper.push_back({"neutral frequencies", "about 0.17 and 0.27", w.empty() ? w : w.substr(1),
                     file_link(dir, dir / "os_neutral.json")});
  }
  return true;
}

/// "Frequency responses of the channel (Figs. 3–5)": freqresp.h5 and freqresp_w022.h5, drawn by
/// plot_freqresp.py. False when one of them or os_w022.json is missing.
bool add_frequency_responses(Document& body, const fs::path& dir, ReportResult& res, std::vector<PaperRow>& paper,
                             std::set<std::string>& shown) {
  if (!(fs::exists(dir / "freqresp.h5") && fs::exists(dir / "freqresp_w022.h5") && fs::exists(dir / "os_w022.json")))
    return false;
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
  const std::string phase = str(ar * 170 * 180 / M_PI);
  const std::string size = str(rf.dims("omega")[0], " frequencies x ", rf.dims("x")[0], " points, method ",
                               rf.attr_string("/", "method"));
  body.heading(2) << "Frequency responses of the channel (Figs. 3–5)";
  auto& l = body.list();
  l.item() << size;
  l.item() << "omega = 0.22, x - x0 in [40 pi, 90 pi]: growth " << growth << " per 2 pi, alpha_r " << ar
           << ", phase change over x = 170: " << phase << " degrees (paper: about 9240)";
  l.item() << "figures: fig3_magnitude_map.png, fig4_bode.png, fig5_along_x.png";
  paper.push_back({"phase change of G_uz over x = 170 at omega = 0.22 (degrees)", "about 9240", phase,
                   file_link(dir, dir / "freqresp_w022.h5")});
  if (fs::exists(dir / "freqresp.json")) {
    auto j = read_json(dir / "freqresp.json");
    body.list().item() << "wall time of the 320-frequency run: " << j.value("seconds", 0.0) << " s";
  }
  const std::string model = describe_configuration(rf.attr_string("/", "configuration"), dir / "freqresp.h5");
  add_figures(body, dir, {dir / "fig3_magnitude_map.png", dir / "fig4_bode.png", dir / "fig5_along_x.png"},
              (model.empty() ? std::string() : model + "; ") + size + " (" + file_link(dir, dir / "freqresp.h5") + ", " +
                  file_link(dir, dir / "freqresp_w022.h5") + ").",
              shown);
  return true;
}

/// The design's results in l: synthesis, fits, validation, closed-loop analysis, warnings, time.
/// source links design.json; context gains gamma and rho.
void add_design_results(Document::List& l, const io::Json& j, const std::string& source, std::vector<PaperRow>& paper,
                        std::string& context) {
  const auto& s = j.at("synthesis");
  const std::string gamma = str(s.at("gamma").get<double>()), rho = str(s.at("rho").get<double>());
  l.item() << "gamma = " << gamma << " (closed loop " << (s.at("closed_loop_stable").get<bool>() ? "stable" : "UNSTABLE")
           << "; robust stability guaranteed: " << (s.at("robust_stability_guaranteed").get<bool>() ? "yes" : "no")
           << "; paper: 0.945) at the performance level rho = " << rho << " (" << s.at("rho_rule").get<std::string>()
           << ")";
  paper.push_back({"gamma of the robust H-infinity controller", "0.945", gamma, source});
  context += (context.empty() ? "gamma = " : ", gamma = ") + gamma + " at rho = " + rho;
  l.item() << "robust-stability channel alone: " << s.at("robust_stability_norm").get<double>() << " (margin "
           << s.at("robust_stability_margin").get<double>() << ")";
  if (j.contains("control_penalty_search")) {
    const auto& c = j.at("control_penalty_search").at("c");  // one number, or one per pair
    l.item() << "control penalty c = " << (c.is_number() ? fmt::format("{:.3g}", c.get<double>()) : c.dump()) << " ("
             << j.at("control_penalty_search").at("rule").get<std::string>() << ")";
  }
  const std::string plant_order = str(j.at("plant").at("order").get<int>());
  l.item() << "plant order " << plant_order << " (paper: 142), controller order " << s.at("controller_order").get<int>();
  paper.push_back({"order of the generalised plant", "142", plant_order, source});
  auto& fits = l.item() << "row fits (orders";
  for (const auto& r : j.at("fit").at("rows")) fits << " " << r.at("order").get<int>();
  fits << "): relative errors in [0.03, 0.4]:";
  for (const auto& r : j.at("fit").at("rows")) fits << " " << r.at("relative_error_in_band").get<double>();
  l.item() << "model set consistent with the data (Theorem 1): "
           << (j.at("validation").at("final_consistent").get<bool>() ? "yes" : "no");
  const auto& a = j.at("closed_loop_analysis");
  l.item() << "downstream shear reduction at omega = 0.22: " << a.at("reduction_factor_at_0.22").get<double>()
           << "x (full controller), peak control effort |v_w| / |tau_upstream| = " << a.at("peak_control_effort").get<double>();
  if (j.contains("warnings")) {
    l.item() << "warnings: " << (j.at("warnings").empty() ? "none" : "");
    for (const auto& w : j.at("warnings")) l.item(1) << w.get<std::string>();
  }
  if (j.contains("seconds_total"))
    l.item() << "wall time of the design: " << fmt::format("{:.1f}", j.at("seconds_total").get<double>()) << " s";
}

/// The table of the design's reduced controllers (design.json's "reduction").
void add_reduction_table(Document& body, const io::Json& j) {
  auto& t = body.table({"reduced controller", "states", "closed-loop gamma", "guarantee (gamma < 1)", "reduction at 0.22"});
  for (const auto& r : j.at("reduction")) {
    std::vector<std::string> row{
        r.at("method").get<std::string>() +
            (r.contains("gamma_p") ? fmt::format(" (gamma_p {:.4g})", r.at("gamma_p").get<double>()) : std::string()),
        str(r.at("order").get<int>())};
    if (r.contains("error")) {
      row.insert(row.end(), {"failed: " + r.at("error").get<std::string>(), "", ""});
      t.rows.push_back(row);
      continue;
    }
    const auto& g = r.at("gamma");  // a number, or "inf" for a loop the controller does not stabilise
    row.insert(row.end(),
               {g.is_number() ? fmt::format("{:.4g}", g.get<double>()) : "∞ (closed loop unstable)",
                r.at("robust_stability_guaranteed").get<bool>() ? "yes" : "no",
                r.contains("reduction_factor_at_0.22") ? fmt::format("{:.3g}", r.at("reduction_factor_at_0.22").get<double>())
                                                       : std::string("–")});
    t.rows.push_back(row);
  }
}

/// The controller at other Reynolds numbers (design.json's "reynolds_robustness"): a sentence and a table.
void add_reynolds_table(Document& body, const io::Json& rr) {
  body.paragraph() << "The controller at other Reynolds numbers (" << rr.at("rule").get<std::string>() << "; b(P, K) = "
                   << fmt::format("{:.3g}", rr.at("stability_margin_b").get<double>()) << "):";
  auto& tr = body.table({"Re", "Theorem-1 ratio of its data", "nu-gap", "stability certified", "reduction at 0.22",
                         "min over its growth band"});
  for (const auto& r : rr.at("reynolds")) {
    auto f = [&](const char* k) { return r.contains(k) ? fmt::format("{:.3g}", r.at(k).get<double>()) : std::string("–"); };
    tr.rows.push_back({str(r.at("re").get<double>()), f("model_set_worst_ratio"), f("nu_gap"),
                       r.at("certified_stable").get<bool>() ? "yes" : "no", f("reduction_factor_at_0.22"),
                       f("reduction_factor_min_in_growth_band")});
  }
}

/// "Robust H-infinity design (design/design.json)": its results, tables and figures. False when
/// there is no design/design.json.
bool add_design(Document& body, const fs::path& dir, ReportResult& res, std::vector<PaperRow>& paper,
                std::set<std::string>& shown) {
  const fs::path file = dir / "design" / "design.json";
  if (!fs::exists(file)) return false;
  auto j = read_json(file);
  std::string context = describe_configuration(j.value("configuration", ""), file);
  body.heading(2) << "Robust H-infinity design (design/design.json)";
  try {
    add_design_results(body.list(), j, file_link(dir, file), paper, context);
    add_reduction_table(body, j);
    if (j.contains("reynolds_robustness")) add_reynolds_table(body, j.at("reynolds_robustness"));
  } catch (const std::exception& e) {
    body.paragraph() << "(design.json lacks an expected entry: " << e.what() << ")";
  }
  add_folder_figures(body, dir, dir / "design",
                     (context.empty() ? std::string() : context + "; ") + "from " + file_link(dir, file) + ".", res, shown);
  return true;
}

/// A number of a run's summary.json as "1.23e-04"; "–" for summaries written before the key existed.
std::string summary_number(const io::Json& j, const char* key) {
  return j.contains(key) ? fmt::format("{:.2e}", j.at(key).get<double>()) : std::string("–");
}

/// The sensors common to both runs (same x): pairs (index in the open loop, in the closed loop).
std::vector<std::pair<std::size_t, std::size_t>> common_sensors(const std::vector<double>& xs, const std::vector<double>& ru,
                                                                const std::vector<double>& xc, const std::vector<double>& rc) {
  std::vector<std::pair<std::size_t, std::size_t>> common;
  for (std::size_t i = 0; i < xs.size() && i < ru.size(); ++i)
    for (std::size_t q = 0; q < xc.size() && q < rc.size(); ++q)
      if (std::abs(xs[i] - xc[q]) < 1e-6) common.emplace_back(i, q);
  return common;
}

/// The row of the closed-loop table for the run c against its open loop u; none when the open
/// loop did not end "ok" or the runs have no sensor in common.
std::optional<std::vector<std::string>> closed_loop_row(const fs::path& u, const fs::path& c) {
  const auto ju = read_json(u / "summary.json");
  if (ju.value("status", "") != "ok") return std::nullopt;
  const auto ru = ju.at("sensor_rms_last_quarter").get<std::vector<double>>();
  const auto xs = ju.at("sensor_x").get<std::vector<double>>();
  const std::string runs_cell = "`" + c.filename().string() + "` vs `" + u.filename().string() + "`";
  const auto jc = read_json(c / "summary.json");
  if (jc.value("status", "") != "ok") return std::vector<std::string>{runs_cell, jc.value("status", "?"), "", "", ""};
  const auto rc = jc.at("sensor_rms_last_quarter").get<std::vector<double>>();
  const auto xc = jc.at("sensor_x").get<std::vector<double>>();
  // the most downstream common sensor is reported separately
  const auto common = common_sensors(xs, ru, xc, rc);
  if (common.empty()) return std::nullopt;
  std::size_t last = 0;
  for (std::size_t i = 1; i < common.size(); ++i)
    if (xs[common[i].first] > xs[common[last].first]) last = i;
  auto factor = [&](const std::pair<std::size_t, std::size_t>& p) { return rc[p.second] > 0 ? ru[p.first] / rc[p.second] : 0.0; };
  std::ostringstream fac;
  for (std::size_t i = 0; i < common.size(); ++i)
    fac << (i ? ", " : "") << fmt::format("{:.3g} (x = {:.1f})", factor(common[i]), xs[common[i].first]);
  return std::vector<std::string>{
      runs_cell,
      fmt::format("{:.3g}", factor(common[last])) + " (x = " + fmt::format("{:.2f}", xs[common[last].first]) + ")", fac.str(),
      summary_number(jc, "max_abs_wall_velocity_last_quarter"),
      summary_number(ju, "max_abs_wall_shear_last_quarter") + " → " + summary_number(jc, "max_abs_wall_shear_last_quarter")};
}

/// "Closed loop against open loop (nonlinear runs)": cfd_<case>_uncontrolled against each
/// cfd_<case>_<controller>; nothing when no pair has a row.
void add_closed_loop_table(Document& body, const fs::path& dir) {
  std::vector<std::vector<std::string>> rows;
  for (const auto& [u, c] : run_pairs(dir))
    if (auto row = closed_loop_row(u, c)) rows.push_back(std::move(*row));
  if (rows.empty()) return;
  body.heading(2) << "Closed loop against open loop (nonlinear runs)";
  body.paragraph() << "Reduction factor = rms of the sensor shear over the last quarter of the run, uncontrolled / controlled "
                      "(at the sensors both runs have, probes past the last fed-back sensor included); max |v_w| and "
                      "max |wall shear| over x < L, same interval.";
  body.table({"runs", "reduction at the most downstream sensor", "all sensors", "max abs v_w", "max abs shear, open → closed"})
      .rows = rows;
}

/// "Cascaded control blocks": the linear analysis of the coupled loops (cascade/cascade.json of
/// hinflow cascade) and, for every case with runs cfd_CASE_{uncontrolled, block1, blocks3}, the
/// measured reduction at the probes behind the blocks beside the linear prediction at the same x and
/// omega (plot_cascade_cfd.py writes the figure and cfd_CASE_cascade.json). Nothing without either.
void add_cascade_section(Document& body, const fs::path& dir, ReportResult& res, std::set<std::string>& shown) {
  const fs::path linear = dir / "cascade";
  const bool has_linear = fs::exists(linear / "cascade.json");
  const auto cases = subfolders(dir, [](const fs::path& p) {
    const std::string n = p.filename().string();
    return n.rfind("cfd_", 0) == 0 && n.size() > 12 && n.compare(n.size() - 8, 8, "_blocks3") == 0;
  });
  if (!has_linear && cases.empty()) return;
  body.heading(2) << "Cascaded control blocks";
  auto cell = [](const io::Json& v) { return v.is_number() ? fmt::format("{:.3g}", v.get<double>()) : std::string("–"); };
  if (has_linear) {
    const io::Json j = read_json(linear / "cascade.json");
    body.paragraph() << "The linear analysis of the coupled loops (every block's sensors and pumps in one loop, the blocks' "
                        "controllers block-diagonal), from "
                     << file_link(dir, linear / "cascade.json") << ": the reduction |Zu| / |Zc| at x − x0 = "
                     << fmt::format("{:.1f}", j.at("x_end_over_pi").get<double>())
                     << " pi with blocks 1..n, and the coupling (the cascade's reduction against the product of the blocks "
                        "alone).";
    auto& t = body.table({"blocks", "at 0.22", "worst over the growth band", "band rms (flat spectrum)"});
    for (const auto& r : j.at("prefixes_at_x_end"))
      t.rows.push_back({std::to_string(r.at("blocks").get<int>()), cell(r.at("at_0.22")), cell(r.at("worst_in_band")),
                        cell(r.at("band_rms"))});
    const auto& c = j.at("coupling");
    body.paragraph() << "Coupling at 0.22: " << cell(c.at("at_0.22")) << " (product of the blocks alone "
                     << cell(c.at("product_of_alone_at_0.22")) << "); the largest |log10| over the growth band "
                     << cell(c.at("max_abs_log10_in_band")) << ".";
    std::vector<fs::path> figs;
    for (const auto& f : pngs_in(linear)) figs.push_back(f), res.figures.push_back(f.string());
    add_figures(body, dir, figs, "From " + file_link(dir, linear / "cascade.h5") + ".", shown);
  }
  for (const auto& run3 : cases) {
    const std::string name = run3.filename().string();
    const std::string cs = name.substr(4, name.size() - 4 - 8);
    if (!fs::exists(dir / ("cfd_" + cs + "_uncontrolled") / "summary.json") || !fs::exists(dir / ("cfd_" + cs + "_block1") / "summary.json"))
      continue;
    std::vector<std::string> args{dir.string(), cs};
    if (has_linear) args.push_back(linear.string());
    run_plot("plot_cascade_cfd.py", args);
    const fs::path js = dir / ("cfd_" + cs + "_cascade.json"), png = dir / ("cfd_" + cs + "_cascade.png");
    if (!fs::exists(js)) continue;
    const io::Json j = read_json(js);
    body.heading(3) << "Nonlinear runs `cfd_" << cs << "_*`";
    const auto omegas = j.contains("omegas") ? j.at("omegas").get<std::vector<double>>()
                                             : std::vector<double>{j.at("omega").get<double>()};
    if (omegas.size() == 1)
      body.paragraph() << "Reduction at the probes that are not fed back, at the inlet mode's omega = "
                       << fmt::format("{:.4f}", omegas[0])
                       << " over the last quarter (measured), and |Zu| / |Zc| of the linear analysis of the same blocks at "
                          "the same x − x0 and omega (predicted), from "
                       << file_link(dir, js) << ".";
    else
      body.paragraph() << "Reduction at the probes that are not fed back of the forced content (the rms over the "
                       << omegas.size() << " inlet modes' omega, " << fmt::format("{:.3f}", omegas.front()) << " .. "
                       << fmt::format("{:.3f}", omegas.back())
                       << ", of the amplitudes over the last quarter: measured), and the linear analysis of the same "
                          "blocks at the same x − x0 and omegas, weighted by the uncontrolled amplitudes (predicted), from "
                       << file_link(dir, js) << ".";
    auto& t = body.table({"probe x", "x − x0", "one block: measured / predicted", "three blocks: measured / predicted"});
    for (const auto& p : j.at("probes"))
      t.rows.push_back({fmt::format("{:.2f}", p.at("x").get<double>()), fmt::format("{:.2f}", p.at("x_minus_x0").get<double>()),
                        cell(p.at("measured_block1")) + " / " + (p.contains("predicted_block1") ? cell(p.at("predicted_block1")) : "–"),
                        cell(p.at("measured_blocks3")) + " / " +
                            (p.contains("predicted_blocks3") ? cell(p.at("predicted_blocks3")) : "–")});
    if (fs::exists(png)) {
      res.figures.push_back(png.string());
      add_figures(body, dir, {png}, "From the runs' simulation.h5 and summary.json" + std::string(has_linear ? " and cascade.h5." : "."),
                  shown);
    }
  }
}

/// Draws a run's figures (plot_cfd.py): a controlled run cfd_<case>_<controller> against its
/// cfd_<case>_uncontrolled sibling. Returns the sentence that says so, "" for a run drawn alone.
std::string plot_simulation(const fs::path& dir, const fs::path& run) {
  const std::string name = run.filename().string();
  const auto cut = name.rfind('_');
  const fs::path open_loop = cut == std::string::npos ? fs::path() : dir / (name.substr(0, cut) + "_uncontrolled");
  if (cut != std::string::npos && name.substr(cut) != "_uncontrolled" && fs::exists(open_loop / "simulation.h5")) {
    run_plot("plot_cfd.py", {run.string(), "--compare", open_loop.string()});
    return "Drawn against `" + open_loop.filename().string() + "` (dashed).";
  }
  run_plot("plot_cfd.py", {run.string()});
  return "";
}

/// "Nonlinear simulation `cfd_...`": the run's summary.json (without its configuration) and figures.
void add_simulation(Document& body, const fs::path& dir, const fs::path& run, ReportResult& res, std::set<std::string>& shown) {
  const std::string name = run.filename().string();
  body.heading(2) << "Nonlinear simulation `" << name << "`";
  std::string context;
  if (fs::exists(run / "summary.json")) {
    auto j = read_json(run / "summary.json");
    context = describe_configuration(j.value("configuration", ""), run / "summary.json");
    j.erase("configuration");  // the resolved TOML stays in the file; here it would bury the numbers
    body.code("json", "the run's " + file_link(dir, run / "summary.json") + " (without its configuration)") << j.dump(2);
    body.paragraph() << "(the resolved configuration: `" << name << "/summary.json` and every HDF5 file of the run)";
  }
  if (fs::exists(run / "simulation.h5")) {
    const std::string drawn = plot_simulation(dir, run);
    if (!drawn.empty()) context += (context.empty() ? "" : " ") + drawn;
  }
  add_folder_figures(body, dir, run, context, res, shown);
}

/// A section for each nonlinear run (the folders cfd*, in name order). False when there is none.
bool add_simulations(Document& body, const fs::path& dir, ReportResult& res, std::set<std::string>& shown) {
  const auto runs = subfolders(dir, [](const fs::path& p) { return p.filename().string().rfind("cfd", 0) == 0; });
  for (const auto& run : runs) add_simulation(body, dir, run, res, shown);
  return !runs.empty();
}

/// The design studies (page only): study.json in dir or in a folder in it. False when there is none.
bool add_studies(Document& studies, const fs::path& dir, std::set<std::string>& shown) {
  auto found = subfolders(dir, [](const fs::path& p) { return fs::exists(p / "study.json"); });
  if (fs::exists(dir / "study.json")) found.insert(found.begin(), dir);  // dir sorts before the folders in it
  for (const auto& s : found) add_study(studies, dir, s, shown);
  return !found.empty();
}

/// Writes summary.md: the head, the sections and the list of the figures written; returns its path.
std::string write_summary(const fs::path& dir, const Document& head, const Document& body,
                          const std::vector<std::string>& figures) {
  Document list;
  list.heading(2) << "Figures";
  auto& fl = list.list();
  for (const auto& f : figures) fl.item() << fs::path(f).lexically_relative(dir).string();
  Document summary;
  summary.append(head);
  summary.append(body);
  summary.append(list);
  const std::string path = (dir / "summary.md").string();
  io::write_text_atomic(path, summary.markdown());
  return path;
}

/// "The paper against hinflow" (page only); nothing when no value was found.
void add_paper_table(Document& page, const std::vector<PaperRow>& paper) {
  if (paper.empty()) return;
  page.heading(2) << "The paper against hinflow";
  page.paragraph() << "Values stated by Baramov, Tutty & Rogers (IEEE TCST 12(1), 2004) and, for the Orr–Sommerfeld "
                      "eigenvalue, by Orszag (1971), beside hinflow's, read from the file in the last column.";
  auto& t = page.table({"quantity", "paper (reference)", "hinflow", "from"});
  for (const auto& p : paper) t.rows.push_back({p.quantity, p.paper, p.hinflow, p.source});
}

/// "Other figures in this folder" (page only): every PNG below dir not shown yet, hidden files
/// and folders left out.
void add_other_figures(Document& page, const fs::path& dir, std::set<std::string>& shown) {
  std::vector<fs::path> others;
  for (auto it = fs::recursive_directory_iterator(dir, fs::directory_options::skip_permission_denied);
       it != fs::recursive_directory_iterator(); ++it) {
    if (it->path().filename().string().rfind('.', 0) == 0) {  // hidden: temporary files and folders
      if (it->is_directory()) it.disable_recursion_pending();
      continue;
    }
    if (it->is_regular_file() && it->path().extension() == ".png" &&
        !shown.count(it->path().lexically_relative(dir).generic_string()))
      others.push_back(it->path());
  }
  if (others.empty()) return;
  page.heading(2) << "Other figures in this folder";
  std::sort(others.begin(), others.end());
  for (const auto& f : others) {
    const fs::path parent = f.parent_path().lexically_relative(dir);
    add_figures(page, dir, {f}, parent == "." ? std::string() : "In the folder `" + parent.generic_string() + "`.", shown);
  }
}

/// The page's title: the folder's name ("results" also for "results/").
std::string page_title(const fs::path& dir) {
  fs::path named = fs::absolute(dir).lexically_normal();
  if (named.filename().empty()) named = named.parent_path();  // "results/"
  return "hinflow results: " + named.filename().string();
}

}  // namespace

ReportResult make_report(const std::string& dir_in) {
  fs::path dir(dir_in);
  if (!fs::is_directory(dir)) throw InputError("results folder not found: '" + dir_in + "'");
  ReportResult res;
  // head and body: summary.md and the page; the figures (page only) stand in the body's sections
  const Document head = report_head(dir);
  Document body, studies;
  std::vector<PaperRow> paper;
  std::set<std::string> shown;  // figures on the page, relative to dir
  bool any = add_stability(body, dir, paper);
  any |= add_frequency_responses(body, dir, res, paper, shown);
  any |= add_design(body, dir, res, paper, shown);
  add_closed_loop_table(body, dir);
  add_prediction_section(body, dir, res, shown);
  add_cascade_section(body, dir, res, shown);
  any |= add_simulations(body, dir, res, shown);
  any |= add_studies(studies, dir, shown);
  if (!any) throw InputError("'" + dir_in + "' holds no hinflow results (os_*.json, freqresp.h5, design/, cfd*/)");
  res.summary = write_summary(dir, head, body, res.figures);

  // the page: summary.md's sections with their figures, the paper's values, the studies, and every
  // other figure found below dir
  Document page;
  page.append(head);
  page.paragraph() << "This page shows what `hinflow report` found in this folder: every figure (the PNG files beside it, "
                      "each with what it shows), the paper's values beside hinflow's and the tables of "
                   << file_link(dir, res.summary) << ", all read from the stored files named in each section.";
  add_paper_table(page, paper);
  page.append(body);
  page.append(studies);
  add_other_figures(page, dir, shown);
  res.page = (dir / "index.html").string();
  io::write_text_atomic(res.page, page.html(page_title(dir)));
  return res;
}

}  // namespace hinflow::report
