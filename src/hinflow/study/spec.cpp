// The study file, the grid and the plan of each point (see study.hpp).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string_view>
#include <tuple>

#include "hinflow/io/error.hpp"
#include "hinflow/study/schema.hpp"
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

// The cfd keys the study derives from each point's design; the study file must not set them.
const std::vector<std::string>& derived_check_keys() {
  static const std::vector<std::string> k{
      "cfd.re", "cfd.sensors.x", "cfd.actuators.x0", "cfd.actuators.panel_length", "cfd.actuators.spacing",
      "cfd.actuators.single", "cfd.pump.a", "cfd.pump.b", "cfd.pump.c", "cfd.control.type", "cfd.control.file",
      "cfd.control.sensor_order", "cfd.control.actuator_order", "cfd.output.wall_times", "cfd.output.field_times",
      "cfd.output.checkpoint_every"};
  return k;
}

// The keys the study derives for the cascade (study.cascade; with the check, cfd.blocks too).
const std::vector<std::string>& derived_cascade_keys() {
  static const std::vector<std::string> k{"cascade.controllers", "cfd.blocks.shifts", "cfd.blocks.files"};
  return k;
}

bool is_derived(const StudySpec& spec, const std::string& key) {
  const auto& c = derived_check_keys();
  const auto& b = derived_cascade_keys();
  return (spec.check.enabled && std::find(c.begin(), c.end(), key) != c.end()) ||
         (spec.cascade && std::find(b.begin(), b.end(), key) != b.end());
}

std::string check_controller_file(const CheckOptions& o) {
  return o.controller_order > 0 ? "controller_" + std::to_string(o.controller_order) + ".mat" : "controller.mat";
}

// Where the check puts the design's layout: x0 of block 1's pair 1, and probes (not fed back)
// after the design's sensors.
struct CheckLayout {
  double x0 = 0;
  std::vector<double> probes;
};

// The nonlinear check of a design: the design's layout placed at `at.x0` in the nonlinear
// channel, the same Reynolds number, panels and pumps, the design's controller (a file in the
// point folder) routed [upstream sensor, sensors 1..k] -> pairs 1..m as the plant of Fig. 7.
void set_check_keys(io::Config& c, const channel::ModelParameters& ch, const design::DesignParameters& d,
                    const CheckOptions& o, bool controlled, const CheckLayout& at) {
  c.set("cfd.re=" + toml_number(ch.re));
  std::vector<double> sensors{at.x0 + d.first_sensor - d.upstream_sensor};
  for (int i = 0; i < d.sensors; ++i) sensors.push_back(at.x0 + d.first_sensor + i * d.sensor_spacing);
  sensors.insert(sensors.end(), at.probes.begin(), at.probes.end());
  c.set("cfd.sensors.x=" + toml_list(sensors));
  c.set("cfd.output.wall_times=[]");
  c.set("cfd.output.field_times=[]");
  c.set("cfd.output.checkpoint_every=0.0");
  if (!controlled) return;
  std::vector<double> pairs;
  for (int j = 0; j < d.pairs; ++j) pairs.push_back(at.x0 + j * d.pair_spacing);
  c.set("cfd.actuators.x0=" + toml_list(pairs));
  c.set("cfd.actuators.panel_length=" + toml_number(ch.panel_length));
  c.set("cfd.actuators.spacing=" + toml_number(ch.panel_length + ch.panel_gap));  // eq. (20): start to start
  c.set(std::string("cfd.actuators.single=") + (ch.actuator == "single" ? "true" : "false"));
  c.set("cfd.pump.a=" + toml_number(ch.pump.Ap));  // eqs. (18)-(19)
  c.set("cfd.pump.b=" + toml_number(ch.pump.Bp));
  c.set("cfd.pump.c=" + toml_number(ch.pump.Cp));
  c.set("cfd.control.type=\"statespace\"");
  c.set("cfd.control.file=\"" + check_controller_file(o) + "\"");
  c.set("cfd.control.sensor_order=" + toml_int_list(d.sensors + 1));
  c.set("cfd.control.actuator_order=" + toml_int_list(d.pairs));
}

std::vector<std::string> sections_read(const StudySpec& spec) {
  std::vector<std::string> s{"channel", "freqresp", "design"};
  if (spec.check.enabled) s.push_back("cfd");
  if (spec.cascade) s.push_back("cascade");
  return s;
}

// Reads a point's (or the base's) configuration as the design, the cascade and the check do.
struct Read {
  channel::ModelParameters channel;
  channel::FreqRespJob job;
  design::DesignParameters design;
  cfd::SimulationConfig controlled;
  design::CascadeParameters cascade;
  CheckLayout layout;
};
Read read_all(io::Config& c, const StudySpec& spec) {
  Read r;
  r.channel = channel::read_model_parameters(c);
  r.job = channel::read_freqresp_job(c);
  r.design = design::read_design_parameters(c);
  r.layout.x0 = spec.check.pair_x0;
  if (spec.cascade) {
    c.set("cascade.controllers=[\"" + check_controller_file(spec.check) + "\"]");
    r.cascade = design::read_cascade_parameters(c, r.channel, r.design);
    if (spec.check.enabled) {  // the linear x (relative to the design's pair 1) + pair_x0
      r.layout.x0 += r.cascade.shifts.front();
      // at the analysis's last point (cascade_analysis: multiples of the output step up to x_end)
      const double step = r.channel.delta * r.channel.sample_every;
      r.layout.probes = {spec.check.pair_x0 + std::floor((r.cascade.x_end + 1e-9) / step) * step};
      std::vector<double> rel;
      for (std::size_t b = 1; b < r.cascade.shifts.size(); ++b) rel.push_back(r.cascade.shifts[b] - r.cascade.shifts[0]);
      c.set("cfd.blocks.shifts=" + toml_list(rel));
    }
  }
  if (spec.check.enabled) {
    set_check_keys(c, r.channel, r.design, spec.check, true, r.layout);
    r.controlled = cfd::read_simulation_config(c);
  }
  c.check_unknown(sections_read(spec), spec.known_sections);
  if (spec.validate) spec.validate(c);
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

// Runs f; an InputError whose message does not name the study file gets its name in front.
template <class F>
auto in_study_file(const std::string& path, F&& f) {
  try {
    return f();
  } catch (const InputError& e) {
    if (std::string_view(e.what()).rfind(path, 0) == 0) throw;
    throw InputError(path + ": " + e.what());
  }
}

// --set, by what it sets: a grid axis (study.grid.<axis>=[...], key without the prefix), a
// [study] option (study.*) or a key of the base configuration.
struct Sets {
  std::vector<io::Assignment> grid;
  std::vector<std::string> study, base;
};
Sets split_sets(const std::vector<std::string>& sets) {
  Sets out;
  for (const auto& s : sets) {
    io::Assignment a = io::parse_assignment(s);
    if (a.key.rfind("study.grid.", 0) == 0) {
      a.key.erase(0, std::string_view("study.grid.").size());
      out.grid.push_back(std::move(a));
    } else if (a.key == "study" || a.key.rfind("study.", 0) == 0) {
      out.study.push_back(s);
    } else {
      out.base.push_back(s);
    }
  }
  return out;
}

// [study] through its schema (types, ranges, unknown keys) with the study.* --set applied; the
// returned configuration has recorded every option (its resolved [study]). Returns study.base.
std::string read_options(StudySpec& spec, io::Config& opts) {
  return in_study_file(spec.source, [&] {
    config_section().validate(opts);
    io::SectionReader r(opts, config_section());
    const std::string base = r.string("base");
    spec.warm_start = r.flag("warm_start");
    spec.chain_length = r.integer("chain_length");
    spec.check.enabled = r.flag("check.enabled");
    spec.check.pair_x0 = r.number("check.pair_x0");
    spec.check.controller_order = r.integer("check.controller_order");
    spec.cascade = r.flag("cascade.enabled");
    return base;
  });
}

// The base configuration: the base file (study.base, relative to the study file), then the
// study file's own tables, then the --set of base keys. Sets spec.base_path.
io::Config read_base(StudySpec& spec, const io::Config& file, const std::string& base_rel,
                     const std::vector<std::string>& sets) {
  const std::string& path = spec.source;
  io::Config base = io::Config::from_string("", path);
  if (!base_rel.empty()) {
    fs::path bp(base_rel);
    if (bp.is_relative()) bp = fs::path(path).parent_path() / bp;
    spec.base_path = bp.string();
    if (!std::ifstream(bp)) throw InputError(path + ": study.base: cannot read base configuration '" + spec.base_path + "'");
    base = io::Config::from_file(spec.base_path, path + " (base " + spec.base_path + ")");
    if (base.has("study")) throw InputError(spec.base_path + ": a base configuration must not hold a [study] table");
  }
  for (auto&& [k, v] : file.table()) {
    if (k.str() == "study") continue;
    std::vector<std::pair<std::string, const toml::node*>> kv;
    if (const auto* t = v.as_table()) leaves(*t, std::string(k.str()), kv);
    else kv.emplace_back(std::string(k.str()), &v);
    for (const auto& [key, node] : kv) base.set(key + "=" + toml_text(*node));
  }
  for (const auto& s : sets) base.set(s);
  for (const auto* keys : {&derived_check_keys(), &derived_cascade_keys()})
    for (const auto& k : *keys)
      if (is_derived(spec, k) && base.has(k))
        throw InputError(base.source() + ": " + k + " is set by the study from each point's design (study." +
                         (keys == &derived_check_keys() ? "check" : "cascade") + "); remove it");
  return base;
}

// The keys a configuration was read with (every leaf of its resolved configuration).
std::set<std::string> resolved_keys(const io::Config& c) {
  std::set<std::string> keys;
  std::vector<std::pair<std::string, const toml::node*>> kv;
  leaves(c.resolved(), "", kv);
  for (const auto& [k, v] : kv) keys.insert(k);
  return keys;
}

// The axes: [study.grid] in file order, then the study.grid.* --set, each replacing the axis of
// its name in place or, when there is none, added after the others in command-line order.
std::vector<GridAxis> grid_axes(const std::string& path, const io::Config& file, const std::vector<io::Assignment>& sets) {
  struct Placed {
    GridAxis axis;
    std::uint64_t line, column;
  };
  std::vector<Placed> placed;
  if (const auto* g = file.table()["study"]["grid"].as_table()) {  // a table: the schema checked it
    std::vector<std::pair<std::string, const toml::node*>> kv;
    leaves(*g, "", kv);
    for (const auto& [k, v] : kv) placed.push_back({make_axis(path, k, *v), v->source().begin.line, v->source().begin.column});
  }
  for (const auto& s : sets) {
    GridAxis a = make_axis("--set", s.key, s.value.node());
    auto it = std::find_if(placed.begin(), placed.end(), [&](const Placed& p) { return p.axis.name == s.key; });
    if (it != placed.end()) it->axis = a;
    else placed.push_back({a, ~0ull, placed.size()});
  }
  std::stable_sort(placed.begin(), placed.end(),
                   [](const Placed& a, const Placed& b) { return std::tie(a.line, a.column) < std::tie(b.line, b.column); });
  if (placed.empty())
    throw InputError(path + ": the grid is empty: [study.grid] needs at least one key with a list of values, "
                            "e.g. \"channel.re\" = [8000.0, 10000.0]");
  std::vector<GridAxis> axes;
  for (auto& p : placed) axes.push_back(std::move(p.axis));
  return axes;
}

// Checks the keys of one axis: configuration keys that the points are read with (those of the
// base, or those read with the axis's first entry applied: some keys are read only when given,
// e.g. freqresp.omega), not [study] options, not derived by the check, not varied twice.
void check_axis(const StudySpec& spec, const GridAxis& axis, const std::set<std::string>& base_keys,
                std::set<std::string>& seen) {
  const std::string& path = spec.source;
  std::set<std::string> read = base_keys;
  io::Config c = spec.base;
  for (std::size_t j = 0; j < axis.keys.size(); ++j) c.set(axis.keys[j] + "=" + axis.values[0][j]);
  try {
    read_all(c, spec);
    read = resolved_keys(c);
  } catch (const InputError&) {  // the entry itself is invalid: its point will say so
  }
  for (const auto& k : axis.keys) {
    if (k.rfind("study.", 0) == 0) throw InputError(path + ": study.grid: '" + k + "': a grid varies configuration keys, not [study] options");
    if (is_derived(spec, k))
      throw InputError(path + ": study.grid: '" + k + "' is set by the study from each point's design; vary the design instead");
    if (!read.count(k)) {
      const bool cascade_off = k.rfind("cascade.", 0) == 0 && !spec.cascade;
      throw InputError(path + ": study.grid: '" + k + "' is not a configuration key of this study" +
                       (cascade_off ? " (cascade keys need study.cascade.enabled = true)"
                                    : io::did_you_mean(k, std::vector<std::string>(read.begin(), read.end())) +
                                          (k.rfind("cfd.", 0) == 0 && !spec.check.enabled
                                               ? " (cfd keys need study.check.enabled = true)"
                                               : "")));
    }
    if (!seen.insert(k).second) throw InputError(path + ": study.grid: '" + k + "' is varied by two axes");
  }
}

// The resolved [study.grid]: one line per axis, linked entries as inline tables.
std::string grid_toml(const std::vector<GridAxis>& axes) {
  std::string text = "\n[study.grid]\n";
  for (const auto& a : axes) {
    text += "\"" + a.name + "\" = [";
    for (std::size_t i = 0; i < a.values.size(); ++i) {
      text += i ? ", " : " ";
      if (a.keys.size() == 1 && a.keys[0] == a.name) {
        text += a.values[i][0];
        continue;
      }
      text += "{ ";
      for (std::size_t j = 0; j < a.keys.size(); ++j) text += (j ? ", \"" : "\"") + a.keys[j] + "\" = " + a.values[i][j];
      text += " }";
    }
    text += " ]\n";
  }
  return text;
}

}  // namespace

StudySpec read_study_spec(const std::string& path, const std::vector<std::string>& sets,
                          const std::vector<std::string>& known_sections,
                          std::function<void(const io::Config&)> validate) {
  StudySpec spec;
  spec.source = path;
  spec.known_sections = known_sections;
  spec.validate = std::move(validate);
  const io::Config file = io::Config::from_file(path);
  if (!file.has("study"))
    throw InputError(path + ": no [study] table (a study file needs [study.grid]; see examples/study_re_pairs.toml)");
  const Sets split = split_sets(sets);
  io::Config opts = file;
  for (const auto& s : split.study) opts.set(s);
  const std::string base_rel = read_options(spec, opts);
  spec.base = read_base(spec, file, base_rel, split.base);

  // The base itself must be a valid configuration; its resolved keys are the keys a grid may vary.
  io::Config probe = spec.base;
  try {
    read_all(probe, spec);
  } catch (const InputError& e) {
    throw InputError(std::string("base configuration of the study: ") + e.what());
  }
  const std::set<std::string> base_keys = resolved_keys(probe);
  std::set<std::string> seen;
  for (auto& axis : grid_axes(path, file, split.grid)) {
    check_axis(spec, axis, base_keys, seen);
    spec.axes.push_back(std::move(axis));
  }
  spec.resolved_toml = probe.resolved_toml() + "\n" + opts.resolved_toml() + grid_toml(spec.axes);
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
      p.parameters[ax.keys[k]] = to_json(io::parse_value(text).node());
    }
  }
  io::Config c = raw;
  try {
    auto r = read_all(c, spec);
    p.channel = r.channel;
    p.job = r.job;
    p.design = r.design;
    p.check = spec.check.enabled;
    p.controlled = r.controlled;
    p.cascade = spec.cascade;
    p.cascade_params = r.cascade;
    if (!r.layout.probes.empty()) p.probe_x = r.layout.probes.front();
    if (p.check) {
      io::Config u = raw;
      set_check_keys(u, p.channel, p.design, spec.check, false, r.layout);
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
