#pragma once
// hinflow::io::Config — TOML configuration with strict checking.
//
// Purpose
//   The parsed file plus --set overrides. Stages read their keys through the schema
//   (schema.hpp: io::SectionReader, declared defaults and ranges), which uses the typed
//   getters below; each read records the value actually used, so that resolved_toml() gives
//   the complete resolved configuration (defaults included) that every output file stores.
//   Schema::validate checks a whole file. The older path — get(key, default) with the
//   default at the call site, then check_unknown(sections) rejecting keys nobody read — is
//   kept for the stages that have not declared their keys yet.
//
// Errors (all InputError, message names the key or the file)
//   - file missing/unreadable, TOML syntax error (with line and column);
//   - a value of the wrong type ("channel.re: expected a number, got string");
//   - an unknown key or section;
//   - a malformed --set assignment.
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "hinflow/io/error.hpp"

namespace hinflow::io {

class Config {
 public:
  Config() = default;
  /// Parses a TOML file. Throws InputError naming the file on any problem. source names the
  /// configuration in later messages (unknown keys); empty: the path.
  static Config from_file(const std::string& path, std::string_view source = {});
  /// Parses TOML text; source names it in messages.
  static Config from_string(std::string_view text, std::string_view source = "<string>");

  /// Applies one "--set key=value" override. The value is parsed as a TOML value
  /// (number, bool, string, array); a bare word that is not valid TOML is taken as a string.
  void set(std::string_view assignment);

  /// True when the key is present in the file or an override.
  bool has(std::string_view key) const;

  /// Reads a value, or the default when absent; records the resolved value.
  double get(std::string_view key, double def);
  int get(std::string_view key, int def);  ///< InputError if the value does not fit an int
  std::int64_t get_integer(std::string_view key, std::int64_t def);
  /// A list of TOML integers (1.0 is not an integer).
  std::vector<std::int64_t> get_integers(std::string_view key, const std::vector<std::int64_t>& def);
  bool get(std::string_view key, bool def);
  std::string get(std::string_view key, const std::string& def);
  std::string get(std::string_view key, const char* def) { return get(key, std::string(def)); }
  std::vector<double> get(std::string_view key, const std::vector<double>& def);
  std::vector<std::string> get(std::string_view key, const std::vector<std::string>& def);
  /// A list of integers, each >= min_value (e.g. model orders: 1, indices: 0); InputError naming
  /// the key otherwise.
  std::vector<int> get_ints(std::string_view key, const std::vector<int>& def, int min_value);
  /// A length or any real number that may be written with pi: 0.5, "pi/50", "100pi", "2.3*pi", "9 * pi".
  double get_pi(std::string_view key, double def);
  /// Number of entries of an array of tables (e.g. [[channel.panel]]), 0 when absent.
  int table_array_size(std::string_view key);

  /// Throws InputError("<key>: <what>") — for non-physical values.
  [[noreturn]] static void invalid(std::string_view key, std::string_view what);

  /// Rejects keys under the given top-level sections that were never read, and any
  /// top-level section that is not in known_sections.
  void check_unknown(const std::vector<std::string>& sections,
                     const std::vector<std::string>& known_sections) const;

  /// The resolved configuration (every key read, with the value used) as TOML text.
  std::string resolved_toml() const;
  const toml::table& resolved() const { return resolved_; }
  const std::string& source() const { return source_; }
  /// The parsed file with the overrides applied.
  const toml::table& table() const { return table_; }
  /// Every key read so far (full names, with indices into arrays of tables).
  const std::set<std::string, std::less<>>& used() const { return used_; }

 private:
  const toml::node* find(std::string_view key) const;
  void record(std::string_view key, toml::node&& value);
  toml::table table_;
  toml::table resolved_;
  std::set<std::string, std::less<>> used_;
  std::string source_;
};

/// A value written as --set takes it: TOML text ("3", "[8000, 9000]", "\"pi/50\""); a bare
/// word that is not valid TOML is a string.
struct ParsedValue {
  toml::table holder;  ///< the value, under "v"
  const toml::node& node() const { return *holder.get("v"); }
};
ParsedValue parse_value(std::string_view text);

/// One "--set key=value" as Config::set reads it: the key (spaces around it trimmed) and its
/// value. InputError "--set '<text>': expected key=value" when there is no key or no '='.
struct Assignment {
  std::string key;
  ParsedValue value;
};
Assignment parse_assignment(std::string_view text);

/// Levenshtein distance, used for "did you mean" suggestions.
int edit_distance(std::string_view a, std::string_view b);

/// The largest edit distance at which closest_name still suggests a name.
inline constexpr int kSuggestDistance = 3;

/// The "did you mean" for an unknown name, the one rule of every message that suggests: among
/// candidates other than name, one with the same last dotted component (a key put into the
/// wrong table: channel.omega -> freqresp.omega), the closest such; else the closest within
/// kSuggestDistance edits; "" when none. Ties go to the earlier candidate.
std::string closest_name(std::string_view name, const std::vector<std::string>& candidates);
/// " (did you mean '<closest_name>'?)", or "" when there is none.
std::string did_you_mean(std::string_view name, const std::vector<std::string>& candidates);

/// A length written with pi ("pi/50", "100pi", "2.3*pi", "9 * pi", "-80pi") or a plain
/// number ("0.5"); nullopt when malformed or not finite.
std::optional<double> parse_pi_expression(std::string_view text);
/// x as a user writes a length: "0", "pi", "pi/50", "60pi", "2.3pi"; std::logic_error when the
/// text does not read back (parse_pi_expression) as exactly x (a schema default is then wrong).
std::string length_text(double x);

/// "channel.panel[2].x0" -> "channel.panel.x0".
std::string strip_indices(std::string_view key);

/// "a string", "an integer", ... (the TOML type of a node, for messages).
std::string toml_type_name(const toml::node& n);

}  // namespace hinflow::io
