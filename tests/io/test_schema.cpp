// The configuration schema (src/hinflow/io/schema.hpp): typed reads with declared defaults and
// ranges, whole-file validation with one message naming the culprit, arrays of tables,
// "one number or one per channel" (also with "auto"), sections checked by their reader, the
// commented default file and --help text. Deterministic (no random input).
#include <gtest/gtest.h>

#include "error_of.hpp"

#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

#include "hinflow/io/schema.hpp"

using namespace hinflow;
using io::Config;
using io::KeyType;
using io::Section;
using io::SectionReader;

namespace {

// A small stage with every kind of key.
Section demo() {
  Section s("demo", "a demonstration stage");
  s.number("re", 1e4, "Reynolds number").above(0);
  s.integer("order", 40, "an order").at_least(4).at_most(400);
  s.boolean("enabled", true, "a switch");
  s.string("kind", "pair", {"pair", "single"}, "a choice");
  s.string("file", "", {}, "any string");
  s.length("delta", "pi/50", "a length").above(0);
  s.numbers("omega", {0.1, 0.22}, "frequencies").non_empty();
  s.integers("orders", {8, 10}, "orders").at_least(1);
  s.strings("names", {"a"}, "names");
  s.computed("times", KeyType::NumberList, "[demo.t_end]", "output times");
  s.table("pump", "pump dynamics");
  s.number("pump.Ap", -1.0, "pole").below(0);
  s.integer("pairs", 4, "panel pairs").at_least(1);
  s.per_channel("weights.q3", {2.0}, "demo.pairs", "per-pair weight").above(0);
  s.per_channel("weights.q1", {1.0, 2.0, 3.0, 4.0}, "demo.pairs", "per-pair weight, vector default").above(0);
  s.table_array("panel", "extra panels");
  s.length("panel.x0", "0", "panel position");
  s.number("panel.gain", 1.0, "panel gain").at_least(0);
  return s;
}

io::Schema schema_with(Section s) {
  io::Schema sc;
  sc.add(std::move(s));
  return sc;
}

}  // namespace

TEST(SchemaReader, DefaultsComeFromTheSchemaAndAreRecorded) {
  const Section s = demo();
  Config c = Config::from_string("", "t.toml");
  SectionReader r(c, s);
  EXPECT_EQ(r.number("re"), 1e4);
  EXPECT_EQ(r.integer("order"), 40);
  EXPECT_TRUE(r.flag("enabled"));
  EXPECT_EQ(r.string("kind"), "pair");
  EXPECT_EQ(r.number("delta"), M_PI / 50);  // exactly the value of "pi/50"
  EXPECT_EQ(r.numbers("omega"), (std::vector<double>{0.1, 0.22}));
  EXPECT_EQ(r.integers("orders"), (std::vector<int>{8, 10}));
  EXPECT_EQ(r.strings("names"), (std::vector<std::string>{"a"}));
  EXPECT_EQ(r.numbers("times", {7.0}), (std::vector<double>{7.0}));
  EXPECT_EQ(r.number("pump.Ap"), -1.0);
  EXPECT_EQ(r.per_channel("weights.q3", 3), (std::vector<double>{2.0, 2.0, 2.0}));
  EXPECT_EQ(r.per_channel("weights.q1", 4), (std::vector<double>{1.0, 2.0, 3.0, 4.0}));
  EXPECT_EQ(r.count("panel"), 0);
  const std::string resolved = c.resolved_toml();
  for (const char* k : {"re = 10000", "order = 40", "kind = 'pair'", "Ap = -1", "times = [ 7"})
    EXPECT_NE(resolved.find(k), std::string::npos) << k << " not in\n" << resolved;
}

TEST(SchemaReader, ValuesFromTheFileAndTheirChecks) {
  const Section s = demo();
  Config c = Config::from_string(
      "[demo]\nre = 5000\norder = 12\nkind = \"single\"\ndelta = \"2.3*pi\"\nomega = [1, 2.5]\n"
      "weights.q3 = [1.0, 2.0, 3.0]\n[[demo.panel]]\nx0 = \"-80pi\"\n[[demo.panel]]\nx0 = 3.5\ngain = 2\n",
      "t.toml");
  SectionReader r(c, s);
  EXPECT_EQ(r.number("re"), 5000.0);
  EXPECT_EQ(r.integer("order"), 12);
  EXPECT_EQ(r.string("kind"), "single");
  EXPECT_EQ(r.number("delta"), 2.3 * M_PI);
  EXPECT_EQ(r.numbers("omega"), (std::vector<double>{1.0, 2.5}));
  EXPECT_EQ(r.per_channel("weights.q3", 3), (std::vector<double>{1.0, 2.0, 3.0}));
  ASSERT_EQ(r.count("panel"), 2);
  EXPECT_EQ(r.number("panel[0].x0"), -80 * M_PI);
  EXPECT_EQ(r.number("panel[0].gain"), 1.0);  // the declared default in an entry without it
  EXPECT_EQ(r.number("panel[1].x0"), 3.5);
  EXPECT_EQ(r.number("panel[1].gain"), 2.0);
}

TEST(SchemaReader, EachKindOfBadValueNamesTheKeyAndTheReason) {
  const Section s = demo();
  auto msg = [&](const std::string& toml, auto&& read) {
    Config c = Config::from_string(toml, "t.toml");
    SectionReader r(c, s);
    return error_of([&] { read(r); });
  };
  EXPECT_EQ(msg("[demo]\nre = 0", [](SectionReader& r) { r.number("re"); }), "demo.re: must be > 0, got 0");
  EXPECT_EQ(msg("[demo]\nre = nan", [](SectionReader& r) { r.number("re"); }), "demo.re: must be a finite number, got nan");
  EXPECT_EQ(msg("[demo]\nre = \"high\"", [](SectionReader& r) { r.number("re"); }),
            "demo.re: expected a number, got a string");
  EXPECT_EQ(msg("[demo]\norder = 3", [](SectionReader& r) { r.integer("order"); }),
            "demo.order: must be in [4, 400], got 3");
  EXPECT_EQ(msg("[demo]\norder = 40.0", [](SectionReader& r) { r.integer("order"); }),
            "demo.order: expected an integer, got a number");
  EXPECT_EQ(msg("[demo]\nkind = \"triple\"", [](SectionReader& r) { r.string("kind"); }),
            "demo.kind: must be \"pair\" or \"single\", got \"triple\"");
  EXPECT_EQ(msg("[demo]\nenabled = 1", [](SectionReader& r) { r.flag("enabled"); }),
            "demo.enabled: expected a boolean (true/false), got an integer");
  EXPECT_EQ(msg("[demo]\ndelta = \"pi/zero\"", [](SectionReader& r) { r.number("delta"); }),
            "demo.delta: cannot read 'pi/zero' as a number (forms: 0.5, \"pi/50\", \"2.3pi\")");
  EXPECT_EQ(msg("[demo]\ndelta = \"-pi\"", [](SectionReader& r) { r.number("delta"); }),
            "demo.delta: must be > 0, got -3.141592653589793");
  EXPECT_EQ(msg("[demo]\nomega = []", [](SectionReader& r) { r.numbers("omega"); }), "demo.omega: the list is empty");
  EXPECT_EQ(msg("[demo]\nomega = [1, \"x\"]", [](SectionReader& r) { r.numbers("omega"); }),
            "demo.omega[1]: expected a number, got a string");
  EXPECT_EQ(msg("[demo]\norders = [8, 0]", [](SectionReader& r) { r.integers("orders"); }),
            "demo.orders[1]: must be >= 1, got 0");
  EXPECT_EQ(msg("[demo]\norders = [8, 9.5]", [](SectionReader& r) { r.integers("orders"); }),
            "demo.orders[1]: expected an integer, got a number");
  EXPECT_EQ(msg("[demo]\norder = 9999999999", [](SectionReader& r) { r.integer("order"); }),
            "demo.order: must be in [4, 400], got 9999999999");
  EXPECT_EQ(msg("[demo.pump]\nAp = 0.5", [](SectionReader& r) { r.number("pump.Ap"); }),
            "demo.pump.Ap: must be < 0, got 0.5");
  EXPECT_EQ(msg("[demo]\nweights.q3 = [1.0, 2.0]", [](SectionReader& r) { r.per_channel("weights.q3", 3); }),
            "demo.weights.q3: expected one number or 3 (one per channel: demo.pairs = 3), got 2 entries");
  EXPECT_EQ(msg("[demo]\nweights.q3 = -1", [](SectionReader& r) { r.per_channel("weights.q3", 3); }),
            "demo.weights.q3[0]: must be > 0, got -1");
  EXPECT_EQ(msg("[demo]\nweights.q3 = \"x\"", [](SectionReader& r) { r.per_channel("weights.q3", 3); }),
            "demo.weights.q3: expected a number or an array of numbers, got a string");
  // a vector default that does not fit the channel count is the user's to fix, named
  EXPECT_EQ(msg("", [](SectionReader& r) { r.per_channel("weights.q1", 3); }),
            "demo.weights.q1: expected one number or 3 (one per channel: demo.pairs = 3), got 4 entries");
}

TEST(SchemaReader, ProgrammingErrorsAreLogicErrors) {
  const Section s = demo();
  Config c = Config::from_string("", "t.toml");
  SectionReader r(c, s);
  EXPECT_THROW(r.number("undeclared"), std::logic_error);
  EXPECT_THROW(r.integer("re"), std::logic_error);        // declared as a number
  EXPECT_THROW(r.numbers("times"), std::logic_error);     // computed default: the reader must pass it
  EXPECT_THROW(r.count("pump"), std::logic_error);        // a table, not an array of tables
  Section bad("x", "");
  bad.number("a", 1, "");
  EXPECT_THROW(bad.number("a", 2, ""), std::logic_error);  // declared twice
  EXPECT_THROW(bad.number("a.b", 2, ""), std::logic_error);  // a is a key, not a table
  EXPECT_THROW(bad.length("l", "pi/", ""), std::logic_error);  // a default that is no length
}

TEST(SchemaValidate, WholeFileCheckedWithOneMessageNamingTheCulprit) {
  const io::Schema sc = schema_with(demo());
  auto msg = [&](const std::string& toml) {
    return error_of([&] { sc.validate(Config::from_string(toml, "t.toml")); });
  };
  EXPECT_EQ(msg("[demo]\nre = 5000\n[[demo.panel]]\nx0 = 1\n"), "");
  EXPECT_EQ(msg("[demo]\nrey = 5000"), "t.toml: unknown key 'demo.rey' (did you mean 'demo.re'?)");
  EXPECT_EQ(msg("[demoo]\nre = 5000"), "t.toml: unknown section or key 'demoo' (did you mean 'demo'?)");
  EXPECT_EQ(msg("[demo.pumpp]\nAp = -2"), "t.toml: unknown key 'demo.pumpp' (did you mean 'demo.pump'?)");
  EXPECT_EQ(msg("[demo.pumpp]\n"), "t.toml: unknown key 'demo.pumpp' (did you mean 'demo.pump'?)");
  EXPECT_EQ(msg("[demo.pump]\nAp = 1"), "demo.pump.Ap: must be < 0, got 1");
  EXPECT_EQ(msg("[demo]\npump = 1"), "demo.pump: expected a table [demo.pump], got an integer");
  EXPECT_EQ(msg("[demo.re]\nx = 1"), "demo.re: expected a number, got a table");
  EXPECT_EQ(msg("[[demo.panel]]\nx0 = 1\n[[demo.panel]]\nxx0 = 2\n"),
            "t.toml: unknown key 'demo.panel[1].xx0' (did you mean 'demo.panel.x0'?)");
  EXPECT_EQ(msg("[[demo.panel]]\ngain = -1\n"), "demo.panel[0].gain: must be >= 0, got -1");
  EXPECT_EQ(msg("[demo]\npanel = 3"), "demo.panel: expected an array of tables ([[demo.panel]]), got an integer");
  EXPECT_EQ(msg("demo = 3"), "demo: expected a table [demo], got an integer");
  EXPECT_EQ(msg("[demo]\nAp = -2"), "t.toml: unknown key 'demo.Ap' (did you mean 'demo.pump.Ap'?)");  // same leaf
  EXPECT_EQ(msg("[demo]\nweights.q3 = [1, 2, 3, 4, 5]"), "");  // the count is the reader's to check
}

TEST(SchemaValidate, CrossKeyChecksRunOnACopy) {
  Section s = demo();
  s.check([](Config& c) {
    static const Section d = demo();
    SectionReader r(c, d);
    if (r.number("re") > 1e6) r.invalid("re", "too large for this demo");
  });
  const io::Schema sc = schema_with(s);
  Config c = Config::from_string("[demo]\nre = 2e6", "t.toml");
  EXPECT_EQ(error_of([&] { sc.validate(c); }), "demo.re: too large for this demo");
  EXPECT_EQ(c.resolved_toml(), "");  // the validation reads a copy
}

TEST(SchemaValidate, AReaderThatReadsAnUndeclaredKeyIsABug) {
  Section s("demo", "");
  s.number("re", 1, "");
  s.check([](Config& c) { c.get("demo.secret", 1.0); });
  const io::Schema sc = schema_with(s);
  EXPECT_THROW(sc.validate(Config::from_string("", "t.toml")), std::logic_error);
}

TEST(SchemaValidate, ReaderCheckedSectionRejectsWhatItsReaderDoesNotRead) {
  io::Schema sc;
  sc.add(demo());
  sc.add(Section::reader_checked("legacy", "a stage not on the schema yet", [](Config& c) {
    c.get("legacy.a", 1.0);
    c.get("legacy.sub.b", 2);
  }));
  auto msg = [&](const std::string& toml) {
    return error_of([&] { sc.validate(Config::from_string(toml, "t.toml")); });
  };
  EXPECT_EQ(msg("[legacy]\na = 3.0\n[legacy.sub]\nb = 4"), "");
  EXPECT_EQ(msg("[legacy]\naa = 3.0"), "t.toml: unknown key 'legacy.aa' (did you mean 'legacy.a'?)");
  EXPECT_EQ(msg("[legacy.sub]\nb = 4.5"), "legacy.sub.b: expected an integer, got a number");
  // a typo in the legacy section fails a file that another stage reads too
  EXPECT_EQ(msg("[demo]\nre = 1\n[legacy.sub]\nbb = 4"), "t.toml: unknown key 'legacy.sub.bb' (did you mean 'legacy.sub.b'?)");
}

TEST(SchemaDefaults, TheDefaultFileValidatesAndReadsBackTheDefaults) {
  io::Schema sc;
  sc.add(demo());
  sc.add(Section::reader_checked("legacy", "old", [](Config& c) { c.get("legacy.a", 1.5); }));
  const std::string text = sc.defaults_toml();
  std::printf("%s\n", text.c_str());
  Config c = Config::from_string(text, "defaults.toml");
  EXPECT_NO_THROW(sc.validate(c));
  SectionReader r(c, *sc.section("demo"));
  EXPECT_EQ(r.number("re"), 1e4);
  EXPECT_EQ(r.number("delta"), M_PI / 50);
  EXPECT_EQ(r.integers("orders"), (std::vector<int>{8, 10}));
  EXPECT_EQ(r.per_channel("weights.q1", 4), (std::vector<double>{1.0, 2.0, 3.0, 4.0}));
  EXPECT_EQ(r.count("panel"), 0);  // arrays of tables: commented out
  EXPECT_TRUE(c.has("demo.pump.Ap"));
  EXPECT_FALSE(c.has("demo.times"));  // computed defaults: commented out
  EXPECT_EQ(c.get("legacy.a", 0.0), 1.5);
  // every declared key and its doc appear
  for (const auto& k : sc.section("demo")->keys()) {
    const std::string leaf = k.name.substr(k.name.find_last_of('.') + 1);
    EXPECT_NE(text.find(leaf), std::string::npos) << k.name;
    EXPECT_NE(text.find(k.doc), std::string::npos) << k.name;
  }
  ASSERT_NE(sc.find("demo.pump.Ap"), nullptr);
  EXPECT_EQ(sc.find("demo.pump.Ap")->type, KeyType::Number);
  EXPECT_NE(sc.find("demo.panel[3].x0"), nullptr);
  EXPECT_EQ(sc.find("demo.nothing"), nullptr);
  EXPECT_EQ(sc.find("legacy.a"), nullptr);
  EXPECT_EQ(sc.find("demo"), nullptr);
  const std::string help = sc.help({"demo"});
  EXPECT_NE(help.find("demo.re = 10000.0  [number > 0]  Reynolds number"), std::string::npos) << help;
  EXPECT_NE(help.find("demo.order = 40  [integer in [4, 400]]"), std::string::npos) << help;
}

TEST(SchemaReader, AutoOrOneValueOrOnePerChannel) {
  Section s("demo", "");
  s.integer("pairs", 3, "panel pairs").at_least(1);
  s.auto_per_channel("penalty", {}, "demo.pairs", "\"auto\" or per-pair penalties").above(0);
  s.auto_per_channel_integers("orders", {8, 10, 12}, "demo.pairs", "orders, or \"auto\"").at_least(1);
  auto read = [&](const std::string& toml, std::size_t n, auto&& f) {
    Config c = Config::from_string(toml, "t.toml");
    SectionReader r(c, s);
    return f(r, n);
  };
  auto penalty = [](SectionReader& r, std::size_t n) { return r.auto_per_channel("penalty", n); };
  auto orders = [](SectionReader& r, std::size_t n) { return r.auto_per_channel_integers("orders", n); };
  // the declared defaults: "auto" and a vector
  EXPECT_EQ(read("", 3, penalty), std::nullopt);
  EXPECT_EQ(read("", 3, orders), (std::vector<int>{8, 10, 12}));
  // "auto", one value for every channel, one per channel
  EXPECT_EQ(read("[demo]\npenalty = \"auto\"", 3, penalty), std::nullopt);
  EXPECT_EQ(read("[demo]\npenalty = 2", 3, penalty), (std::vector<double>{2.0, 2.0, 2.0}));
  EXPECT_EQ(read("[demo]\npenalty = [1, 2.5]", 2, penalty), (std::vector<double>{1.0, 2.5}));
  EXPECT_EQ(read("[demo]\norders = \"auto\"", 3, orders), std::nullopt);
  EXPECT_EQ(read("[demo]\norders = 10", 5, orders), std::vector<int>(5, 10));
  EXPECT_EQ(read("[demo]\norders = [6, 7]", 2, orders), (std::vector<int>{6, 7}));
  // a default the reader computes replaces the declared one for an absent key only
  {
    Config c = Config::from_string("", "t.toml");
    SectionReader r(c, s);
    EXPECT_EQ(r.auto_per_channel_integers("orders", 2, std::nullopt), std::nullopt);
    EXPECT_NE(c.resolved_toml().find("orders = 'auto'"), std::string::npos) << c.resolved_toml();
    Config c2 = Config::from_string("[demo]\norders = 4", "t.toml");
    SectionReader r2(c2, s);
    EXPECT_EQ(r2.auto_per_channel_integers("orders", 2, std::nullopt), (std::vector<int>{4, 4}));
  }
  // the value used is recorded as written
  {
    Config c = Config::from_string("[demo]\npenalty = 2", "t.toml");
    SectionReader r(c, s);
    r.auto_per_channel("penalty", 3);
    r.auto_per_channel_integers("orders", 3);
    EXPECT_NE(c.resolved_toml().find("penalty = 2"), std::string::npos) << c.resolved_toml();
    EXPECT_NE(c.resolved_toml().find("orders = [ 8, 10, 12 ]"), std::string::npos) << c.resolved_toml();
  }
  // bad values name the key and what is expected
  auto msg = [&](const std::string& toml, std::size_t n, auto&& f) { return error_of([&] { read(toml, n, f); }); };
  EXPECT_EQ(msg("[demo]\npenalty = \"automatic\"", 3, penalty),
            "demo.penalty: expected \"auto\", a number or an array of numbers, got \"automatic\"");
  EXPECT_EQ(msg("[demo]\npenalty = true", 3, penalty),
            "demo.penalty: expected \"auto\", a number or an array of numbers, got a boolean");
  EXPECT_EQ(msg("[demo]\npenalty = [1, 2]", 3, penalty),
            "demo.penalty: expected \"auto\", one number or 3 (one per channel: demo.pairs = 3), got 2 entries");
  EXPECT_EQ(msg("[demo]\npenalty = -1", 3, penalty), "demo.penalty: must be > 0, got -1");
  EXPECT_EQ(msg("[demo]\npenalty = [1, 0]", 2, penalty), "demo.penalty[1]: must be > 0, got 0");
  EXPECT_EQ(msg("[demo]\npenalty = []", 2, penalty), "demo.penalty: the list is empty");
  EXPECT_EQ(msg("[demo]\norders = 10.0", 3, orders),
            "demo.orders: expected \"auto\", an integer or an array of integers, got a number");
  EXPECT_EQ(msg("[demo]\norders = [8, 9.5]", 2, orders), "demo.orders[1]: expected an integer, got a number");
  EXPECT_EQ(msg("[demo]\norders = 0", 3, orders), "demo.orders: must be >= 1, got 0");
  EXPECT_EQ(msg("[demo]\norders = [8, 10]", 3, orders),
            "demo.orders: expected \"auto\", one integer or 3 (one per channel: demo.pairs = 3), got 2 entries");
  EXPECT_EQ(msg("", 2, orders),  // a vector default that does not fit the channel count
            "demo.orders: expected \"auto\", one integer or 2 (one per channel: demo.pairs = 2), got 3 entries");
  EXPECT_THROW(read("", 3, [](SectionReader& r, std::size_t n) { return r.per_channel("penalty", n); }),
               std::logic_error);  // declared as "auto" or numbers
  // the validation checks the value (the count is the reader's), the default file holds it
  io::Schema sc = schema_with(s);
  auto vmsg = [&](const std::string& toml) { return error_of([&] { sc.validate(Config::from_string(toml, "t.toml")); }); };
  EXPECT_EQ(vmsg("[demo]\npenalty = \"auto\"\norders = [1, 2, 3, 4]"), "");
  EXPECT_EQ(vmsg("[demo]\npenalty = \"none\""),
            "demo.penalty: expected \"auto\", a number or an array of numbers, got \"none\"");
  EXPECT_EQ(vmsg("[demo]\norders = [0]"), "demo.orders[0]: must be >= 1, got 0");
  const std::string text = sc.defaults_toml();
  EXPECT_NE(text.find("penalty = \"auto\""), std::string::npos) << text;
  EXPECT_NE(text.find("orders = [8, 10, 12]"), std::string::npos) << text;
  EXPECT_NE(text.find("\"auto\", one number or one per demo.pairs, each > 0"), std::string::npos) << text;
  EXPECT_NO_THROW(sc.validate(Config::from_string(text, "defaults.toml")));
  const std::string help = sc.help({"demo"});
  EXPECT_NE(help.find("demo.orders = [8, 10, 12]  [\"auto\", one integer or one per demo.pairs, each >= 1]"),
            std::string::npos)
      << help;
}

// An open table ([study.grid]): any keys and values inside, checked only to be a table; written
// to the default file and --help with its doc.
TEST(SchemaValidate, OpenTableHoldsAnyKeys) {
  Section s("demo", "");
  s.number("re", 1, "");
  s.open_table("grid", "the axes, interpreted by the reader");
  EXPECT_THROW(s.number("grid.x", 1, ""), std::logic_error);  // its keys are not declared
  const io::Schema sc = schema_with(s);
  auto msg = [&](const std::string& toml) {
    return error_of([&] { sc.validate(Config::from_string(toml, "t.toml")); });
  };
  EXPECT_EQ(msg("[demo.grid]\n\"channel.re\" = [1.0, 2.0]\nlinked = [{a = 1}, {a = 2}]\n[demo.grid.sub]\nx = \"y\"\n"), "");
  EXPECT_EQ(msg("[demo]\ngrid = 3"), "demo.grid: expected a table [demo.grid], got an integer");
  EXPECT_EQ(msg("[demo]\ngrd = {}"), "t.toml: unknown key 'demo.grd' (did you mean 'demo.grid'?)");
  const std::string text = sc.defaults_toml();
  EXPECT_NE(text.find("[demo.grid]"), std::string::npos) << text;
  EXPECT_NE(text.find("the axes, interpreted by the reader (empty by default)"), std::string::npos) << text;
  EXPECT_NO_THROW(sc.validate(Config::from_string(text, "defaults.toml")));
  EXPECT_NE(sc.help({"demo"}).find("[demo.grid]  [table of any keys]  the axes"), std::string::npos) << sc.help({"demo"});
}

// Section::validate: one section of a file, the others not looked at.
TEST(SchemaValidate, OneSectionAlone) {
  Section s = demo();
  s.check([](Config& c) {
    static const Section d = demo();
    SectionReader r(c, d);
    if (r.number("re") > 1e6) r.invalid("re", "too large for this demo");
  });
  auto msg = [&](const std::string& toml) { return error_of([&] { s.validate(Config::from_string(toml, "t.toml")); }); };
  EXPECT_EQ(msg("[demo]\nre = 5000\n[other]\nanything = 1\n"), "");
  EXPECT_EQ(msg("[other]\nanything = 1\n"), "");
  EXPECT_EQ(msg("[demo]\nrey = 5000\n"), "t.toml: unknown key 'demo.rey' (did you mean 'demo.re'?)");
  EXPECT_EQ(msg("[demo]\nenabled = 3\n"), "demo.enabled: expected a boolean (true/false), got an integer");
  EXPECT_EQ(msg("[demo]\norder = 2\n"), "demo.order: must be in [4, 400], got 2");
  EXPECT_EQ(msg("[demo]\nre = 2e6\n"), "demo.re: too large for this demo");
  EXPECT_EQ(msg("demo = 1\n"), "demo: expected a table [demo], got an integer");
}
