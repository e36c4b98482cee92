// The design's prediction beside the flow's measurement. See downstream.hpp.
#include "hinflow/report/downstream.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

#include "hinflow/cfd/probes.hpp"
#include "hinflow/io/config.hpp"
#include "hinflow/io/error.hpp"

namespace fs = std::filesystem;

namespace hinflow::report {
namespace {

/// The probes block (closed_loop_analysis.probes layout) that predicts a run of `controller` at
/// Reynolds number re; nullopt when the design has none for it.
std::optional<io::Json> prediction_block(const io::Json& design, const std::string& controller, double re,
                                         std::string& source) {
  const double re_design = io::Config::from_string(design.value("configuration", ""), "design.json").get("channel.re", 0.0);
  const bool at_design_re = std::abs(re - re_design) <= 1e-9 * re_design;
  if (controller == "controller.mat") {
    if (at_design_re && design.contains("/closed_loop_analysis/probes"_json_pointer)) {
      source = "design.json closed_loop_analysis.probes";
      return design.at("/closed_loop_analysis/probes"_json_pointer);
    }
    for (const auto& r : design.value("reynolds_robustness", io::Json::object()).value("reynolds", io::Json::array()))
      if (r.contains("probes") && std::abs(r.at("re").get<double>() - re) <= 1e-9 * re) {
        source = "design.json reynolds_robustness (Re = " + number_text(re, 6) + ")";
        return r.at("probes");
      }
    return std::nullopt;
  }
  if (!at_design_re) return std::nullopt;
  for (const auto& r : design.value("reduction", io::Json::array()))
    if (r.value("file", "") == controller && r.contains("probes")) {
      source = "design.json reduction (" + controller + ")";
      return r.at("probes");
    }
  return std::nullopt;
}

io::Json number_or_null(double v) { return std::isfinite(v) ? io::Json(v) : io::Json(nullptr); }

/// The controller file relative to the results folder when it lies inside it (design_downstream/controller.mat).
std::string controller_name(const std::string& file, const fs::path& results) {
  const fs::path f = fs::absolute(file).lexically_normal(), r = fs::absolute(results).lexically_normal();
  const fs::path rel = f.lexically_relative(r);
  return !rel.empty() && *rel.begin() != ".." ? rel.generic_string() : f.filename().string();
}

/// design.json files by path, each read once for all the runs of its controllers.
using DesignCache = std::map<std::string, io::Json>;

io::Json compare(const fs::path& ref_dir, const fs::path& run_dir, DesignCache& designs) {
  const io::Json ref = io::read_json((ref_dir / "summary.json").string());
  const io::Json run = io::read_json((run_dir / "summary.json").string());
  const auto m = cfd::measured_reduction(ref, run, run_dir.filename().string() + " against " + ref_dir.filename().string());
  auto cfg = io::Config::from_string(run.value("configuration", ""), (run_dir / "summary.json").string());
  const double re = cfg.get("cfd.re", 0.0);
  const std::string type = cfg.get("cfd.control.type", "none");
  const std::string file = cfg.get("cfd.control.file", "");
  const auto x0 = cfg.get("cfd.actuators.x0", std::vector<double>{});
  const double xref = x0.empty() ? 0.0 : *std::min_element(x0.begin(), x0.end());
  std::optional<io::Json> block;
  std::string source = "none (no design.json beside the controller)";
  if (type == "statespace" && !file.empty() && fs::exists(fs::path(file).parent_path() / "design.json")) {
    const std::string path = (fs::path(file).parent_path() / "design.json").string();
    auto it = designs.find(path);
    if (it == designs.end()) it = designs.emplace(path, io::read_json(path)).first;
    block = prediction_block(it->second, fs::path(file).filename().string(), re, source);
    if (!block) source = "none (design.json has no analysis of " + fs::path(file).filename().string() + " at this Re)";
  } else if (type != "statespace") {
    source = "none (controller type " + type + ": no linear design)";
  }
  const auto xs_ref = ref.at("sensor_x").get<std::vector<double>>();
  const auto amp_ref = ref.at("sensor_amplitude_last_quarter").get<std::vector<std::vector<double>>>();
  io::Json probes = io::Json::array();
  for (std::size_t i = 0; i < m.x.size(); ++i) {
    const double xr = m.x[i] - xref;
    io::Json p = {{"x", m.x[i]},
                  {"x_minus_x0", xr},
                  {"fed_back", bool(m.fed_back[i])},
                  {"measured_rms", number_or_null(m.rms[i])},
                  {"measured_forced_rms", number_or_null(m.forced_rms[i])}};
    io::Json mo = io::Json::array();
    for (double v : m.per_omega[i]) mo.push_back(number_or_null(v));
    p["measured"] = mo;
    p["name"] = m.fed_back[i] ? "sensor" : "probe";
    if (block) {
      for (const auto& pt : block->at("points")) {
        if (std::abs(pt.at("x").get<double>() - xr) > 1e-2) continue;  // sensors are given to 1e-4 in the examples
        const auto w = pt.at("omega").get<std::vector<double>>(), f = pt.at("reduction").get<std::vector<double>>();
        std::size_t iref = 0;
        while (iref < xs_ref.size() && std::abs(xs_ref[iref] - m.x[i]) > 1e-6) ++iref;
        std::vector<double> r(m.omega.size());
        io::Json po = io::Json::array();
        for (std::size_t k = 0; k < m.omega.size(); ++k) {
          r[k] = cfd::interpolate_linear(w, f, m.omega[k]);
          po.push_back(number_or_null(r[k]));
        }
        p["name"] = pt.at("name");
        p["predicted"] = po;
        p["predicted_rms"] = number_or_null(cfd::predicted_forced_rms(amp_ref[iref], r));
        p["predicted_min_in_growth_band"] = pt.at("reduction_min_in_growth_band");
        p["predicted_band_rms_flat_spectrum"] = pt.at("reduction_band_rms_flat_spectrum");
        break;
      }
    }
    probes.push_back(p);
  }
  return {{"run", run_dir.filename().string()},
          {"reference", ref_dir.filename().string()},
          {"controller", type == "statespace" ? controller_name(file, run_dir.parent_path()) : type},
          {"design", block ? fs::absolute(fs::path(file).parent_path()).lexically_normal().string() : std::string()},
          {"re", re},
          {"prediction", source},
          {"omega", m.omega},
          {"probes", probes}};
}

}  // namespace

std::vector<std::pair<fs::path, fs::path>> run_pairs(const fs::path& dir) {
  std::vector<fs::path> runs;
  for (auto& e : fs::directory_iterator(dir))
    if (e.is_directory() && fs::exists(e.path() / "summary.json")) runs.push_back(e.path());
  std::sort(runs.begin(), runs.end());
  const std::string suffix = "_uncontrolled";
  std::vector<std::pair<fs::path, fs::path>> out;
  for (const auto& u : runs) {
    const std::string un = u.filename().string();
    if (un.rfind("cfd_", 0) != 0 || un.size() <= suffix.size() || un.substr(un.size() - suffix.size()) != suffix) continue;
    const std::string prefix = un.substr(0, un.size() - suffix.size() + 1);
    for (const auto& c : runs) {
      const std::string cn = c.filename().string();
      if (cn != un && cn.rfind(prefix, 0) == 0) out.emplace_back(u, c);
    }
  }
  return out;
}

io::Json prediction_against_measurement(const fs::path& dir) {
  io::Json runs = io::Json::array();
  DesignCache designs;
  for (const auto& [u, c] : run_pairs(dir)) {
    const io::Json ju = io::read_json((u / "summary.json").string()), jc = io::read_json((c / "summary.json").string());
    if (ju.value("status", "") != "ok" || jc.value("status", "") != "ok") continue;
    if (!ju.contains("forcing_omega") || !jc.contains("forcing_omega")) continue;
    if (jc.contains("blocks")) continue;  // cascaded blocks: the single design predicts one block (report.cpp's cascade section)
    runs.push_back(compare(u, c, designs));
  }
  return {{"quantity", "reduction factor = uncontrolled / controlled wall shear, rms and per forcing omega over the last "
                       "quarter of the runs (measured) and |Zu| / |Zc| of the design's closed-loop analysis at the same x "
                       "and omega (predicted)"},
          {"runs", runs}};
}

}  // namespace hinflow::report
