#include "hinflow/io/config.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

namespace hinflow::io {
namespace {

struct Segment {
  std::string name;
  int index = -1;  // >= 0 for "name[i]"
};

std::vector<Segment> split_path(std::string_view key) {
  auto malformed = [&]() { return InputError("malformed key '" + std::string(key) + "'"); };
  std::vector<Segment> out;
  std::size_t start = 0;
  while (start <= key.size()) {
    std::size_t dot = key.find('.', start);
    std::string_view part = key.substr(start, dot == std::string_view::npos ? key.size() - start : dot - start);
    Segment s;
    auto br = part.find('[');
    if (br != std::string_view::npos) {
      if (part.back() != ']' || br + 2 >= part.size()) throw malformed();
      s.name = std::string(part.substr(0, br));
      const std::string_view digits = part.substr(br + 1, part.size() - br - 2);
      if (digits.size() > 4 || !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
        throw malformed();
      s.index = std::stoi(std::string(digits));
    } else {
      s.name = std::string(part);
    }
    if (s.name.empty() || s.name.find(']') != std::string::npos) throw malformed();
    out.push_back(std::move(s));
    if (dot == std::string_view::npos) break;
    start = dot + 1;
  }
  return out;
}

// Inserts value at a dotted path (with optional [i] segments), creating tables as needed.
void insert_at(toml::table& root, std::string_view key, toml::node&& value) {
  auto segs = split_path(key);
  toml::table* t = &root;
  for (std::size_t i = 0; i + 1 < segs.size(); ++i) {
    const auto& s = segs[i];
    if (s.index < 0) {
      auto* child = t->get(s.name);
      if (!child || !child->is_table()) {
        t->insert_or_assign(s.name, toml::table{});
        child = t->get(s.name);
      }
      t = child->as_table();
    } else {
      auto* child = t->get(s.name);
      if (!child || !child->is_array()) {
        t->insert_or_assign(s.name, toml::array{});
        child = t->get(s.name);
      }
      auto* arr = child->as_array();
      while (static_cast<int>(arr->size()) <= s.index) arr->push_back(toml::table{});
      t = (*arr)[static_cast<std::size_t>(s.index)].as_table();
      if (!t) throw InputError("'" + std::string(key) + "': " + s.name + "[" + std::to_string(s.index) + "] is not a table");
    }
  }
  const auto& last = segs.back();
  if (last.index >= 0) throw InputError("cannot assign to array element '" + std::string(key) + "'");
  t->insert_or_assign(last.name, std::move(value));
}

[[noreturn]] void wrong_type(std::string_view key, const std::string& expected, const toml::node& got) {
  throw InputError(std::string(key) + ": expected " + expected + ", got " + toml_type_name(got));
}

void collect_leaf_keys(const toml::table& t, const std::string& prefix, std::vector<std::string>& out) {
  for (auto&& [k, v] : t) {
    std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (auto* sub = v.as_table()) {
      collect_leaf_keys(*sub, key, out);
    } else if (auto* arr = v.as_array(); arr && !arr->empty() && arr->is_array_of_tables()) {
      for (std::size_t i = 0; i < arr->size(); ++i)
        collect_leaf_keys(*(*arr)[i].as_table(), key + "[" + std::to_string(i) + "]", out);
    } else {
      out.push_back(key);
    }
  }
}

}  // namespace

std::string toml_type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::array: return "an array";
    case toml::node_type::table: return "a table";
    default: return "a date/time";
  }
}

std::string strip_indices(std::string_view key) {
  std::string out;
  bool skip = false;
  for (char c : key) {
    if (c == '[') skip = true;
    if (!skip) out += c;
    if (c == ']') skip = false;
  }
  return out;
}

int edit_distance(std::string_view a, std::string_view b) {
  std::vector<int> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = static_cast<int>(j);
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = static_cast<int>(i);
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string closest_name(std::string_view name, const std::vector<std::string>& candidates) {
  auto leaf_of = [](std::string_view k) { return k.substr(k.find_last_of('.') + 1); };
  const std::string_view leaf = leaf_of(name);
  std::string best;
  int bestd = std::numeric_limits<int>::max();
  for (const auto& c : candidates)
    if (c != name && leaf_of(c) == leaf)
      if (int d = edit_distance(name, c); d < bestd) bestd = d, best = c;
  if (!best.empty()) return best;
  bestd = kSuggestDistance + 1;
  for (const auto& c : candidates)
    if (c != name)
      if (int d = edit_distance(name, c); d < bestd) bestd = d, best = c;
  return best;
}

std::string did_you_mean(std::string_view name, const std::vector<std::string>& candidates) {
  const std::string best = closest_name(name, candidates);
  return best.empty() ? "" : " (did you mean '" + best + "'?)";
}

Config Config::from_string(std::string_view text, std::string_view source) {
  Config c;
  c.source_ = std::string(source);
  try {
    c.table_ = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    const auto& r = e.source().begin;
    std::ostringstream os;
    os << source << ":" << r.line << ":" << r.column << ": TOML syntax error: " << e.description();
    throw InputError(os.str());
  }
  return c;
}

Config Config::from_file(const std::string& path, std::string_view source) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot read configuration file '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return from_string(ss.str(), source.empty() ? std::string_view(path) : source);
}

ParsedValue parse_value(std::string_view text) {
  ParsedValue v;
  try {
    v.holder = toml::parse("v = " + std::string(text));
  } catch (const toml::parse_error&) {
    v.holder = toml::table{{"v", std::string(text)}};  // a bare word: take it as a string
  }
  return v;
}

Assignment parse_assignment(std::string_view text) {
  const auto eq = text.find('=');
  if (eq == std::string_view::npos || eq == 0) throw InputError("--set '" + std::string(text) + "': expected key=value");
  Assignment a;
  a.key = std::string(text.substr(0, eq));
  a.key.erase(0, a.key.find_first_not_of(" \t"));
  a.key.erase(a.key.find_last_not_of(" \t") + 1);
  a.value = parse_value(text.substr(eq + 1));
  return a;
}

void Config::set(std::string_view assignment) {
  Assignment a = parse_assignment(assignment);
  insert_at(table_, a.key, std::move(*a.value.holder.get("v")));
}

const toml::node* Config::find(std::string_view key) const {
  auto view = table_.at_path(key);
  return view.node();
}

bool Config::has(std::string_view key) const { return find(key) != nullptr; }

void Config::record(std::string_view key, toml::node&& value) {
  used_.insert(std::string(key));
  insert_at(resolved_, key, std::move(value));
}

double Config::get(std::string_view key, double def) {
  double v = def;
  if (auto* n = find(key)) {
    if (auto i = n->value_exact<int64_t>()) v = static_cast<double>(*i);
    else if (auto d = n->value_exact<double>()) v = *d;
    else wrong_type(key, "a number", *n);
  }
  record(key, toml::value<double>(v));
  return v;
}

int Config::get(std::string_view key, int def) {
  const std::int64_t v = get_integer(key, def);
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
    invalid(key, "the integer " + std::to_string(v) + " is too large");
  return static_cast<int>(v);
}

std::int64_t Config::get_integer(std::string_view key, std::int64_t def) {
  std::int64_t v = def;
  if (auto* n = find(key)) {
    if (auto i = n->value_exact<int64_t>()) v = *i;
    else wrong_type(key, "an integer", *n);
  }
  record(key, toml::value<int64_t>(v));
  return v;
}

std::vector<std::int64_t> Config::get_integers(std::string_view key, const std::vector<std::int64_t>& def) {
  std::vector<std::int64_t> v = def;
  if (auto* n = find(key)) {
    auto* arr = n->as_array();
    if (!arr) wrong_type(key, "an array of integers", *n);
    v.clear();
    for (std::size_t i = 0; i < arr->size(); ++i) {
      const auto& e = (*arr)[i];
      if (auto iv = e.value_exact<int64_t>()) v.push_back(*iv);
      else wrong_type(std::string(key) + "[" + std::to_string(i) + "]", "an integer", e);
    }
  }
  toml::array out;
  for (auto i : v) out.push_back(i);
  record(key, std::move(out));
  return v;
}

bool Config::get(std::string_view key, bool def) {
  bool v = def;
  if (auto* n = find(key)) {
    if (auto b = n->value_exact<bool>()) v = *b;
    else wrong_type(key, "a boolean (true/false)", *n);
  }
  record(key, toml::value<bool>(v));
  return v;
}

std::string Config::get(std::string_view key, const std::string& def) {
  std::string v = def;
  if (auto* n = find(key)) {
    if (auto s = n->value_exact<std::string>()) v = *s;
    else wrong_type(key, "a string", *n);
  }
  record(key, toml::value<std::string>(v));
  return v;
}

std::vector<double> Config::get(std::string_view key, const std::vector<double>& def) {
  std::vector<double> v = def;
  if (auto* n = find(key)) {
    auto* arr = n->as_array();
    if (!arr) wrong_type(key, "an array of numbers", *n);
    v.clear();
    for (std::size_t i = 0; i < arr->size(); ++i) {
      const auto& e = (*arr)[i];
      if (auto iv = e.value_exact<int64_t>()) v.push_back(static_cast<double>(*iv));
      else if (auto dv = e.value_exact<double>()) v.push_back(*dv);
      else wrong_type(std::string(key) + "[" + std::to_string(i) + "]", "a number", e);
    }
  }
  toml::array out;
  for (double d : v) out.push_back(d);
  record(key, std::move(out));
  return v;
}

std::vector<std::string> Config::get(std::string_view key, const std::vector<std::string>& def) {
  std::vector<std::string> v = def;
  if (auto* n = find(key)) {
    auto* arr = n->as_array();
    if (!arr) wrong_type(key, "an array of strings", *n);
    v.clear();
    for (std::size_t i = 0; i < arr->size(); ++i) {
      const auto& e = (*arr)[i];
      if (auto s = e.value_exact<std::string>()) v.push_back(*s);
      else wrong_type(std::string(key) + "[" + std::to_string(i) + "]", "a string", e);
    }
  }
  toml::array out;
  for (auto& s : v) out.push_back(s);
  record(key, std::move(out));
  return v;
}

namespace {
// A whole string as a finite decimal number (std::stod alone would also take "inf", "nan",
// hexadecimal and leading spaces).
bool parse_double(const std::string& s, double& out) {
  if (s.empty() || s.find_first_not_of("0123456789+-.eE") != std::string::npos) return false;
  try {
    std::size_t used = 0;
    out = std::stod(s, &used);
    return used == s.size() && std::isfinite(out);
  } catch (const std::exception&) {
    return false;
  }
}

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string_view::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return std::string(s.substr(b, e - b + 1));
}
}  // namespace

// "[a][*]pi[/b]" or a plain number, spaces allowed around "*", "pi" and "/".
std::optional<double> parse_pi_expression(std::string_view text) {
  const std::string s = trim(text);
  const auto pos = s.find("pi");
  double v = 0;
  if (pos == std::string::npos) return parse_double(s, v) ? std::optional<double>(v) : std::nullopt;
  double a = 1.0, b = 1.0;
  std::string pre = trim(s.substr(0, pos)), post = trim(s.substr(pos + 2));
  if (!pre.empty() && pre.back() == '*') {
    pre = trim(pre.substr(0, pre.size() - 1));
    if (pre.empty()) return std::nullopt;  // "*pi"
  }
  if (!pre.empty()) {
    if (pre == "-") a = -1.0;
    else if (pre == "+") a = 1.0;
    else if (!parse_double(pre, a)) return std::nullopt;
  }
  if (!post.empty()) {
    if (post[0] != '/') return std::nullopt;
    if (!parse_double(trim(post.substr(1)), b) || b == 0.0) return std::nullopt;
  }
  v = a * M_PI / b;
  if (!std::isfinite(v)) return std::nullopt;
  return v;
}

std::string length_text(double x) {
  std::string t;
  if (x == 0) t = "0";
  else if (x == M_PI) t = "pi";
  else if (const double r = M_PI / x; r >= 2 && std::abs(r - std::round(r)) < 1e-9) t = "pi/" + number_text(std::round(r), 6);
  else t = number_text(x / M_PI, 6) + "pi";
  if (parse_pi_expression(t) != x) throw std::logic_error("length_text: " + t + " does not read back as " + number_text(x, 17));
  return t;
}

std::vector<int> Config::get_ints(std::string_view key, const std::vector<int>& def, int min_value) {
  const std::vector<double> v = get(key, std::vector<double>(def.begin(), def.end()));
  std::vector<int> r;
  toml::array recorded;
  for (double d : v) {
    if (d != std::floor(d) || d < min_value || d > std::numeric_limits<int>::max())
      invalid(key, "entries must be integers >= " + std::to_string(min_value));
    r.push_back(static_cast<int>(d));
    recorded.push_back(static_cast<int64_t>(r.back()));
  }
  record(key, std::move(recorded));
  return r;
}

double Config::get_pi(std::string_view key, double def) {
  double v = def;
  auto* n = find(key);
  if (!n) {
    record(key, toml::value<double>(v));
    return v;
  }
  if (auto i = n->value_exact<int64_t>()) v = static_cast<double>(*i);
  else if (auto d = n->value_exact<double>()) v = *d;
  else if (auto s = n->value_exact<std::string>()) {
    const auto parsed = parse_pi_expression(*s);
    if (!parsed)
      throw InputError(std::string(key) + ": cannot read '" + *s + "' as a number (forms: 0.5, \"pi/50\", \"2.3pi\")");
    v = *parsed;
    record(key, toml::value<std::string>(*s));
    return v;
  } else wrong_type(key, "a number or a string such as \"pi/50\"", *n);
  record(key, toml::value<double>(v));
  return v;
}

int Config::table_array_size(std::string_view key) {
  auto* n = find(key);
  if (!n) return 0;
  auto* arr = n->as_array();
  if (!arr || !(arr->empty() || arr->is_array_of_tables()))
    wrong_type(key, "an array of tables ([[" + std::string(key) + "]])", *n);
  used_.insert(std::string(key));
  return static_cast<int>(arr->size());
}

void Config::invalid(std::string_view key, std::string_view what) {
  throw InputError(std::string(key) + ": " + std::string(what));
}

void Config::check_unknown(const std::vector<std::string>& sections,
                           const std::vector<std::string>& known_sections) const {
  for (auto&& [k, v] : table_) {
    std::string name(k.str());
    if (std::find(known_sections.begin(), known_sections.end(), name) != known_sections.end()) continue;
    throw InputError(source_ + ": unknown section or key '" + name + "'" + did_you_mean(name, known_sections));
  }
  std::vector<std::string> keys;
  collect_leaf_keys(table_, "", keys);
  std::vector<std::string> used_plain;
  for (const auto& u : used_) used_plain.push_back(strip_indices(u));
  for (const auto& key : keys) {
    std::string top = key.substr(0, key.find_first_of(".["));
    if (std::find(sections.begin(), sections.end(), top) == sections.end()) continue;
    if (used_.count(key)) continue;
    std::string plain = strip_indices(key);
    if (std::find(used_plain.begin(), used_plain.end(), plain) != used_plain.end()) continue;
    throw InputError(source_ + ": unknown key '" + key + "'" + did_you_mean(plain, used_plain));
  }
}

std::string Config::resolved_toml() const {
  std::ostringstream os;
  os << toml::toml_formatter(resolved_);
  return os.str();
}

}  // namespace hinflow::io
