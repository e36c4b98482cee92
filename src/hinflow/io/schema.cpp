#include "hinflow/io/schema.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace hinflow::io {
namespace {

// Shortest text that reads back to v.
std::string num(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string quoted(const std::string& s) { return "\"" + s + "\""; }

std::string join_choices(const std::vector<std::string>& c) {
  std::string out;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (i) out += i + 1 == c.size() ? " or " : ", ";
    out += quoted(c[i]);
  }
  return out;
}

// TOML text of one value: numbers in their shortest exact form (toml++ writes 17 digits).
std::string toml_text(const toml::node& n) {
  if (auto i = n.value_exact<std::int64_t>()) return std::to_string(*i);
  if (auto d = n.value_exact<double>()) {
    if (std::isnan(*d)) return "nan";
    if (std::isinf(*d)) return *d > 0 ? "inf" : "-inf";
    std::string t = num(*d);
    if (t.find_first_of(".e") == std::string::npos) t += ".0";
    return t;
  }
  if (auto b = n.value_exact<bool>()) return *b ? "true" : "false";
  if (const auto* a = n.as_array()) {
    std::string t = "[";
    for (std::size_t i = 0; i < a->size(); ++i) t += (i ? ", " : "") + toml_text((*a)[i]);
    return t + "]";
  }
  toml::table t;  // strings (quoting and escapes), inline tables, dates: as toml++ writes them
  t.insert("v", n);
  std::ostringstream os;
  os << toml::toml_formatter(t, toml::format_flags::none);
  std::string s = os.str();
  if (s.rfind("v = ", 0) == 0) s.erase(0, 4);
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

// A table as TOML: its values, then each subtable under its full name.
void write_table(std::ostream& os, const toml::table& t, const std::string& name) {
  os << "[" << name << "]\n";
  for (auto&& [k, v] : t)
    if (!v.is_table()) os << k.str() << " = " << toml_text(v) << "\n";
  for (auto&& [k, v] : t)
    if (const auto* sub = v.as_table()) {
      os << "\n";
      write_table(os, *sub, name + "." + std::string(k.str()));
    }
}

const toml::node* default_node(const KeySpec& s) { return s.default_value.get("v"); }

// The declared default, for keys whose reader does not pass one.
const toml::node& declared_default(const KeySpec& s, const std::string& key) {
  const toml::node* n = default_node(s);
  if (!n) throw std::logic_error("schema: " + key + " has no default; the reader must pass one");
  return *n;
}

[[noreturn]] void bad(const std::string& key, const std::string& what) { throw InputError(key + ": " + what); }

bool in_range(const KeySpec& s, double v) {
  if (s.lo && (s.lo->strict ? !(v > s.lo->value) : !(v >= s.lo->value))) return false;
  if (s.hi && (s.hi->strict ? !(v < s.hi->value) : !(v <= s.hi->value))) return false;
  return true;
}

std::string range_text(const KeySpec& s) {
  if (s.lo && s.hi)
    return std::string("in ") + (s.lo->strict ? "(" : "[") + num(s.lo->value) + ", " + num(s.hi->value) +
           (s.hi->strict ? ")" : "]");
  if (s.lo) return std::string(s.lo->strict ? "> " : ">= ") + num(s.lo->value);
  if (s.hi) return std::string(s.hi->strict ? "< " : "<= ") + num(s.hi->value);
  return "";
}

void check_real(const KeySpec& s, const std::string& key, double v) {
  if (!std::isfinite(v)) bad(key, "must be a finite number, got " + num(v));
  if (!in_range(s, v)) bad(key, "must be " + range_text(s) + ", got " + num(v));
}

void check_entries(const KeySpec& s, const std::string& key, std::size_t n) {
  if (n < s.min_entries) bad(key, n == 0 ? "the list is empty" : "needs at least " + std::to_string(s.min_entries) + " entries");
}

void check_choice(const KeySpec& s, const std::string& key, const std::string& v) {
  if (s.choices.empty() || std::find(s.choices.begin(), s.choices.end(), v) != s.choices.end()) return;
  bad(key, "must be " + join_choices(s.choices) + ", got " + quoted(v));
}

template <class T>
std::vector<T> list_of(const toml::node* n) {
  std::vector<T> out;
  if (const auto* a = n ? n->as_array() : nullptr)
    for (const auto& e : *a)
      if (auto v = e.value<T>()) out.push_back(*v);
  return out;
}

double number_default(const KeySpec& s, const std::string& key) {
  const toml::node* n = default_node(s);
  if (!n) throw std::logic_error("schema: " + key + " has no default; the reader must pass one");
  if (auto str = n->value_exact<std::string>()) return *parse_pi_expression(*str);
  return *n->value<double>();
}


}  // namespace

std::string key_type_name(KeyType t) {
  switch (t) {
    case KeyType::Number: return "a number";
    case KeyType::Integer: return "an integer";
    case KeyType::Boolean: return "a boolean (true/false)";
    case KeyType::String: return "a string";
    case KeyType::Length: return "a number or a string such as \"pi/50\"";
    case KeyType::NumberList: return "an array of numbers";
    case KeyType::IntegerList: return "an array of integers";
    case KeyType::StringList: return "an array of strings";
    case KeyType::NumberOrList: return "a number or an array of numbers";
    case KeyType::AutoOrNumbers: return "\"auto\", a number or an array of numbers";
    case KeyType::AutoOrIntegers: return "\"auto\", an integer or an array of integers";
  }
  return "?";
}

std::string KeySpec::describe() const {
  std::string d;
  switch (type) {
    case KeyType::Number: d = "number"; break;
    case KeyType::Integer: d = "integer"; break;
    case KeyType::Boolean: d = "true/false"; break;
    case KeyType::String: d = "string"; break;
    case KeyType::Length: d = "length (pi allowed)"; break;
    case KeyType::NumberList: d = "list of numbers"; break;
    case KeyType::IntegerList: d = "list of integers"; break;
    case KeyType::StringList: d = "list of strings"; break;
    case KeyType::NumberOrList: d = "one number or one per " + (count_key.empty() ? std::string("channel") : count_key); break;
    case KeyType::AutoOrNumbers:
      d = "\"auto\", one number or one per " + (count_key.empty() ? std::string("channel") : count_key);
      break;
    case KeyType::AutoOrIntegers:
      d = "\"auto\", one integer or one per " + (count_key.empty() ? std::string("channel") : count_key);
      break;
  }
  const std::string r = range_text(*this);
  const bool list = type == KeyType::NumberList || type == KeyType::IntegerList || type == KeyType::NumberOrList ||
                    type == KeyType::AutoOrNumbers || type == KeyType::AutoOrIntegers;
  if (!r.empty()) d += (list ? ", each " : " ") + r;
  if (!choices.empty()) d += ": " + join_choices(choices);
  if (min_entries > 0) d += ", non-empty";
  return d;
}

std::string KeySpec::default_text() const {
  const toml::node* n = default_node(*this);
  return n ? toml_text(*n) : std::string();
}

// ---- Section ------------------------------------------------------------------------------

Section::Section(std::string name, std::string doc) : name_(std::move(name)), doc_(std::move(doc)) {}

Section Section::reader_checked(std::string name, std::string doc, std::function<void(Config&)> reader) {
  Section s(std::move(name), std::move(doc));
  s.reader_ = std::move(reader);
  s.reader_only_ = true;
  return s;
}

KeySpec& Section::add(std::string key, KeyType type, std::string doc) {
  if (reader_only_) throw std::logic_error("schema: section " + name_ + " is checked by its reader, keys cannot be declared");
  if (key.empty() || key.find('[') != std::string::npos) throw std::logic_error("schema: bad key name '" + key + "'");
  if (find(key)) throw std::logic_error("schema: " + name_ + "." + key + " declared twice");
  for (std::size_t dot = key.find('.'); dot != std::string::npos; dot = key.find('.', dot + 1)) {
    const std::string sub = key.substr(0, dot);
    if (find(sub)) throw std::logic_error("schema: " + name_ + "." + sub + " is a key and a table");
    if (is_open_table(sub)) throw std::logic_error("schema: " + name_ + "." + sub + " is an open table, its keys are not declared");
    if (!is_table(sub)) tables_.push_back({sub, "", false});
  }
  KeySpec s;
  s.name = std::move(key);
  s.type = type;
  s.doc = std::move(doc);
  keys_.push_back(std::move(s));
  return keys_.back();
}

KeySpec& Section::number(std::string key, double def, std::string doc) {
  auto& s = add(std::move(key), KeyType::Number, std::move(doc));
  s.default_value.insert("v", def);
  return s;
}

KeySpec& Section::integer(std::string key, std::int64_t def, std::string doc) {
  auto& s = add(std::move(key), KeyType::Integer, std::move(doc));
  s.default_value.insert("v", def);
  return s;
}

KeySpec& Section::boolean(std::string key, bool def, std::string doc) {
  auto& s = add(std::move(key), KeyType::Boolean, std::move(doc));
  s.default_value.insert("v", def);
  return s;
}

KeySpec& Section::string(std::string key, std::string def, std::vector<std::string> choices, std::string doc) {
  auto& s = add(std::move(key), KeyType::String, std::move(doc));
  s.default_value.insert("v", def);
  s.choices = std::move(choices);
  return s;
}

KeySpec& Section::length(std::string key, double def, std::string doc) {
  return length(std::move(key), length_text(def), std::move(doc));
}

KeySpec& Section::length(std::string key, std::string def, std::string doc) {
  const auto v = parse_pi_expression(def);
  if (!v) throw std::logic_error("schema: default '" + def + "' of " + name_ + "." + key + " is not a length");
  auto& s = add(std::move(key), KeyType::Length, std::move(doc));
  // Plain numbers are stored as numbers, pi expressions as the text (as a user writes them).
  if (def.find("pi") == std::string::npos) s.default_value.insert("v", *v);
  else s.default_value.insert("v", def);
  return s;
}

KeySpec& Section::numbers(std::string key, std::vector<double> def, std::string doc) {
  auto& s = add(std::move(key), KeyType::NumberList, std::move(doc));
  toml::array a;
  for (double d : def) a.push_back(d);
  s.default_value.insert("v", std::move(a));
  return s;
}

KeySpec& Section::integers(std::string key, std::vector<std::int64_t> def, std::string doc) {
  auto& s = add(std::move(key), KeyType::IntegerList, std::move(doc));
  toml::array a;
  for (auto d : def) a.push_back(d);
  s.default_value.insert("v", std::move(a));
  return s;
}

KeySpec& Section::strings(std::string key, std::vector<std::string> def, std::string doc) {
  auto& s = add(std::move(key), KeyType::StringList, std::move(doc));
  toml::array a;
  for (auto& d : def) a.push_back(d);
  s.default_value.insert("v", std::move(a));
  return s;
}

KeySpec& Section::per_channel(std::string key, std::vector<double> def, std::string count_key, std::string doc) {
  if (def.empty()) throw std::logic_error("schema: " + name_ + "." + key + ": per-channel default needs a value");
  auto& s = add(std::move(key), KeyType::NumberOrList, std::move(doc));
  s.count_key = std::move(count_key);
  if (def.size() == 1) {
    s.default_value.insert("v", def[0]);
  } else {
    toml::array a;
    for (double d : def) a.push_back(d);
    s.default_value.insert("v", std::move(a));
  }
  return s;
}

namespace {

template <class T>
KeySpec& auto_default(KeySpec& s, const std::vector<T>& def) {
  if (def.empty()) {
    s.default_value.insert("v", "auto");
  } else if (def.size() == 1) {
    s.default_value.insert("v", def[0]);
  } else {
    toml::array a;
    for (const T& d : def) a.push_back(d);
    s.default_value.insert("v", std::move(a));
  }
  return s;
}

}  // namespace

KeySpec& Section::auto_per_channel(std::string key, std::vector<double> def, std::string count_key, std::string doc) {
  auto& s = add(std::move(key), KeyType::AutoOrNumbers, std::move(doc));
  s.count_key = std::move(count_key);
  return auto_default(s, def);
}

KeySpec& Section::auto_per_channel_integers(std::string key, std::vector<std::int64_t> def, std::string count_key,
                                            std::string doc) {
  auto& s = add(std::move(key), KeyType::AutoOrIntegers, std::move(doc));
  s.count_key = std::move(count_key);
  return auto_default(s, def);
}

KeySpec& Section::computed(std::string key, KeyType type, std::string what, std::string doc) {
  auto& s = add(std::move(key), type, std::move(doc));
  s.computed_default = std::move(what);
  return s;
}

Section& Section::table(std::string sub, std::string doc) {
  for (auto& t : tables_)
    if (t.name == sub) {
      t.doc = std::move(doc);
      return *this;
    }
  if (find(sub)) throw std::logic_error("schema: " + name_ + "." + sub + " is a key and a table");
  tables_.push_back({std::move(sub), std::move(doc), false});
  return *this;
}

Section& Section::table_array(std::string sub, std::string doc) {
  if (sub.find('.') != std::string::npos) throw std::logic_error("schema: arrays of tables only directly in a section");
  table(sub, std::move(doc));
  for (auto& t : tables_)
    if (t.name == sub) t.array = true;
  return *this;
}

Section& Section::open_table(std::string sub, std::string doc) {
  table(sub, std::move(doc));
  for (auto& t : tables_)
    if (t.name == sub) t.open = true;
  return *this;
}

Section& Section::check(std::function<void(Config&)> reader) {
  reader_ = std::move(reader);
  return *this;
}

const KeySpec* Section::find(std::string_view key) const {
  const std::string plain = strip_indices(key);
  for (const auto& k : keys_)
    if (k.name == plain) return &k;
  return nullptr;
}

bool Section::is_table(std::string_view sub) const {
  const std::string plain = strip_indices(sub);
  return std::any_of(tables_.begin(), tables_.end(), [&](const Table& t) { return t.name == plain; });
}

bool Section::is_open_table(std::string_view sub) const {
  const std::string plain = strip_indices(sub);
  return std::any_of(tables_.begin(), tables_.end(), [&](const Table& t) { return t.name == plain && t.open; });
}

bool Section::is_table_array(std::string_view sub) const {
  const std::string plain = strip_indices(sub);
  return std::any_of(tables_.begin(), tables_.end(), [&](const Table& t) { return t.name == plain && t.array; });
}

// ---- reading one key ----------------------------------------------------------------------

namespace {

// An AutoOr* key present in cfg: checked and recorded; std::nullopt for "auto".
std::optional<std::vector<double>> read_auto(Config& cfg, const KeySpec& s, const std::string& key) {
  const bool integers = s.type == KeyType::AutoOrIntegers;
  const toml::node* n = cfg.table().at_path(key).node();
  if (!n) throw std::logic_error("schema: " + key + " is not present");
  if (n->is_string()) {
    const std::string v = cfg.get(key, std::string());
    if (v != "auto") bad(key, "expected " + key_type_name(s.type) + ", got " + quoted(v));
    return std::nullopt;
  }
  std::vector<double> v;
  if (n->is_array()) {
    if (integers) {
      for (auto i : cfg.get_integers(key, {})) v.push_back(static_cast<double>(i));
    } else {
      v = cfg.get(key, std::vector<double>{});
    }
    if (v.empty()) bad(key, "the list is empty");
    for (std::size_t i = 0; i < v.size(); ++i) {
      const std::string ki = key + "[" + std::to_string(i) + "]";
      check_real(s, ki, v[i]);
      if (integers && std::abs(v[i]) > std::numeric_limits<int>::max()) bad(ki, "the integer is too large");
    }
    return v;
  }
  if (integers ? !n->is_integer() : !n->is_number())
    throw InputError(key + ": expected " + key_type_name(s.type) + ", got " + toml_type_name(*n));
  v = {integers ? static_cast<double>(cfg.get_integer(key, 0)) : cfg.get(key, 0.0)};
  check_real(s, key, v[0]);
  if (integers && std::abs(v[0]) > std::numeric_limits<int>::max()) bad(key, "the integer is too large");
  return v;
}

// The value of an AutoOr* key (def for an absent key, recorded; std::nullopt: "auto") as n
// values: one value is repeated n times.
std::optional<std::vector<double>> auto_channels(Config& cfg, const KeySpec& s, const std::string& key, std::size_t n,
                                                 const std::optional<std::vector<double>>& def) {
  std::optional<std::vector<double>> v;
  if (cfg.has(key)) {
    v = read_auto(cfg, s, key);
  } else {
    v = def;
    const bool integers = s.type == KeyType::AutoOrIntegers;
    if (!v) {
      cfg.get(key, std::string("auto"));
    } else if (v->size() == 1) {
      if (integers) cfg.get_integer(key, static_cast<std::int64_t>(v->front()));
      else cfg.get(key, v->front());
    } else if (integers) {
      cfg.get_integers(key, std::vector<std::int64_t>(v->begin(), v->end()));
    } else {
      cfg.get(key, *v);
    }
  }
  if (!v) return std::nullopt;
  if (v->size() == 1) return std::vector<double>(n, v->front());
  if (v->size() != n)
    bad(key, std::string("expected \"auto\", one ") + (s.type == KeyType::AutoOrIntegers ? "integer" : "number") +
                 " or " + std::to_string(n) + " (one per channel" +
                 (s.count_key.empty() ? std::string() : ": " + s.count_key + " = " + std::to_string(n)) + "), got " +
                 std::to_string(v->size()) + " entries");
  return v;
}

// The declared default of an AutoOr* key; std::nullopt for "auto".
std::optional<std::vector<double>> auto_default_values(const KeySpec& s, const std::string& key) {
  const toml::node& d = declared_default(s, key);
  if (d.is_string()) return std::nullopt;
  if (d.is_array()) return list_of<double>(&d);
  return std::vector<double>{*d.value<double>()};
}

}  // namespace

void read_checked(Config& cfg, const KeySpec& s, const std::string& key) {
  switch (s.type) {
    case KeyType::Number: check_real(s, key, cfg.get(key, 0.0)); break;
    case KeyType::Length: check_real(s, key, cfg.get_pi(key, 0.0)); break;
    case KeyType::Integer: check_real(s, key, static_cast<double>(cfg.get_integer(key, 0))); break;
    case KeyType::Boolean: cfg.get(key, false); break;
    case KeyType::String: check_choice(s, key, cfg.get(key, std::string())); break;
    case KeyType::NumberList: {
      const auto v = cfg.get(key, std::vector<double>{});
      check_entries(s, key, v.size());
      for (std::size_t i = 0; i < v.size(); ++i) check_real(s, key + "[" + std::to_string(i) + "]", v[i]);
      break;
    }
    case KeyType::IntegerList: {
      const auto v = cfg.get_integers(key, {});
      check_entries(s, key, v.size());
      for (std::size_t i = 0; i < v.size(); ++i) check_real(s, key + "[" + std::to_string(i) + "]", double(v[i]));
      break;
    }
    case KeyType::StringList: {
      const auto v = cfg.get(key, std::vector<std::string>{});
      check_entries(s, key, v.size());
      for (const auto& e : v) check_choice(s, key, e);
      break;
    }
    case KeyType::NumberOrList: {
      const toml::node* n = cfg.table().at_path(key).node();
      std::vector<double> v;
      if (n && !n->is_array()) {
        if (!n->is_number()) throw InputError(key + ": expected " + key_type_name(s.type) + ", got " + toml_type_name(*n));
        v = {cfg.get(key, 0.0)};
      } else {
        v = cfg.get(key, std::vector<double>{});
        if (v.empty()) bad(key, "the list is empty");
      }
      for (std::size_t i = 0; i < v.size(); ++i) check_real(s, key + "[" + std::to_string(i) + "]", v[i]);
      break;
    }
    case KeyType::AutoOrNumbers:
    case KeyType::AutoOrIntegers: read_auto(cfg, s, key); break;
  }
}

// ---- SectionReader ------------------------------------------------------------------------

SectionReader::SectionReader(Config& cfg, const Section& section) : cfg_(cfg), section_(section) {}

std::string SectionReader::full_key(std::string_view key) const { return section_.name() + "." + std::string(key); }

const KeySpec& SectionReader::spec(std::string_view key, std::initializer_list<KeyType> allowed) const {
  const KeySpec* s = section_.find(key);
  if (!s) throw std::logic_error("schema: " + full_key(key) + " is read but not declared");
  if (std::find(allowed.begin(), allowed.end(), s->type) == allowed.end())
    throw std::logic_error("schema: " + full_key(key) + " is declared as " + key_type_name(s->type));
  return *s;
}

bool SectionReader::has(std::string_view key) const { return cfg_.has(full_key(key)); }

void SectionReader::invalid(std::string_view key, std::string_view what) const { bad(full_key(key), std::string(what)); }

double SectionReader::number(std::string_view key) {
  const auto& s = spec(key, {KeyType::Number, KeyType::Length});
  return number(key, number_default(s, full_key(key)));
}

double SectionReader::number(std::string_view key, double def) {
  const auto& s = spec(key, {KeyType::Number, KeyType::Length});
  const std::string k = full_key(key);
  const double v = s.type == KeyType::Length ? cfg_.get_pi(k, def) : cfg_.get(k, def);
  check_real(s, k, v);
  return v;
}

int SectionReader::integer(std::string_view key) {
  const auto& s = spec(key, {KeyType::Integer});
  const toml::node* n = default_node(s);
  if (!n) throw std::logic_error("schema: " + full_key(key) + " has no default; the reader must pass one");
  return integer(key, static_cast<int>(*n->value<std::int64_t>()));
}

int SectionReader::integer(std::string_view key, int def) {
  const auto& s = spec(key, {KeyType::Integer});
  const std::string k = full_key(key);
  const std::int64_t v = cfg_.get_integer(k, def);
  check_real(s, k, static_cast<double>(v));
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) bad(k, "the integer is too large");
  return static_cast<int>(v);
}

bool SectionReader::flag(std::string_view key) {
  const auto& s = spec(key, {KeyType::Boolean});
  return cfg_.get(full_key(key), *declared_default(s, full_key(key)).value<bool>());
}

std::string SectionReader::string(std::string_view key) {
  const auto& s = spec(key, {KeyType::String});
  const std::string k = full_key(key);
  const std::string v = cfg_.get(k, *declared_default(s, k).value<std::string>());
  check_choice(s, k, v);
  return v;
}

std::vector<double> SectionReader::numbers(std::string_view key) {
  const auto& s = spec(key, {KeyType::NumberList});
  if (!s.has_default()) throw std::logic_error("schema: " + full_key(key) + " has no default; the reader must pass one");
  return numbers(key, list_of<double>(default_node(s)));
}

std::vector<double> SectionReader::numbers(std::string_view key, const std::vector<double>& def) {
  const auto& s = spec(key, {KeyType::NumberList});
  const std::string k = full_key(key);
  const auto v = cfg_.get(k, def);
  check_entries(s, k, v.size());
  for (std::size_t i = 0; i < v.size(); ++i) check_real(s, k + "[" + std::to_string(i) + "]", v[i]);
  return v;
}

std::vector<int> SectionReader::integers(std::string_view key) {
  const auto& s = spec(key, {KeyType::IntegerList});
  if (!s.has_default()) throw std::logic_error("schema: " + full_key(key) + " has no default; the reader must pass one");
  const auto d = list_of<std::int64_t>(default_node(s));
  return integers(key, std::vector<int>(d.begin(), d.end()));
}

std::vector<int> SectionReader::integers(std::string_view key, const std::vector<int>& def) {
  const auto& s = spec(key, {KeyType::IntegerList});
  const std::string k = full_key(key);
  const auto v = cfg_.get_integers(k, std::vector<std::int64_t>(def.begin(), def.end()));
  check_entries(s, k, v.size());
  std::vector<int> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    check_real(s, k + "[" + std::to_string(i) + "]", static_cast<double>(v[i]));
    if (v[i] < std::numeric_limits<int>::min() || v[i] > std::numeric_limits<int>::max())
      bad(k + "[" + std::to_string(i) + "]", "the integer is too large");
    out.push_back(static_cast<int>(v[i]));
  }
  return out;
}

std::vector<std::string> SectionReader::strings(std::string_view key) {
  const auto& s = spec(key, {KeyType::StringList});
  const std::string k = full_key(key);
  const auto v = cfg_.get(k, list_of<std::string>(&declared_default(s, k)));
  check_entries(s, k, v.size());
  for (const auto& e : v) check_choice(s, k, e);
  return v;
}

std::vector<double> SectionReader::per_channel(std::string_view key, std::size_t n) {
  const auto& s = spec(key, {KeyType::NumberOrList});
  const std::string k = full_key(key);
  std::vector<double> v;
  if (cfg_.has(k)) {
    read_checked(cfg_, s, k);
    const toml::node* node = cfg_.table().at_path(k).node();
    v = node->is_array() ? list_of<double>(node) : std::vector<double>{*node->value<double>()};
  } else {
    const toml::node* d = &declared_default(s, k);
    v = d->is_array() ? list_of<double>(d) : std::vector<double>{*d->value<double>()};
    if (v.size() == 1) cfg_.get(k, v[0]);
    else cfg_.get(k, v);
  }
  if (v.size() == 1) return std::vector<double>(n, v[0]);
  if (v.size() != n)
    bad(k, "expected one number or " + std::to_string(n) + " (one per channel" +
               (s.count_key.empty() ? std::string() : ": " + s.count_key + " = " + std::to_string(n)) + "), got " +
               std::to_string(v.size()) + " entries");
  return v;
}

std::optional<std::vector<double>> SectionReader::auto_per_channel(std::string_view key, std::size_t n) {
  const auto& s = spec(key, {KeyType::AutoOrNumbers});
  const std::string k = full_key(key);
  return auto_channels(cfg_, s, k, n, auto_default_values(s, k));
}

std::optional<std::vector<int>> SectionReader::auto_per_channel_integers(std::string_view key, std::size_t n) {
  const auto& s = spec(key, {KeyType::AutoOrIntegers});
  const auto d = auto_default_values(s, full_key(key));
  if (!d) return auto_per_channel_integers(key, n, std::nullopt);
  return auto_per_channel_integers(key, n, std::vector<int>(d->begin(), d->end()));
}

std::optional<std::vector<int>> SectionReader::auto_per_channel_integers(
    std::string_view key, std::size_t n, const std::optional<std::vector<int>>& computed_default) {
  const auto& s = spec(key, {KeyType::AutoOrIntegers});
  std::optional<std::vector<double>> def;
  if (computed_default) def = std::vector<double>(computed_default->begin(), computed_default->end());
  const auto v = auto_channels(cfg_, s, full_key(key), n, def);
  if (!v) return std::nullopt;
  return std::vector<int>(v->begin(), v->end());
}

int SectionReader::count(std::string_view table_array) {
  if (!section_.is_table_array(table_array))
    throw std::logic_error("schema: " + full_key(table_array) + " is not a declared array of tables");
  return cfg_.table_array_size(full_key(table_array));
}

// ---- Schema -------------------------------------------------------------------------------

void Schema::add(Section s) {
  if (section(s.name())) throw std::logic_error("schema: section " + s.name() + " added twice");
  sections_.push_back(std::move(s));
}

const Section* Schema::section(std::string_view name) const {
  for (const auto& s : sections_)
    if (s.name() == name) return &s;
  return nullptr;
}

const KeySpec* Schema::find(std::string_view full_key) const {
  const auto dot = full_key.find('.');
  if (dot == std::string_view::npos) return nullptr;
  const Section* s = section(full_key.substr(0, dot));
  return s && s->declares_keys() ? s->find(full_key.substr(dot + 1)) : nullptr;
}

namespace {

// Full names of the keys and tables a section declares (the candidates of "did you mean").
void add_candidates(const Section& s, std::vector<std::string>& out) {
  for (const auto& k : s.keys()) out.push_back(s.name() + "." + k.name);
  for (const auto& t : s.tables()) out.push_back(s.name() + "." + t.name);
}

struct Walker {
  Config& scratch;
  const std::string& source;
  std::vector<std::string> candidates;  // every declared key and table, full names

  [[noreturn]] void unknown(const std::string& full) const {
    const std::string plain = strip_indices(full);
    throw InputError(source + ": unknown key '" + full + "'" + did_you_mean(plain, candidates));
  }

  // The top-level table of sec: a table, and (when it declares keys) every key declared, typed, in range.
  void section(const Section& sec, const toml::node& node) {
    const auto* t = node.as_table();
    if (!t) throw InputError(sec.name() + ": expected a table [" + sec.name() + "], got " + toml_type_name(node));
    if (sec.declares_keys()) walk(sec, *t, "", sec.name());
  }

  void walk(const Section& sec, const toml::table& t, const std::string& rel, const std::string& full) {
    for (auto&& [k, node] : t) {
      const std::string name(k.str());
      const std::string r = rel.empty() ? name : rel + "." + name;
      const std::string f = full + "." + name;
      if (sec.is_open_table(r)) {
        if (!node.is_table()) throw InputError(f + ": expected a table [" + f + "], got " + toml_type_name(node));
      } else if (const auto* sub = node.as_table()) {
        if (const KeySpec* s = sec.find(r)) throw InputError(f + ": expected " + key_type_name(s->type) + ", got a table");
        if (!sec.is_table(r) || sec.is_table_array(r)) unknown(f);
        walk(sec, *sub, r, f);
      } else if (sec.is_table_array(r)) {
        const auto* arr = node.as_array();
        if (!arr || !(arr->empty() || arr->is_array_of_tables()))
          throw InputError(f + ": expected an array of tables ([[" + f + "]]), got " + toml_type_name(node));
        for (std::size_t i = 0; i < arr->size(); ++i)
          walk(sec, *(*arr)[i].as_table(), r, f + "[" + std::to_string(i) + "]");
      } else if (const KeySpec* s = sec.find(r)) {
        read_checked(scratch, *s, f);
      } else if (sec.is_table(r)) {
        throw InputError(f + ": expected a table [" + f + "], got " + toml_type_name(node));
      } else {
        unknown(f);
      }
    }
  }
};

// The cross-key checks of sec: its reader on a fresh copy of cfg. A reader-checked section's
// unread keys are unknown (known: the top-level sections that are not errors); a reader that
// reads a key no section declares is a bug (owner: the section of a top-level name, or nullptr).
void run_check(const Section& sec, const Config& cfg, const std::vector<std::string>& known,
               const std::function<const Section*(std::string_view)>& owner) {
  if (!sec.reader()) return;
  Config copy = cfg;
  sec.reader()(copy);
  if (!sec.declares_keys()) {
    copy.check_unknown({sec.name()}, known);
    return;
  }
  for (const auto& used : copy.used()) {
    const std::string top = used.substr(0, used.find('.'));
    const Section* o = owner(top);
    if (!o || !o->declares_keys()) continue;
    const std::string rel = used.find('.') == std::string::npos ? "" : used.substr(used.find('.') + 1);
    if (!o->find(rel) && !o->is_table_array(rel))
      throw std::logic_error("schema: the reader of [" + sec.name() + "] reads " + used + ", which no section declares");
  }
}

}  // namespace

void Section::validate(const Config& cfg) const {
  Config scratch = cfg;
  Walker w{scratch, cfg.source(), {}};
  add_candidates(*this, w.candidates);
  if (const toml::node* node = cfg.table().get(name_)) w.section(*this, *node);
  std::vector<std::string> top;
  for (auto&& [k, v] : cfg.table()) top.emplace_back(k.str());
  run_check(*this, cfg, top, [this](std::string_view n) { return n == name_ ? this : nullptr; });
}

void Schema::validate(const Config& cfg) const {
  Config scratch = cfg;
  Walker w{scratch, cfg.source(), {}};
  std::vector<std::string> names;
  for (const auto& s : sections_) {
    names.push_back(s.name());
    add_candidates(s, w.candidates);
  }
  // 1. every top-level section known, every key declared, typed and in range
  for (auto&& [k, node] : cfg.table()) {
    const std::string name(k.str());
    const Section* sec = section(name);
    if (!sec) {
      // a section name, else a key written without its section
      const auto& pool = closest_name(name, names).empty() ? w.candidates : names;
      throw InputError(cfg.source() + ": unknown section or key '" + name + "'" + did_you_mean(name, pool));
    }
    w.section(*sec, node);
  }
  // 2. cross-key checks: each section's reader on a fresh copy
  for (const auto& sec : sections_) run_check(sec, cfg, names, [this](std::string_view n) { return section(n); });
}

std::string Schema::help(const std::vector<std::string>& names) const {
  std::ostringstream os;
  os << "Configuration keys it reads (the whole file is checked: an unknown or misspelt key in any\n"
        "section is an error; `hinflow config defaults` writes every key, `hinflow config check FILE`\n"
        "validates a file):\n";
  for (const auto& n : names) {
    const Section* s = section(n);
    if (!s) continue;
    os << "  [" << s->name() << "] " << s->doc() << "\n";
    if (!s->declares_keys()) {
      os << "    (keys checked by the stage's reader; documented in examples/paper.toml)\n";
      continue;
    }
    for (const auto& k : s->keys()) {
      std::string head = "    " + s->name() + "." + k.name;
      head += " = " + (k.has_default() ? k.default_text() : "(" + k.computed_default + ")");
      os << head << "  [" << k.describe() << "]  " << k.doc << "\n";
    }
    for (const auto& t : s->tables())
      if (t.open) os << "    [" << s->name() << "." << t.name << "]  [table of any keys]  " << t.doc << "\n";
  }
  return os.str();
}

std::string Schema::defaults_toml() const {
  std::ostringstream os;
  os << "# hinflow — every configuration key with its default value, type/range and meaning.\n"
        "# Written by `hinflow config defaults` from the schema (src/hinflow/<stage>/schema.cpp);\n"
        "# do not edit by hand. Running without a configuration file uses exactly these values.\n"
        "# Lengths may be written with pi (\"pi/50\", \"9pi\", \"2.3*pi\"). Unknown or misspelt keys are\n"
        "# rejected; `hinflow config check FILE [--set key=value]` validates a file without running.\n";
  auto line = [&](const std::string& assignment, const std::string& comment) {
    std::string a = assignment;
    if (a.size() < 30) a.resize(30, ' ');
    else a += "  ";
    os << a << "# " << comment << "\n";
  };
  for (const auto& s : sections_) {
    os << "\n# " << std::string(88, '-') << "\n# [" << s.name() << "] " << s.doc() << "\n";
    if (!s.declares_keys()) {
      os << "# (keys not declared in the schema yet: checked by the stage's reader; these are the values\n"
            "# it uses by default, documented in examples/paper.toml)\n";
      Config empty = Config::from_string("", "<defaults>");
      s.reader()(empty);
      if (const auto* sub = empty.resolved().get_as<toml::table>(s.name())) write_table(os, *sub, s.name());
      continue;
    }
    // keys grouped by their table: the section's own keys first, then each subtable
    std::vector<std::string> groups{""};
    for (const auto& t : s.tables())
      if (std::find(groups.begin(), groups.end(), t.name) == groups.end()) groups.push_back(t.name);
    for (const auto& g : groups) {
      const Section::Table* tab = nullptr;
      for (const auto& t : s.tables())
        if (t.name == g) tab = &t;
      const bool array = tab && tab->array;
      const std::string prefix = array ? "# " : "";
      if (!g.empty()) {
        const std::string header = array ? "[[" + s.name() + "." + g + "]]" : "[" + s.name() + "." + g + "]";
        os << "\n";
        const std::string note = array ? " (an array of tables; none by default)" : tab && tab->open ? " (empty by default)" : "";
        if (tab && !tab->doc.empty()) line(prefix + header, tab->doc + note);
        else os << prefix << header << "\n";
      } else {
        os << "[" << s.name() << "]\n";
      }
      for (const auto& k : s.keys()) {
        const auto dot = k.name.find_last_of('.');
        const std::string table = dot == std::string::npos ? "" : k.name.substr(0, dot);
        if (table != g) continue;
        const std::string leaf = dot == std::string::npos ? k.name : k.name.substr(dot + 1);
        if (k.has_default() && !array) line(leaf + " = " + k.default_text(), k.describe() + ". " + k.doc);
        else if (k.has_default()) line("# " + leaf + " = " + k.default_text(), k.describe() + ". " + k.doc);
        else line("# " + leaf + " = ...", k.describe() + "; default: " + k.computed_default + ". " + k.doc);
      }
    }
  }
  return os.str();
}

}  // namespace hinflow::io
