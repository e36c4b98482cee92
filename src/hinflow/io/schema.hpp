#pragma once
// hinflow::io — the configuration schema: every key of every stage, declared once.
//
// Purpose
//   Each stage declares the keys of its TOML section in its own schema.cpp (name, type,
//   default, range, one-line doc) as an io::Section. From that one declaration come
//     - the stage's reader (SectionReader: typed reads with the declared default and range),
//     - the validation of a whole file (Schema::validate: every key of every section, so a
//       typo in [design.analysis] fails `hinflow freqresp` too),
//     - the key list of each subcommand's --help (Schema::help),
//     - the complete commented default file (Schema::defaults_toml, `hinflow config defaults`).
//   The program's schema is assembled in one place, in pipeline order (app/schema.cpp).
//
// Types (KeyType)
//   Number, Integer, Boolean, String (optionally one of a list of choices), Length (a number
//   that may be written with pi: 0.5, "pi/50", "100pi", "2.3*pi", "-80pi"), NumberList,
//   IntegerList, StringList, NumberOrList ("one number for every channel, or a vector of
//   one entry per channel": read with SectionReader::per_channel(key, n)), and AutoOrNumbers /
//   AutoOrIntegers (the same, or the string "auto": the reader chooses; declared with
//   Section::auto_per_channel(_integers), read with SectionReader::auto_per_channel(_integers),
//   std::nullopt for "auto"). Arrays of tables
//   ([[channel.panel]]) are declared with Section::table_array; their keys "panel.x0" apply
//   to every entry and are read as "panel[i].x0". An open table ([study.grid], Section::
//   open_table) holds keys that are not declared: the validation checks only that it is a
//   table, the stage's reader interprets its entries.
//   Ranges (above/at_least/below/at_most) apply to numbers, lengths and to every entry of a
//   list; numbers must be finite.
//
// Adding keys to a stage (src/hinflow/<stage>/schema.cpp)
//     io::Section s("design", "robust H-infinity design (Sections II-B .. III-B)");
//     s.integer("pairs", 4, "m of eq. (21): panel pairs").at_least(1).at_most(16);
//     s.per_channel("weights.q3", {1.95, 2.5, 1.72, 1.44}, "design.pairs", "W3' = diag(q3) w3(s)").above(0);
//     s.check([](io::Config& c) { read_design_parameters(c); });   // cross-key checks: the reader
//   and in the reader:
//     io::SectionReader r(cfg, design::config_section());
//     p.pairs = r.integer("pairs");
//     p.q3 = r.per_channel("weights.q3", p.pairs);   // one number or p.pairs of them
//
// Sections checked by their reader alone (Section::reader_checked): a stage that has not
// declared its keys yet registers its reader; the validation runs it on a copy of the file and
// rejects every key of the section that the reader did not read (the behaviour of
// Config::check_unknown), so nothing breaks while a stage moves onto the schema.
//
// Errors
//   InputError naming the key: unknown key or section (with a "did you mean"), wrong type,
//   out of range, not one of the choices, wrong number of entries. std::logic_error for a
//   programming error (a reader asking for an undeclared key, or reading a key that its
//   section does not declare).
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "hinflow/io/config.hpp"

namespace hinflow::io {

enum class KeyType {
  Number,
  Integer,
  Boolean,
  String,
  Length,
  NumberList,
  IntegerList,
  StringList,
  NumberOrList,
  AutoOrNumbers,   ///< "auto", one number for every channel, or one per channel
  AutoOrIntegers,  ///< "auto", one integer for every channel, or one per channel
};

/// "a number", "an integer", ... as used in messages and --help.
std::string key_type_name(KeyType t);

struct Bound {
  double value = 0;
  bool strict = false;  ///< > or < rather than >= or <=
};

/// One declared key. Built by the Section methods; the setters return *this for chaining.
struct KeySpec {
  std::string name;  ///< relative to the section: "re", "pump.Ap", "panel.x0"
  KeyType type = KeyType::Number;
  std::string doc;
  /// The default as a TOML value (under the key "v"), or empty when the reader computes it
  /// (computed_default then says what it is, e.g. "the paper's 320 frequencies").
  toml::table default_value;
  std::string computed_default;
  std::optional<Bound> lo, hi;
  std::vector<std::string> choices;  ///< String: allowed values (empty: any)
  std::size_t min_entries = 0;       ///< lists
  std::string count_key;             ///< NumberOrList, AutoOr*: the key that gives the number of channels (doc)

  bool has_default() const { return !default_value.empty(); }
  KeySpec& above(double v) { lo = Bound{v, true}; return *this; }
  KeySpec& at_least(double v) { lo = Bound{v, false}; return *this; }
  KeySpec& below(double v) { hi = Bound{v, true}; return *this; }
  KeySpec& at_most(double v) { hi = Bound{v, false}; return *this; }
  KeySpec& non_empty() { min_entries = 1; return *this; }

  /// "number > 0", "integer in [4, 400]", "one of \"pair\", \"single\"", ...
  std::string describe() const;
  /// The default as TOML text ("10000.0", "\"pi/50\"", "[8, 10]"), or "" when computed.
  std::string default_text() const;
};

class Section {
 public:
  Section(std::string name, std::string doc);
  /// A section whose keys are not declared: the validation runs reader on a copy of the
  /// configuration and rejects the section's keys it did not read (see the header comment).
  static Section reader_checked(std::string name, std::string doc, std::function<void(Config&)> reader);

  KeySpec& number(std::string key, double def, std::string doc);
  KeySpec& integer(std::string key, std::int64_t def, std::string doc);
  KeySpec& boolean(std::string key, bool def, std::string doc);
  /// choices empty: any string.
  KeySpec& string(std::string key, std::string def, std::vector<std::string> choices, std::string doc);
  /// def as written: "pi/50", "9pi", "0.5".
  KeySpec& length(std::string key, std::string def, std::string doc);
  /// The default as a number, shown as length_text(def) ("60pi", "pi/50").
  KeySpec& length(std::string key, double def, std::string doc);
  KeySpec& numbers(std::string key, std::vector<double> def, std::string doc);
  KeySpec& integers(std::string key, std::vector<std::int64_t> def, std::string doc);
  KeySpec& strings(std::string key, std::vector<std::string> def, std::string doc);
  /// One number for every channel or a vector with one entry per channel; count_key names the
  /// key that sets the number of channels (e.g. "design.pairs"). def: one value or a vector.
  KeySpec& per_channel(std::string key, std::vector<double> def, std::string count_key, std::string doc);
  /// "auto" (the reader chooses), one number for every channel or one per channel. def: empty
  /// for the default "auto", else one value or a vector.
  KeySpec& auto_per_channel(std::string key, std::vector<double> def, std::string count_key, std::string doc);
  /// The same with integer entries (e.g. orders).
  KeySpec& auto_per_channel_integers(std::string key, std::vector<std::int64_t> def, std::string count_key,
                                     std::string doc);
  /// A key whose default the reader computes from other values (no fixed default): what says
  /// what it is, e.g. computed("omega", KeyType::NumberList, "the paper's 320 frequencies", doc).
  /// The reader passes the default: SectionReader::numbers("omega", paper_frequencies()).
  KeySpec& computed(std::string key, KeyType type, std::string what, std::string doc);

  /// A subtable [name.sub] (keys "sub.x" may also create it implicitly): its doc line.
  Section& table(std::string sub, std::string doc);
  /// An array of tables [[name.sub]]; keys "sub.x" then apply to every entry.
  Section& table_array(std::string sub, std::string doc);
  /// A subtable [name.sub] whose entries are not declared: any keys and values, interpreted by
  /// the stage's reader (e.g. [study.grid], one entry per grid axis). The validation checks only
  /// that it is a table.
  Section& open_table(std::string sub, std::string doc);
  /// Cross-key checks run by the validation on a copy of the configuration: the stage's reader.
  Section& check(std::function<void(Config&)> reader);

  /// Checks this section of cfg as Schema::validate does (a table; every key declared, typed and
  /// in range, a "did you mean" among this section's keys; then check()); the other sections of
  /// cfg are not looked at. Throws InputError naming the first culprit; cfg is not modified.
  void validate(const Config& cfg) const;

  const std::string& name() const { return name_; }
  const std::string& doc() const { return doc_; }
  bool declares_keys() const { return !reader_only_; }
  const std::vector<KeySpec>& keys() const { return keys_; }
  /// The spec of a key relative to the section, indices stripped ("panel.x0"); nullptr if none.
  const KeySpec* find(std::string_view key) const;
  /// True for a declared subtable (explicit or implied by a dotted key) / array of tables.
  bool is_table(std::string_view sub) const;
  bool is_table_array(std::string_view sub) const;
  bool is_open_table(std::string_view sub) const;
  const std::function<void(Config&)>& reader() const { return reader_; }

  struct Table {
    std::string name, doc;
    bool array = false;
    bool open = false;  ///< entries not declared (open_table)
  };
  const std::vector<Table>& tables() const { return tables_; }

 private:
  KeySpec& add(std::string key, KeyType type, std::string doc);
  std::string name_, doc_;
  std::vector<KeySpec> keys_;
  std::vector<Table> tables_;
  std::function<void(Config&)> reader_;
  bool reader_only_ = false;
};

class Schema {
 public:
  /// Adds a section (names must be unique).
  void add(Section s);
  const Section* section(std::string_view name) const;
  const std::vector<Section>& sections() const { return sections_; }
  /// The spec of a full key ("channel.re", "cfd.panel[1].x0"); nullptr when no section declares
  /// it (also for the keys of a reader-checked section: set the value and validate instead).
  const KeySpec* find(std::string_view full_key) const;

  /// Checks the whole configuration: every top-level section known; every key declared, of
  /// the declared type and in range; then each section's cross-key checks (its reader on a
  /// copy). Throws InputError naming the first culprit. cfg itself is not modified.
  void validate(const Config& cfg) const;

  /// The complete commented default file (every key, its default, type/range and doc).
  std::string defaults_toml() const;
  /// The key list for --help of a command that reads the given sections.
  std::string help(const std::vector<std::string>& sections) const;

 private:
  std::vector<Section> sections_;
};

/// Typed reads of one section's keys with the declared defaults and ranges; every read is
/// recorded in the Config (resolved_toml, check_unknown). Keys are relative to the section
/// and may carry indices into arrays of tables: "panel[2].x0".
class SectionReader {
 public:
  SectionReader(Config& cfg, const Section& section);

  double number(std::string_view key);  ///< Number or Length (pi allowed)
  double number(std::string_view key, double computed_default);
  int integer(std::string_view key);
  int integer(std::string_view key, int computed_default);
  bool flag(std::string_view key);
  std::string string(std::string_view key);
  std::vector<double> numbers(std::string_view key);
  std::vector<double> numbers(std::string_view key, const std::vector<double>& computed_default);
  std::vector<int> integers(std::string_view key);
  std::vector<int> integers(std::string_view key, const std::vector<int>& computed_default);
  std::vector<std::string> strings(std::string_view key);
  /// NumberOrList: exactly n values (one number is repeated n times).
  std::vector<double> per_channel(std::string_view key, std::size_t n);
  /// AutoOrNumbers: std::nullopt for "auto", else exactly n values (one number is repeated).
  std::optional<std::vector<double>> auto_per_channel(std::string_view key, std::size_t n);
  /// AutoOrIntegers: as auto_per_channel; computed_default, when given, replaces the declared
  /// default for an absent key (std::nullopt: "auto").
  std::optional<std::vector<int>> auto_per_channel_integers(std::string_view key, std::size_t n);
  std::optional<std::vector<int>> auto_per_channel_integers(std::string_view key, std::size_t n,
                                                            const std::optional<std::vector<int>>& computed_default);
  /// Entries of an array of tables (0 when absent).
  int count(std::string_view table_array);
  bool has(std::string_view key) const;
  std::string full_key(std::string_view key) const;
  [[noreturn]] void invalid(std::string_view key, std::string_view what) const;

 private:
  const KeySpec& spec(std::string_view key, std::initializer_list<KeyType> allowed) const;
  Config& cfg_;
  const Section& section_;
};

/// Reads and checks the value of key (full name, indices allowed) against spec, recording it
/// in cfg. Used by SectionReader and by the validation.
void read_checked(Config& cfg, const KeySpec& spec, const std::string& full_key);

}  // namespace hinflow::io
