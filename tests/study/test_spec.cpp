// The study file: grid order and expansion, linked axes, --set, the plan of a point, and one
// clear message for each kind of bad input. Independent references: the point's configuration
// read back by the stages' own readers, and the resolved study configuration read back as a
// study file (it must give the same points).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "hinflow/io/error.hpp"
#include "hinflow/study/study.hpp"

using namespace hinflow;
namespace fs = std::filesystem;

namespace {

const std::vector<std::string> kSections{"channel", "freqresp", "stability", "design", "cfd", "report", "paper"};

std::string write_file(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / ("hinflow_test_spec_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p) << text;
  return p.string();
}

// The message of the InputError that reading the study throws ("" if none).
std::string error_of(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    study::read_study_spec(write_file("bad.toml", text), sets, kSections);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const char* kTwoAxes = R"(
[study]
[study.grid]
"design.pairs" = [4, 3]
"channel.re" = [9000.0, 10000.0, 11000.0]
[design]
sensor_spacing = "2pi"
)";

}  // namespace

TEST(StudySpec, AxesInFileOrderLastFastest) {
  auto spec = study::read_study_spec(write_file("two.toml", kTwoAxes), {}, kSections);
  ASSERT_EQ(spec.axes.size(), 2u);
  EXPECT_EQ(spec.axes[0].name, "design.pairs");  // file order, not alphabetical
  EXPECT_EQ(spec.axes[1].name, "channel.re");
  ASSERT_EQ(study::grid_size(spec), 6);
  // id = i_pairs * 3 + i_re
  const auto p4 = study::plan_point(spec, 4);
  EXPECT_EQ(p4.name, "p004");
  EXPECT_EQ(p4.parameters["design.pairs"].get<int>(), 3);
  EXPECT_EQ(p4.parameters["channel.re"].get<double>(), 10000.0);
  // The plan reads the point's configuration as the design does: pairs = 3 with the default
  // 4-entry q3 is invalid in this revision of the design stage, pairs = 4 is valid.
  const auto p1 = study::plan_point(spec, 1);
  ASSERT_TRUE(p1.valid) << p1.error;
  EXPECT_EQ(p1.channel.re, 10000.0);
  EXPECT_EQ(p1.design.pairs, 4);
  EXPECT_NEAR(p1.design.sensor_spacing, 2 * M_PI, 1e-15);
  // Its resolved configuration holds the point's values (and the defaults).
  io::Config back = io::Config::from_string(p1.resolved_toml);
  EXPECT_EQ(back.get("channel.re", 0.0), 10000.0);
  EXPECT_EQ(back.get("design.pairs", 0), 4);
  EXPECT_EQ(back.get("channel.chebyshev_order", 0), 40);
  if (!p4.valid) {  // today: the weight vector's length names the key
    EXPECT_NE(p4.error.find("design.weights.control_penalty"), std::string::npos) << p4.error;
  }
}

TEST(StudySpec, KeysReadOnlyWhenGivenCanBeVaried) {
  // freqresp.omega is read only when present (absent: the paper's 320 frequencies)
  const char* text = R"(
[study]
[study.grid]
"freqresp.omega" = [[0.1, 0.2, 0.3], [0.15, 0.22]]
)";
  auto spec = study::read_study_spec(write_file("omega.toml", text), {}, kSections);
  ASSERT_EQ(study::grid_size(spec), 2);
  const auto p = study::plan_point(spec, 1);
  ASSERT_TRUE(p.valid) << p.error;
  EXPECT_EQ(p.job.omega, (std::vector<double>{0.15, 0.22}));
}

TEST(StudySpec, LinkedAxisSetsKeysTogether) {
  const char* text = R"(
[study]
[study.grid]
pairs = [{ "design.pairs" = 3, "design.weights.control_penalty" = [1.0, 2.0, 3.0] },
         { design.pairs = 4, design.weights.control_penalty = [1.0, 2.0, 3.0, 4.0] }]
)";
  auto spec = study::read_study_spec(write_file("linked.toml", text), {}, kSections);
  ASSERT_EQ(spec.axes.size(), 1u);
  EXPECT_EQ(spec.axes[0].keys, (std::vector<std::string>{"design.pairs", "design.weights.control_penalty"}));
  for (int id : {0, 1}) {
    const auto p = study::plan_point(spec, id);
    ASSERT_TRUE(p.valid) << p.error;
    EXPECT_EQ(p.design.pairs, 3 + id);
    EXPECT_EQ(p.design.control_penalty.size(), static_cast<std::size_t>(3 + id));
    EXPECT_EQ(p.design.control_penalty.back(), 3.0 + id);
  }
}

TEST(StudySpec, SetOverridesGridStudyAndBase) {
  auto spec = study::read_study_spec(write_file("two.toml", kTwoAxes),
                                     {"study.grid.channel.re=[7000.0]", "study.warm_start=false",
                                      "channel.chebyshev_order=24"},
                                     kSections);
  ASSERT_EQ(spec.axes.size(), 2u);
  EXPECT_EQ(spec.axes[1].name, "channel.re");  // replaced in place
  EXPECT_EQ(study::grid_size(spec), 2);
  EXPECT_FALSE(spec.warm_start);
  const auto p = study::plan_point(spec, 0);
  ASSERT_TRUE(p.valid) << p.error;
  EXPECT_EQ(p.channel.re, 7000.0);
  EXPECT_EQ(p.channel.chebyshev_order, 24);
}

TEST(StudySpec, BaseFileAndInlineTables) {
  write_file("base.toml", "[channel]\nre = 8000.0\nchebyshev_order = 30\n[design]\npairs = 4\n");
  const char* text = R"(
[study]
base = "base.toml"
[study.grid]
"design.gamma_tolerance" = [1e-3]
[channel]
chebyshev_order = 20
)";
  auto spec = study::read_study_spec(write_file("withbase.toml", text), {}, kSections);
  const auto p = study::plan_point(spec, 0);
  ASSERT_TRUE(p.valid) << p.error;
  EXPECT_EQ(p.channel.re, 8000.0);             // from the base file
  EXPECT_EQ(p.channel.chebyshev_order, 20);    // the study file overrides it
  EXPECT_EQ(p.design.gamma_tolerance, 1e-3);   // the grid
}

TEST(StudySpec, CheckDerivesTheNonlinearLayoutFromTheDesign) {
  const char* text = R"(
[study]
[study.grid]
"channel.re" = [9000.0]
[study.check]
enabled = true
pair_x0 = "5pi"
[design]
sensor_spacing = "2.5pi"
[cfd]
length = 60.0
)";
  auto spec = study::read_study_spec(write_file("check.toml", text), {}, kSections);
  const auto p = study::plan_point(spec, 0);
  ASSERT_TRUE(p.valid) << p.error;
  ASSERT_TRUE(p.check);
  EXPECT_EQ(p.controlled.dns.re, 9000.0);
  // eq. (21) layout: upstream sensor first_sensor - upstream_sensor, then 2.3 pi + i 2.5 pi after x0 of pair 1
  ASSERT_EQ(p.controlled.sensor_x.size(), 5u);
  EXPECT_NEAR(p.controlled.sensor_x[0], 5 * M_PI + 2.3 * M_PI - 4 * M_PI, 1e-12);
  EXPECT_NEAR(p.controlled.sensor_x[4], 5 * M_PI + 2.3 * M_PI + 3 * 2.5 * M_PI, 1e-12);
  ASSERT_EQ(p.controlled.actuators.size(), 4u);
  EXPECT_NEAR(p.controlled.actuators[3].x0, 5 * M_PI + 3 * 2 * M_PI, 1e-12);
  EXPECT_NEAR(p.controlled.actuators[0].spacing, M_PI, 1e-15);  // panel pi/2 + gap pi/2, start to start
  EXPECT_EQ(p.controlled.control_file, "controller.mat");
  EXPECT_EQ(p.controlled.sensor_order, (std::vector<int>{0, 1, 2, 3, 4}));
  // The uncontrolled run has the same flow and sensors and no actuators or controller.
  EXPECT_EQ(p.uncontrolled.sensor_x, p.controlled.sensor_x);
  EXPECT_TRUE(p.uncontrolled.actuators.empty());
  EXPECT_EQ(p.uncontrolled.control, cfd::ControlType::None);
  EXPECT_EQ(p.uncontrolled_key.size(), 17u);
}

TEST(StudySpec, ResolvedConfigurationReadsBackToTheSamePoints) {
  const char* text = R"(
[study]
chain_length = 1
[study.grid]
"channel.re" = [9000.0, 10000.0]
pairs = [{ "design.pairs" = 3, "design.weights.control_penalty" = [1.0, 2.0, 3.0] }, { "design.pairs" = 4 }]
)";
  EXPECT_NE(error_of(text).find("same keys"), std::string::npos);  // linked entries must set the same keys
  const char* good = R"(
[study]
chain_length = 1
[study.grid]
"channel.re" = [9000.0, 10000.0]
pairs = [{ "design.pairs" = 3, "design.weights.control_penalty" = [1.0, 2.0, 3.0] },
         { "design.pairs" = 4, "design.weights.control_penalty" = [1.0, 2.0, 3.0, 4.0] }]
)";
  auto spec = study::read_study_spec(write_file("good.toml", good), {}, kSections);
  auto again = study::read_study_spec(write_file("resolved.toml", spec.resolved_toml), {}, kSections);
  ASSERT_EQ(study::grid_size(again), study::grid_size(spec));
  EXPECT_EQ(again.chain_length, 1);
  for (int id = 0; id < study::grid_size(spec); ++id)
    EXPECT_EQ(study::plan_point(again, id).resolved_toml, study::plan_point(spec, id).resolved_toml) << id;
}

TEST(StudySpec, InvalidPointIsRecordedNotThrown) {
  const char* text = R"(
[study]
[study.grid]
"channel.re" = [10000.0, -1.0]
)";
  auto spec = study::read_study_spec(write_file("neg.toml", text), {}, kSections);
  EXPECT_TRUE(study::plan_point(spec, 0).valid);
  const auto p = study::plan_point(spec, 1);
  EXPECT_FALSE(p.valid);
  EXPECT_NE(p.error.find("channel.re"), std::string::npos) << p.error;
}

TEST(StudySpec, BadInputOneClearMessageEach) {
  struct Case {
    std::string text;
    std::vector<std::string> sets;
    std::string expect;  // must occur in the message
  };
  const std::string grid = "[study.grid]\n\"channel.re\" = [1e4]\n";
  const std::vector<Case> cases{
      {"[study]\nchek = 1\n" + grid, {}, "unknown key 'study.chek' (did you mean 'study.check'?)"},
      {"[study]\n[study.check]\nenabeld = true\n" + grid, {}, "'study.check.enabeld' (did you mean 'study.check.enabled'?)"},
      {"[study]\n" + grid + "[design]\npairz = 4\n", {}, "unknown key 'design.pairz' (did you mean 'design.pairs'?)"},
      {"[study]\n[study.grid]\n\"design.pairz\" = [3, 4]\n", {}, "'design.pairz' is not a configuration key of this study (did you mean 'design.pairs'?)"},
      {"[study]\n[study.grid]\n\"channel.re\" = []\n", {}, "study.grid.channel.re: empty list of values"},
      {"[study]\n[study.grid]\n", {}, "the grid is empty"},
      {"[study]\n", {}, "the grid is empty"},
      {"[design]\npairs = 4\n", {}, "no [study] table"},
      {"[study]\n[study.grid]\n\"channel.re\" = 1e4\n", {}, "study.grid.channel.re: expected a list of values"},
      {"[study]\n[study.grid]\n\"cfd.dt\" = [0.1]\n", {}, "cfd keys need study.check.enabled = true"},
      {"[study]\n[study.check]\nenabled = true\n[study.grid]\n\"cfd.sensors.x\" = [[1.0]]\n", {}, "'cfd.sensors.x' is set by the study"},
      {"[study]\n[study.check]\nenabled = true\n" + grid + "[cfd.sensors]\nx = [1.0]\n", {}, "cfd.sensors.x is set by the study"},
      {"[study]\nbase = \"missing.toml\"\n" + grid, {}, "study.base: cannot read base configuration"},
      {"[study]\nchain_length = -1\n" + grid, {}, "study.chain_length: must be >= 0, got -1"},
      {"[study]\n[study.check]\npair_x0 = \"-pi\"\n" + grid, {}, "study.check.pair_x0: must be > 0"},
      {"[study]\n[study.check]\ncontroller_order = 1.5\n" + grid, {}, "study.check.controller_order: expected an integer"},
      {"[study]\ngrid = 3\n", {}, "study.grid: expected a table [study.grid], got an integer"},
      {"[study]\ncheck = true\n" + grid, {}, "study.check: expected a table [study.check], got a boolean"},
      {"study = 3\n", {}, "study: expected a table [study], got an integer"},
      {"[study]\n" + grid, {"study=1"}, "study: expected a table [study], got an integer"},
      {"[study]\n" + grid, {"study.grid"}, "--set 'study.grid': expected key=value"},
      {"[study]\nwarm_start = 3\n" + grid, {}, "study.warm_start: expected a boolean"},
      {"[study]\n" + grid + "[channel]\nre = -5.0\n", {}, "base configuration of the study: channel.re"},
      {"[study]\n[study.grid]\n\"channel.re\" = [1e4]\n\"channel.re \" = [2e4]\n", {}, "is not a configuration key"},
      {"[study\n", {}, "TOML syntax error"},
      {"[study]\n" + grid, {"study.grid.design.pairz=[3]"}, "'design.pairz' is not a configuration key"},
      {"[study]\n" + grid, {"study.grid.channel.re=[]"}, "empty list of values"},
      {"[study]\n[study.grid]\n\"study.warm_start\" = [true]\n", {}, "not [study] options"},
      {"[study]\n[study.grid]\na = [1]\nb = [{\"channel.re\" = 1.0}, 2]\n", {}, "mixes tables and values"},
  };
  for (const auto& c : cases) {
    const std::string msg = error_of(c.text, c.sets);
    EXPECT_NE(msg.find(c.expect), std::string::npos) << "input:\n" << c.text << "\nmessage: " << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;  // one line
  }
  EXPECT_NE(error_of("", {}).find("no [study] table"), std::string::npos);
  try {
    study::read_study_spec("/nonexistent/study.toml", {}, kSections);
    ADD_FAILURE() << "no error for a missing file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot read configuration file '/nonexistent/study.toml'"), std::string::npos);
  }
}

// [study] is read through its schema (study/schema.cpp): unknown keys with the shared "did you
// mean", types and ranges naming the file and the key, --set of study.* keys.
TEST(StudySpec, StudyKeysThroughTheSchema) {
  const std::string grid = "[study.grid]\n\"channel.re\" = [1e4]\n";
  const std::string path = write_file("bad.toml", "");  // the file error_of writes
  EXPECT_EQ(error_of("[study]\nchain_lenght = 2\n" + grid),
            path + ": unknown key 'study.chain_lenght' (did you mean 'study.chain_length'?)");
  EXPECT_EQ(error_of("[study]\n" + grid, {"study.chain_lenght=2"}),
            path + ": unknown key 'study.chain_lenght' (did you mean 'study.chain_length'?)");
  EXPECT_EQ(error_of("[study]\nwarm_start = 3\n" + grid),
            path + ": study.warm_start: expected a boolean (true/false), got an integer");
  EXPECT_EQ(error_of("[study]\n" + grid, {"study.warm_start=3"}),
            path + ": study.warm_start: expected a boolean (true/false), got an integer");
  EXPECT_EQ(error_of("[study]\n" + grid, {"study.chain_length=-2"}), path + ": study.chain_length: must be >= 0, got -2");

  const std::string text = "[study]\n[study.check]\nenabled = false\n" + grid + "[cfd]\nlength = 60.0\n";
  const auto off = study::read_study_spec(write_file("check_off.toml", text), {}, kSections);
  EXPECT_FALSE(off.check.enabled);
  EXPECT_FALSE(study::plan_point(off, 0).check);
  const auto on = study::read_study_spec(write_file("check_on.toml", text),
                                         {"study.check.enabled=true", "study.check.pair_x0=5pi", "study.chain_length=3"},
                                         kSections);
  EXPECT_TRUE(on.check.enabled);
  EXPECT_EQ(on.check.pair_x0, 5 * M_PI);
  EXPECT_EQ(on.chain_length, 3);
  const auto p = study::plan_point(on, 0);
  ASSERT_TRUE(p.valid) << p.error;
  EXPECT_TRUE(p.check);
  EXPECT_NEAR(p.controlled.actuators[0].x0, 5 * M_PI, 1e-12);
  // the resolved [study] holds the options as used, defaults included
  io::Config back = io::Config::from_string(on.resolved_toml);
  EXPECT_TRUE(back.get("study.check.enabled", false));
  EXPECT_EQ(back.get("study.chain_length", 0), 3);
  EXPECT_TRUE(back.get("study.warm_start", false));
  EXPECT_EQ(back.get("study.base", std::string("x")), "");
}
