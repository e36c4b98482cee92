// io::Config: TOML parsing with line/column in errors, --set overrides (TOML values, bare
// words, indexed keys), the pi-length grammar, the legacy reads with check_unknown, and the
// resolved configuration. Deterministic.
#include <gtest/gtest.h>

#include "error_of.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>

#include "hinflow/io/config.hpp"

using namespace hinflow;
using io::Config;

TEST(Config, SyntaxErrorsNameFileLineAndColumn) {
  const std::string m = error_of([] { Config::from_string("[a]\nx = 1\ny = = 2\n", "f.toml"); });
  EXPECT_EQ(m.rfind("f.toml:3:", 0), 0u) << m;
  EXPECT_NE(m.find("TOML syntax error"), std::string::npos) << m;
  EXPECT_EQ(error_of([] { Config::from_file("/nonexistent/x.toml"); }),
            "cannot read configuration file '/nonexistent/x.toml'");
}

TEST(Config, FromFileReadsWhatWasWritten) {
  const auto p = std::filesystem::temp_directory_path() / "hinflow_test_config.toml";
  std::ofstream(p) << "[a]\nx = 2.5\n";
  Config c = Config::from_file(p.string());
  EXPECT_EQ(c.get("a.x", 0.0), 2.5);
  EXPECT_EQ(c.source(), p.string());
  std::filesystem::remove(p);
}

TEST(Config, SetParsesTomlValuesAndBareWords) {
  Config c = Config::from_string("[a]\nx = 1\n", "f.toml");
  c.set("a.x=2.5");
  c.set("a.list=[1, 2, 3]");
  c.set("a.word=hello");       // not TOML: taken as a string
  c.set("a.quoted=\"pi/50\"");
  c.set(" a.flag = true");     // spaces around the key are trimmed
  c.set("b.c.d=4");            // creates tables
  c.set("arr[1].v=5");         // creates an array of tables
  EXPECT_EQ(c.get("a.x", 0.0), 2.5);
  EXPECT_EQ(c.get("a.list", std::vector<double>{}), (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(c.get("a.word", std::string()), "hello");
  EXPECT_EQ(c.get_pi("a.quoted", 0.0), M_PI / 50);
  EXPECT_TRUE(c.get("a.flag", false));
  EXPECT_EQ(c.get("b.c.d", 0), 4);
  EXPECT_EQ(c.table_array_size("arr"), 2);
  EXPECT_EQ(c.get("arr[1].v", 0), 5);
}

TEST(Config, MalformedAssignmentsAreInputErrors) {
  Config c = Config::from_string("a = [1, 2]\n", "f.toml");
  EXPECT_EQ(error_of([&] { c.set("novalue"); }), "--set 'novalue': expected key=value");
  EXPECT_EQ(error_of([&] { c.set("=3"); }), "--set '=3': expected key=value");
  EXPECT_EQ(error_of([&] { c.set("x..y=3"); }), "malformed key 'x..y'");
  EXPECT_EQ(error_of([&] { c.set("x[]=3"); }), "malformed key 'x[]'");
  EXPECT_EQ(error_of([&] { c.set("x[a].b=3"); }), "malformed key 'x[a].b'");
  EXPECT_EQ(error_of([&] { c.set("x[-1].b=3"); }), "malformed key 'x[-1].b'");
  EXPECT_EQ(error_of([&] { c.set("x[99999].b=3"); }), "malformed key 'x[99999].b'");
  EXPECT_EQ(error_of([&] { c.set("x[0]=3"); }), "cannot assign to array element 'x[0]'");
  EXPECT_EQ(error_of([&] { c.set("a[0].b=3"); }), "'a[0].b': a[0] is not a table");
}

TEST(Config, TypedReadsNameTheKey) {
  Config c = Config::from_string("[a]\ns = \"x\"\nbig = 3000000000\nl = [1, \"two\"]\ni = [1, 2.0]\n", "f.toml");
  EXPECT_EQ(error_of([&] { c.get("a.s", 1.0); }), "a.s: expected a number, got a string");
  EXPECT_EQ(error_of([&] { c.get("a.s", 1); }), "a.s: expected an integer, got a string");
  EXPECT_EQ(error_of([&] { c.get("a.s", true); }), "a.s: expected a boolean (true/false), got a string");
  EXPECT_EQ(error_of([&] { c.get("a.big", 1); }), "a.big: the integer 3000000000 is too large");
  EXPECT_EQ(c.get_integer("a.big", 0), 3000000000LL);
  EXPECT_EQ(error_of([&] { c.get("a.l", std::vector<double>{}); }), "a.l[1]: expected a number, got a string");
  EXPECT_EQ(error_of([&] { c.get_integers("a.i", {}); }), "a.i[1]: expected an integer, got a number");
  EXPECT_EQ(error_of([&] { c.get_ints("a.i", {}, 2); }), "a.i: entries must be integers >= 2");
}

TEST(Config, PiExpressions) {
  using io::parse_pi_expression;
  EXPECT_EQ(*parse_pi_expression("pi/50"), M_PI / 50);
  EXPECT_EQ(*parse_pi_expression("100pi"), 100 * M_PI);
  EXPECT_EQ(*parse_pi_expression("2.3*pi"), 2.3 * M_PI);
  EXPECT_EQ(*parse_pi_expression(" 9 * pi "), 9 * M_PI);
  EXPECT_EQ(*parse_pi_expression("-80pi"), -80 * M_PI);
  EXPECT_EQ(*parse_pi_expression("pi"), M_PI);
  EXPECT_EQ(*parse_pi_expression("-pi/2"), -M_PI / 2);
  EXPECT_EQ(*parse_pi_expression("0.5"), 0.5);
  EXPECT_EQ(*parse_pi_expression("1e-3"), 1e-3);
  for (const char* bad : {"", "pi/0", "pi/", "2pi3", "pix", "pipi", "nan", "inf", "-inf", "1e999", "1e999pi",
                          "pi/1e-320", "0x10", "abc", "3 4", "*pi", "2**pi"})
    EXPECT_FALSE(parse_pi_expression(bad).has_value()) << "'" << bad << "'";
}

TEST(Config, LegacyCheckUnknownSuggests) {
  Config c = Config::from_string("[a]\nx = 1\nxy = 2\n[b]\nz = 1\n", "f.toml");
  c.get("a.x", 0);
  EXPECT_EQ(error_of([&] { c.check_unknown({"a"}, {"a", "b"}); }), "f.toml: unknown key 'a.xy' (did you mean 'a.x'?)");
  c.get("a.xy", 0);
  EXPECT_EQ(error_of([&] { c.check_unknown({"a"}, {"a", "b"}); }), "");  // b is not checked
  EXPECT_EQ(error_of([&] { c.check_unknown({"a"}, {"a"}); }), "f.toml: unknown section or key 'b' (did you mean 'a'?)");
}

TEST(Config, ResolvedConfigurationHasEveryReadValue) {
  Config c = Config::from_string("[a]\nx = 2\n", "f.toml");
  c.get("a.x", 0.0);
  c.get("a.d", 7);
  c.get_pi("a.l", 0.0);
  c.set("a.p=\"pi/2\"");
  c.get_pi("a.p", 0.0);
  Config back = Config::from_string(c.resolved_toml(), "resolved");
  EXPECT_EQ(back.get("a.x", 0.0), 2.0);
  EXPECT_EQ(back.get("a.d", 0), 7);
  EXPECT_EQ(back.get_pi("a.p", 0.0), M_PI / 2);  // kept as written
  EXPECT_EQ(back.get("a.l", 1.0), 0.0);
}

TEST(Config, EditDistance) {
  EXPECT_EQ(io::edit_distance("kitten", "sitting"), 3);
  EXPECT_EQ(io::edit_distance("", "abc"), 3);
  EXPECT_EQ(io::edit_distance("channel.re", "channel.re"), 0);
  EXPECT_EQ(io::edit_distance("channel.rey", "channel.re"), 1);
  EXPECT_EQ(io::strip_indices("a.panel[12].x0"), "a.panel.x0");
}

// The one "did you mean" rule (every message that suggests a name uses it).
TEST(Config, ClosestNameWithinTheDistanceLimit) {
  const std::vector<std::string> keys{"study.base", "study.warm_start", "study.chain_length", "study.check",
                                      "study.check.enabled"};
  EXPECT_EQ(io::kSuggestDistance, 3);
  EXPECT_EQ(io::closest_name("study.chain_lenght", keys), "study.chain_length");  // 2 edits
  EXPECT_EQ(io::closest_name("study.chek", keys), "study.check");                 // 1 edit
  EXPECT_EQ(io::closest_name("study.basexyz", keys), "study.base");               // 3 edits: at the limit
  EXPECT_EQ(io::closest_name("study.basewxyz", keys), "");                        // 4 edits: beyond it
  EXPECT_NE(io::closest_name("study.check", keys), "study.check") << "never the name itself";
  EXPECT_EQ(io::closest_name("xyz", {}), "");
  // ties go to the earlier candidate
  EXPECT_EQ(io::closest_name("a.c", {"a.b", "a.d"}), "a.b");
  EXPECT_EQ(io::closest_name("a.c", {"a.d", "a.b"}), "a.d");
  // the same last component wins over the edit distance: a key put into the wrong table
  EXPECT_EQ(io::closest_name("channel.omega", {"channel.re", "freqresp.omega"}), "freqresp.omega");
  EXPECT_EQ(io::closest_name("re", {"design.pairs", "channel.re"}), "channel.re");
  EXPECT_EQ(io::did_you_mean("a.xy", {"a.x"}), " (did you mean 'a.x'?)");
  EXPECT_EQ(io::did_you_mean("a.xy", {"b.qqqq"}), "");
}

TEST(Config, ParseAssignmentAsSetReadsIt) {
  const auto a = io::parse_assignment(" study.grid.channel.re = [8000, 9000]");
  EXPECT_EQ(a.key, "study.grid.channel.re");
  ASSERT_TRUE(a.value.node().is_array());
  EXPECT_EQ(a.value.node().as_array()->size(), 2u);
  EXPECT_EQ(*io::parse_assignment("a.word=hello").value.node().value<std::string>(), "hello");  // a bare word
  EXPECT_EQ(*io::parse_value("\"pi/50\"").node().value<std::string>(), "pi/50");
  EXPECT_EQ(error_of([] { io::parse_assignment("=3"); }), "--set '=3': expected key=value");
  EXPECT_EQ(error_of([] { io::parse_assignment("a.x"); }), "--set 'a.x': expected key=value");
}
