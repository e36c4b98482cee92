// The study table: one row per grid point, from the points' records (point.json).
#include <charconv>
#include <cmath>
#include <filesystem>
#include <set>

#include "hinflow/io/atomic.hpp"
#include "hinflow/io/h5.hpp"
#include "hinflow/io/version.hpp"
#include "hinflow/study/study.hpp"

namespace fs = std::filesystem;

namespace hinflow::study {
namespace {

// Columns after the grid keys, and where each comes from in a record.
struct Column {
  const char* name;
  const char* pointer;  // JSON pointer into the record
  bool text;
};
const std::vector<Column>& result_columns() {
  static const std::vector<Column> c{
      {"status", "/status", true},
      {"error", "/error", true},
      {"gamma", "/design/gamma", false},
      {"rho", "/design/rho", false},
      {"rs_norm", "/design/rs_norm", false},
      {"closed_loop_stable", "/design/closed_loop_stable", false},
      {"closed_loop_abscissa", "/design/closed_loop_abscissa", false},
      {"theorem1_ratio", "/design/theorem1_ratio", false},
      {"reduction_022", "/design/reduction_022", false},
      {"reduction_band_min", "/design/reduction_band_min", false},
      {"reduction_band_max", "/design/reduction_band_max", false},
      {"reduction_peak", "/design/reduction_peak", false},
      {"growth_peak_omega", "/design/growth_peak_omega", false},
      {"far_reduction_band_min", "/design/far_reduction_band_min", false},
      {"far_reduction_band_rms", "/design/far_reduction_band_rms", false},
      {"peak_control", "/design/peak_control", false},
      {"model_order", "/design/model_order", false},
      {"plant_order", "/design/plant_order", false},
      {"controller_order", "/design/controller_order", false},
      {"reduced_orders", "/design/reduced_orders", true},
      {"reduced_gamma", "/design/reduced_gamma", true},
      {"fits_converged", "/design/fits_converged", false},
      {"warnings", "/design/warnings", true},
      {"warm_started", "/warm_start/used", false},
      {"warm_start_from", "/warm_start/from", true},
      {"check_status", "/check/status", true},
      {"check_error", "/check/error", true},
      {"check_sensor_x", "/check/sensor_x", false},
      {"rms_uncontrolled", "/check/rms_uncontrolled", false},
      {"rms_controlled", "/check/rms_controlled", false},
      {"reduction_nonlinear", "/check/reduction", false},
      {"check_max_wall_velocity", "/check/max_wall_velocity", false},
      {"cascade_blocks", "/cascade/blocks", false},
      {"cascade_spacing", "/cascade/spacing", false},
      {"cascade_x_end", "/cascade/x_end", false},
      {"cascade_reduction_022", "/cascade/reduction_022", false},
      {"cascade_reduction_worst", "/cascade/reduction_worst", false},
      {"cascade_band_rms", "/cascade/band_rms", false},
      {"cascade_coupling_max_log10", "/cascade/coupling_max_log10", false},
      {"check_forcing_omega", "/check/forcing_omega/0", false},
      {"reduction_nonlinear_forced", "/check/reduction_forced", false},
      {"reduction_predicted_forced", "/check/predicted_forced", false},
      {"design_seconds", "/design/seconds", false},
      {"check_seconds", "/check/seconds", false},
      {"seconds", "/seconds", false},
      {"rank", "/rank", false},
  };
  return c;
}

std::vector<std::string> grid_keys(const StudySpec& spec) {
  std::vector<std::string> k;
  for (const auto& a : spec.axes)
    for (const auto& key : a.keys) k.push_back(key);
  return k;
}

double as_number(const io::Json& v) {
  if (v.is_number()) return v.get<double>();
  if (v.is_boolean()) return v.get<bool>() ? 1.0 : 0.0;
  return NAN;
}

std::string as_text(const io::Json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

std::string csv_number(double x) {
  if (!std::isfinite(x)) return std::isnan(x) ? "" : (x > 0 ? "inf" : "-inf");
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, x);  // shortest round-trip form
  return std::string(buf, r.ptr);
}

std::string csv_text(std::string s) {
  for (char& ch : s)
    if (ch == '\n' || ch == '\r') ch = ' ';
  if (s.find_first_of(",\"") == std::string::npos && (s.empty() || (s.front() != ' ' && s.back() != ' '))) return s;
  std::string q = "\"";
  for (char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return q + "\"";
}

}  // namespace

std::vector<std::string> table_columns(const StudySpec& spec) {
  std::vector<std::string> c{"id", "name"};
  for (const auto& k : grid_keys(spec)) c.push_back(k);
  for (const auto& r : result_columns()) c.emplace_back(r.name);
  return c;
}

const std::vector<std::string>& run_dependent_columns() {
  static const std::vector<std::string> c{"design_seconds", "check_seconds", "seconds", "rank"};
  return c;
}

std::vector<io::Json> table_row(const StudySpec& spec, const io::Json& rec, const std::vector<std::string>& columns) {
  const auto keys = grid_keys(spec);
  std::vector<io::Json> row;
  for (const auto& c : columns) {
    if (c == "id" || c == "name") {
      row.push_back(rec.value(c, io::Json()));
      continue;
    }
    if (std::find(keys.begin(), keys.end(), c) != keys.end()) {
      const auto& p = rec.contains("parameters") ? rec["parameters"] : io::Json::object();
      row.push_back(p.contains(c) ? p[c] : io::Json());
      continue;
    }
    io::Json v;
    for (const auto& rc : result_columns())
      if (c == rc.name) {
        const io::Json::json_pointer ptr(rc.pointer);
        if (rec.contains(ptr)) v = rec.at(ptr);
      }
    row.push_back(v);
  }
  return row;
}

void write_table(const std::string& dir, const StudySpec& spec, const std::vector<io::Json>& records) {
  const auto columns = table_columns(spec);
  std::vector<std::vector<io::Json>> rows;
  for (const auto& r : records) rows.push_back(table_row(spec, r, columns));
  // A column is text when it is a text result, id/name, or a grid key with a value that is not a number.
  const auto keys = grid_keys(spec);
  std::set<std::string> text{"name"};
  for (const auto& rc : result_columns())
    if (rc.text) text.insert(rc.name);
  for (std::size_t c = 0; c < columns.size(); ++c)
    for (const auto& row : rows)
      if (!row[c].is_null() && !row[c].is_number() && !text.count(columns[c]) &&
          std::find(keys.begin(), keys.end(), columns[c]) != keys.end())
        text.insert(columns[c]);

  const fs::path d(dir);
  {
    io::H5Writer w((d / "study.h5").string());
    w.group("/table");
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (text.count(columns[c])) {
        std::vector<std::string> v;
        for (const auto& row : rows) v.push_back(as_text(row[c]));
        w.write_strings("/table/" + columns[c], v);
      } else {
        std::vector<double> v;
        for (const auto& row : rows) v.push_back(as_number(row[c]));
        w.write("/table/" + columns[c], v);
      }
    }
    w.attr("/table", "columns", io::Json(columns).dump());
    w.attr("/table", "grid_keys", io::Json(grid_keys(spec)).dump());
    io::Json axes = io::Json::array();
    for (const auto& a : spec.axes) axes.push_back(a.keys);
    w.attr("/table", "axes", axes.dump());
    w.attr("/table", "rows", static_cast<double>(rows.size()));
    w.attr("/table", "description",
           "one row per grid point (id order; the last grid key varies fastest). status: ok (gamma < 1, stable: "
           "robust stability guaranteed), no_guarantee, amplifies (guaranteed, but the shear grows downstream: "
           "design.analysis.amplification), failed (error holds the message), pending (not computed yet). "
           "reduction_022: the design's closed-loop analysis, downstream shear reduction at omega = 0.22; "
           "reduction_nonlinear: rms shear at the most downstream sensor, uncontrolled / controlled, nonlinear solver. "
           "NaN: not available.");
    io::write_provenance(w, spec.resolved_toml);
    w.commit();
  }
  std::string csv = "# hinflow study table (one row per grid point; the same as study.h5 /table)\n";
  csv += "# hinflow_version: " + io::version() + "\n# git_revision: " + io::git_revision() +
         "\n# created_utc: " + io::utc_timestamp() + "\n# command: " + io::command_line() + "\n# configuration:\n";
  std::size_t pos = 0;
  const std::string& cfg = spec.resolved_toml;
  while (pos < cfg.size()) {
    const auto nl = cfg.find('\n', pos);
    csv += "#   " + cfg.substr(pos, nl == std::string::npos ? std::string::npos : nl - pos) + "\n";
    if (nl == std::string::npos) break;
    pos = nl + 1;
  }
  for (std::size_t c = 0; c < columns.size(); ++c) {
    if (c) csv += ",";
    csv += csv_text(columns[c]);
  }
  csv += "\n";
  for (const auto& row : rows) {
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (c) csv += ",";
      csv += text.count(columns[c]) ? csv_text(as_text(row[c])) : csv_number(as_number(row[c]));
    }
    csv += "\n";
  }
  io::write_text_atomic((d / "study.csv").string(), csv);
}

}  // namespace hinflow::study
