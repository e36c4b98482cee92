// The study file, the grid and the plan of each point (see study.hpp).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "hinflow/io/error.hpp"
#include "hinflow/study/study.hpp"

namespace fs = std::filesystem;

namespace hinflow::study {
namespace {

// TOML text of a value (inline form: strings quoted, arrays and tables inline).
std::string toml_text(const toml::node& n) {
  std::ostringstream os;
  n.visit([&](auto&& v) { os << v; });
  return os.str();
}

std::string toml_number(double x) { return toml_text(toml::value<double>(x)); }
std::string toml_list(const std::vector<double>& v) {
  toml::array a;
  for (double x : v) a.push_back(x);
  return toml_text(a);
}
std::string toml_int_list(int n) {
  toml::array a;
  for (int i = 0; i < n; ++i) a.push_back(i);
  return toml_text(a);
}

// Leaf keys of a table (arrays, arrays of tables and values are leaves).
void leaves(const toml::table& t, const std::string& prefix, std::vector<std::pair<std::string, const toml::node*>>& out) {
  for (auto&& [k, v] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const auto* sub = v.as_table()) leaves(*sub, key, out);
    else out.emplace_back(key, &v);
  }
}

io::Json to_json(const toml::node& n) {
  if (auto i = n.value_exact<int64_t>()) return *i;
  if (auto d = n.value_exact<double>()) return *d;
  if (auto b = n.value_exact<bool>()) return *b;
  if (auto s = n.value_exact<std::string>()) return *s;
  if (const auto* a = n.as_array()) {
    io::Json j = io::Json::array();
    for (const auto& e : *a) j.push_back(to_json(e));
    return j;
  }
  if (const auto* t = n.as_table()) {
    io::Json j = io::Json::object();
    for (auto&& [k, v] : *t) j[std::string(k.str())] = to_json(v);
    return j;
  }
  return toml_text(n);
}

// A value given as TOML text, parsed back (as io::Config::set does: a bare word is a string).
toml::table parse_value(const std::string& text) {
  try {
    return toml::parse("v = " + text);
  } catch (const toml::parse_error&) {
    return toml::table{{"v", text}};
  }
}

std::string suggestion(const std::string& key, const std::set<std::string>& known) {
  std::string best;
  int bestd = 4;
  for (const auto& k : known)
    if (int d = io::edit_distance(key, k); d < bestd) bestd = d, best = k;
  return best.empty() ? "" : " (did you mean '" + best + "'?)";
}

// The cfd keys the study derives from each point's design; the study file must not set them.
const std::vector<std::string>& derived_check_keys() {
  static const std::vector<std::string> k{
      "cfd.re", "cfd.sensors.x", "cfd.actuators.x0", "cfd.actuators.panel_length", "cfd.actuators.spacing",
      "cfd.actuators.single", "cfd.pump.a", "cfd.pump.b", "cfd.pump.c", "cfd.control.type", "cfd.control.file",
      "cfd.control.sensor_order", "cfd.control.actuator_order", "cfd.output.wall_times", "cfd.output.field_times",
      "cfd.output.checkpoint_every"};
  return k;
}

// The nonlinear check of a design: the design's layout placed at pair_x0 in the nonlinear
// channel, the same Reynolds number, panels and pumps, the design's controller (a file in the
// point folder) routed [upstream sensor, sensors 1..k] -> pairs 1..m as the plant of Fig. 7.
void set_check_keys(io::Config& c, const channel::ModelParameters& ch, const design::DesignParameters& d,
                    const CheckOptions& o, bool controlled) {
  c.set("cfd.re=" + toml_number(ch.re));
  std::vector<double> sensors{o.pair_x0 + d.first_sensor - d.upstream_sensor};
  for (int i = 0; i < d.sensors; ++i) sensors.push_back(o.pair_x0 + d.first_sensor + i * d.sensor_spacing);
  c.set("cfd.sensors.x=" + toml_list(sensors));
  c.set("cfd.output.wall_times=[]");
  c.set("cfd.output.field_times=[]");
  c.set("cfd.output.checkpoint_every=0.0");
  if (!controlled) return;
  std::vector<double> pairs;
  for (int j = 0; j < d.pairs; ++j) pairs.push_back(o.pair_x0 + j * d.pair_spacing);
  c.set("cfd.actuators.x0=" + toml_list(pairs));
  c.set("cfd.actuators.panel_length=" + toml_number(ch.panel_length));
  c.set("cfd.actuators.spacing=" + toml_number(ch.panel_length + ch.panel_gap));  // eq. (20): start to start
  c.set(std::string("cfd.actuators.single=") + (ch.actuator == "single" ? "true" : "false"));
  c.set("cfd.pump.a=" + toml_number(ch.pump.Ap));  // eqs. (18)-(19)
  c.set("cfd.pump.b=" + toml_number(ch.pump.Bp));
  c.set("cfd.pump.c=" + toml_number(ch.pump.Cp));
  c.set("cfd.control.type=\"statespace\"");
  const std::string file = o.controller_order > 0 ? "controller_" + std::to_string(o.controller_order) + ".mat" : "controller.mat";
  c.set("cfd.control.file=\"" + file + "\"");
  c.set("cfd.control.sensor_order=" + toml_int_list(d.sensors + 1));
  c.set("cfd.control.actuator_order=" + toml_int_list(d.pairs));
}

std::vector<std::string> sections_read(const CheckOptions& o) {
  std::vector<std::string> s{"channel", "freqresp", "design"};
  if (o.enabled) s.push_back("cfd");
  return s;
}

// Reads a point's (or the base's) configuration as the design and the check do.
struct Read {
  channel::ModelParameters channel;
  channel::FreqRespJob job;
  design::DesignParameters design;
  cfd::SimulationConfig controlled;
};
Read read_all(io::Config& c, const CheckOptions& o, const std::vector<std::string>& known_sections,
              const std::function<void(const io::Config&)>& validate) {
  Read r;
  r.channel = channel::read_model_parameters(c);
  r.job = channel::read_freqresp_job(c);
  r.design = design::read_design_parameters(c);
  if (o.enabled) {
    set_check_keys(c, r.channel, r.design, o, true);
    r.controlled = cfd::read_simulation_config(c);
  }
  c.check_unknown(sections_read(o), known_sections);
  if (validate) validate(c);
  return r;
}

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char ch : s) h = (h ^ ch) * 1099511628211ull;
  return h;
}

// One axis from the array under study.grid.<name>.
GridAxis make_axis(const std::string& where, const std::string& name, const toml::node& node) {
  const auto* arr = node.as_array();
  if (!arr) throw InputError(where + ": study.grid." + name + ": expected a list of values, e.g. [8000.0, 10000.0]");
  if (arr->empty()) throw InputError(where + ": study.grid." + name + ": empty list of values");
  GridAxis a;
  a.name = name;
  const bool linked = (*arr)[0].is_table();
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const auto& e = (*arr)[i];
    if (e.is_table() != linked)
      throw InputError(where + ": study.grid." + name + ": mixes tables and values (entry " + std::to_string(i + 1) + ")");
    if (!linked) {
      a.values.push_back({toml_text(e)});
      continue;
    }
    std::vector<std::pair<std::string, const toml::node*>> kv;
    leaves(*e.as_table(), "", kv);
    if (kv.empty()) throw InputError(where + ": study.grid." + name + ": entry " + std::to_string(i + 1) + " sets no key");
    std::vector<std::string> keys, vals;
    for (const auto& [k, v] : kv) keys.push_back(k), vals.push_back(toml_text(*v));
    if (i == 0) a.keys = keys;
    else if (keys != a.keys)
      throw InputError(where + ": study.grid." + name + ": every entry of a linked axis must set the same keys (entry " +
                       std::to_string(i + 1) + " differs from entry 1)");
    a.values.push_back(vals);
  }
  if (!linked) a.keys = {name};
  return a;
}

}  // namespace

StudySpec read_study_spec(const std::string& path, const std::vector<std::string>& sets,
                          const std::vector<std::string>& known_sections,
                          std::function<void(const io::Config&)> validate) {
  StudySpec spec;
  spec.source = path;
  spec.known_sections = known_sections;
  spec.validate = std::move(validate);
  // ---- the file ------------------------------------------------------------------------------
  toml::table root;
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError("cannot read study file '" + path + "'");
    std::stringstream ss;
    ss << in.rdbuf();
    try {
      root = toml::parse(ss.str(), path);
    } catch (const toml::parse_error& e) {
      const auto& r = e.source().begin;
      throw InputError(path + ":" + std::to_string(r.line) + ":" + std::to_string(r.column) +
                       ": TOML syntax error: " + std::string(e.description()));
    }
  }
  const auto* study_tbl = root["study"].as_table();
  if (!study_tbl)
    throw InputError(path + ": no [study] table (a study file needs [study.grid]; see examples/study_re_pairs.toml)");

  // ---- --set: [study] options, grid axes, base keys ----------------------------------------------
  std::vector<std::string> study_sets, base_sets;
  std::vector<std::pair<std::string, std::string>> grid_sets;  // key, value text
  for (const auto& s : sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0) throw InputError("--set '" + s + "': expected key=value");
    std::string key = s.substr(0, eq);
    key.erase(0, key.find_first_not_of(" \t"));
    key.erase(key.find_last_not_of(" \t") + 1);
    if (key.rfind("study.grid.", 0) == 0) grid_sets.emplace_back(key.substr(11), s.substr(eq + 1));
    else if (key.rfind("study.", 0) == 0) study_sets.push_back(s);
    else if (key == "study" || key == "study.grid") throw InputError("--set '" + s + "': give a key below [study]");
    else base_sets.push_back(s);
  }

  // ---- [study] options (everything but the grid), with typed reads and unknown-key checks ----------
  toml::table opts_tbl = *study_tbl;
  opts_tbl.erase("grid");
  toml::table wrap;
  wrap.insert("study", opts_tbl);
  std::ostringstream os;
  os << wrap;
  io::Config opts = io::Config::from_string(os.str(), path);
  for (const auto& s : study_sets) opts.set(s);
  const std::string base_rel = opts.get("study.base", std::string(""));
  spec.warm_start = opts.get("study.warm_start", spec.warm_start);
  spec.chain_length = opts.get("study.chain_length", spec.chain_length);
  if (spec.chain_length < 0) io::Config::invalid("study.chain_length", "must be >= 0 (0: the whole last grid axis)");
  spec.check.enabled = opts.get("study.check.enabled", spec.check.enabled);
  spec.check.pair_x0 = opts.get_pi("study.check.pair_x0", spec.check.pair_x0);
  if (!(spec.check.pair_x0 > 0)) io::Config::invalid("study.check.pair_x0", "must be positive (x0 of pair 1 in the nonlinear channel)");
  spec.check.controller_order = opts.get("study.check.controller_order", spec.check.controller_order);
  if (spec.check.controller_order < 0)
    io::Config::invalid("study.check.controller_order", "must be >= 0 (0: the full-order controller)");
  {
    // Unknown [study] keys, with a suggestion among the keys and tables of [study].
    static const std::set<std::string> study_keys{"study.base", "study.warm_start", "study.chain_length",
                                                  "study.check", "study.check.enabled", "study.check.pair_x0",
                                                  "study.check.controller_order", "study.grid"};
    std::vector<std::pair<std::string, const toml::node*>> kv;
    const auto resolved_opts = toml::parse(os.str());
    leaves(resolved_opts, "", kv);
    for (const auto& sset : study_sets) kv.emplace_back(sset.substr(0, sset.find('=')), nullptr);
    for (auto [k, v] : kv) {
      k.erase(k.find_last_not_of(" \t") + 1);
      if (k == "study.check" || k == "study.grid") throw InputError(path + ": " + k + ": expected a table ([" + k + "])");
      if (!study_keys.count(k))
        throw InputError(path + ": unknown key '" + k + "'" + suggestion(k, study_keys));
    }
  }
  opts.check_unknown({"study"}, {"study"});

  // ---- base configuration: base file, then the study file's own tables, then --set ---------------
  std::string base_text, source = path;
  if (!base_rel.empty()) {
    fs::path bp(base_rel);
    if (bp.is_relative()) bp = fs::path(path).parent_path() / bp;
    spec.base_path = bp.string();
    std::ifstream in(bp, std::ios::binary);
    if (!in) throw InputError(path + ": study.base: cannot read base configuration '" + spec.base_path + "'");
    std::stringstream ss;
    ss << in.rdbuf();
    base_text = ss.str();
    source = path + " (base " + spec.base_path + ")";
  }
  spec.base = io::Config::from_string(base_text, source);
  if (spec.base.has("study")) throw InputError(spec.base_path + ": a base configuration must not hold a [study] table");
  for (auto&& [k, v] : root) {
    if (k.str() == "study") continue;
    std::vector<std::pair<std::string, const toml::node*>> kv;
    if (const auto* t = v.as_table()) leaves(*t, std::string(k.str()), kv);
    else kv.emplace_back(std::string(k.str()), &v);
    for (const auto& [key, node] : kv) spec.base.set(key + "=" + toml_text(*node));
  }
  for (const auto& s : base_sets) spec.base.set(s);
  if (spec.check.enabled)
    for (const auto& k : derived_check_keys())
      if (spec.base.has(k))
        throw InputError(source + ": " + k + " is set by the study from each point's design (study.check); remove it");

  // The base itself must be a valid configuration; its resolved keys are the keys a grid may vary.
  io::Config probe = spec.base;
  try {
    read_all(probe, spec.check, known_sections, spec.validate);
  } catch (const InputError& e) {
    throw InputError(std::string("base configuration of the study: ") + e.what());
  }
  auto resolved_keys = [](const io::Config& c) {
    std::set<std::string> keys;
    std::vector<std::pair<std::string, const toml::node*>> kv;
    const auto resolved = toml::parse(c.resolved_toml());
    leaves(resolved, "", kv);
    for (const auto& [k, v] : kv) keys.insert(k);
    return keys;
  };
  const std::set<std::string> known = resolved_keys(probe);

  // ---- the grid, in file order ----------------------------------------------------------------------
  struct Placed {
    GridAxis axis;
    std::uint64_t line, column;
  };
  std::vector<Placed> placed;
  if (const auto* g = root["study"]["grid"].node(); g != nullptr) {
    const auto* gt = g->as_table();
    if (!gt) throw InputError(path + ": study.grid: expected a table of key = [values]");
    std::vector<std::pair<std::string, const toml::node*>> kv;
    leaves(*gt, "", kv);
    for (const auto& [k, v] : kv) placed.push_back({make_axis(path, k, *v), v->source().begin.line, v->source().begin.column});
  }
  for (const auto& [k, text] : grid_sets) {
    const auto parsed = parse_value(text);
    GridAxis a = make_axis("--set", k, *parsed.get("v"));
    const std::string& name = k;  // a structured binding cannot be captured (clang 14)
    auto it = std::find_if(placed.begin(), placed.end(), [&](const Placed& p) { return p.axis.name == name; });
    if (it != placed.end()) it->axis = a;
    else placed.push_back({a, ~0ull, placed.size()});
  }
  std::stable_sort(placed.begin(), placed.end(),
                   [](const Placed& a, const Placed& b) { return std::tie(a.line, a.column) < std::tie(b.line, b.column); });
  if (placed.empty())
    throw InputError(path + ": the grid is empty: [study.grid] needs at least one key with a list of values, "
                            "e.g. \"channel.re\" = [8000.0, 10000.0]");
  std::set<std::string> seen;
  for (auto& p : placed) {
    // The keys read with this axis's first entry applied (some keys are read only when given,
    // e.g. freqresp.omega); the base's keys when that entry is itself invalid.
    std::set<std::string> read = known;
    {
      io::Config c = spec.base;
      for (std::size_t j = 0; j < p.axis.keys.size(); ++j) c.set(p.axis.keys[j] + "=" + p.axis.values[0][j]);
      try {
        read_all(c, spec.check, known_sections, spec.validate);
        read = resolved_keys(c);
      } catch (const InputError&) {
      }
    }
    for (const auto& k : p.axis.keys) {
      if (k.rfind("study.", 0) == 0) throw InputError(path + ": study.grid: '" + k + "': a grid varies configuration keys, not [study] options");
      if (spec.check.enabled && std::find(derived_check_keys().begin(), derived_check_keys().end(), k) != derived_check_keys().end())
        throw InputError(path + ": study.grid: '" + k + "' is set by the study from each point's design; vary the design instead");
      if (!read.count(k))
        throw InputError(path + ": study.grid: '" + k + "' is not a configuration key of this study" + suggestion(k, read) +
                         (k.rfind("cfd.", 0) == 0 && !spec.check.enabled ? " (cfd keys need study.check.enabled = true)" : ""));
      if (!seen.insert(k).second) throw InputError(path + ": study.grid: '" + k + "' is varied by two axes");
    }
    spec.axes.push_back(p.axis);
  }

  // ---- the resolved configuration: base (defaults included) and [study] ------------------------------
  std::string grid_text = "\n[study.grid]\n";
  for (const auto& a : spec.axes) {
    grid_text += "\"" + a.name + "\" = [";
    for (std::size_t i = 0; i < a.values.size(); ++i) {
      grid_text += i ? ", " : " ";
      if (a.keys.size() == 1 && a.keys[0] == a.name) {
        grid_text += a.values[i][0];
        continue;
      }
      grid_text += "{ ";
      for (std::size_t j = 0; j < a.keys.size(); ++j) grid_text += (j ? ", \"" : "\"") + a.keys[j] + "\" = " + a.values[i][j];
      grid_text += " }";
    }
    grid_text += " ]\n";
  }
  spec.resolved_toml = probe.resolved_toml() + "\n" + opts.resolved_toml() + grid_text;
  return spec;
}

int grid_size(const StudySpec& spec) {
  long n = 1;
  for (const auto& a : spec.axes) n *= static_cast<long>(a.values.size());
  if (n > 1000000) throw InputError("study: the grid has " + std::to_string(n) + " points (at most 1e6)");
  return static_cast<int>(n);
}

PointPlan plan_point(const StudySpec& spec, int id) {
  PointPlan p;
  p.id = id;
  const int n = grid_size(spec);
  const int width = std::max(3, static_cast<int>(std::to_string(std::max(n - 1, 0)).size()));
  std::string num = std::to_string(id);
  p.name = "p" + std::string(static_cast<std::size_t>(std::max(0, width - static_cast<int>(num.size()))), '0') + num;
  // indices: the last axis varies fastest
  std::vector<std::size_t> idx(spec.axes.size());
  int rest = id;
  for (std::size_t a = spec.axes.size(); a-- > 0;) {
    const int len = static_cast<int>(spec.axes[a].values.size());
    idx[a] = static_cast<std::size_t>(rest % len);
    rest /= len;
  }
  io::Config raw = spec.base;
  p.parameters = io::Json::object();
  for (std::size_t a = 0; a < spec.axes.size(); ++a) {
    const auto& ax = spec.axes[a];
    for (std::size_t k = 0; k < ax.keys.size(); ++k) {
      const std::string& text = ax.values[idx[a]][k];
      raw.set(ax.keys[k] + "=" + text);
      p.parameters[ax.keys[k]] = to_json(*parse_value(text).get("v"));
    }
  }
  io::Config c = raw;
  try {
    auto r = read_all(c, spec.check, spec.known_sections, spec.validate);
    p.channel = r.channel;
    p.job = r.job;
    p.design = r.design;
    p.check = spec.check.enabled;
    p.controlled = r.controlled;
    if (p.check) {
      io::Config u = raw;
      set_check_keys(u, p.channel, p.design, spec.check, false);
      p.uncontrolled = cfd::read_simulation_config(u);
      p.uncontrolled_toml = u.resolved_toml();
      char buf[24];
      std::snprintf(buf, sizeof buf, "u%016llx", static_cast<unsigned long long>(fnv1a(p.uncontrolled_toml)));
      p.uncontrolled_key = buf;
    }
    p.resolved_toml = c.resolved_toml();
    p.valid = true;
  } catch (const InputError& e) {
    p.valid = false;
    p.error = e.what();
  }
  return p;
}

std::vector<std::vector<int>> warm_start_chains(const StudySpec& spec) {
  const int n = grid_size(spec);
  std::vector<std::vector<int>> chains;
  if (!spec.warm_start || spec.axes.empty()) {
    for (int i = 0; i < n; ++i) chains.push_back({i});
    return chains;
  }
  const int last = static_cast<int>(spec.axes.back().values.size());
  const int len = spec.chain_length > 0 ? std::min(spec.chain_length, last) : last;
  for (int b = 0; b < n; b += last)
    for (int s = 0; s < last; s += len) {
      std::vector<int> c;
      for (int i = s; i < std::min(s + len, last); ++i) c.push_back(b + i);
      chains.push_back(c);
    }
  return chains;
}

std::vector<int> deal_chains(const std::vector<int>& work, int ranks) {
  std::vector<int> order(work.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return work[static_cast<std::size_t>(a)] > work[static_cast<std::size_t>(b)]; });
  std::vector<long> load(static_cast<std::size_t>(std::max(ranks, 1)), 0);
  std::vector<int> owner(work.size(), 0);
  for (int c : order) {
    const auto r = static_cast<std::size_t>(std::min_element(load.begin(), load.end()) - load.begin());
    owner[static_cast<std::size_t>(c)] = static_cast<int>(r);
    load[r] += work[static_cast<std::size_t>(c)];
  }
  return owner;
}

}  // namespace hinflow::study
