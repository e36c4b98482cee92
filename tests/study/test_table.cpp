// The study table: study.h5 /table read back through the HDF5 reader (numbers and UTF-8
// strings) and study.csv parsed here (quoted fields, empty = NaN) give the records' values;
// the provenance is in both files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "hinflow/io/h5.hpp"
#include "hinflow/io/version.hpp"
#include "hinflow/study/study.hpp"

using namespace hinflow;
namespace fs = std::filesystem;

namespace {
// RFC 4180 fields of one CSV line.
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> out;
  std::string f;
  bool q = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (q) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') f += '"', ++i;
      else if (c == '"') q = false;
      else f += c;
    } else if (c == '"') q = true;
    else if (c == ',') out.push_back(f), f.clear();
    else f += c;
  }
  out.push_back(f);
  return out;
}
}  // namespace

TEST(StudyTable, Hdf5AndCsvHoldTheRecords) {
  const fs::path dir = fs::temp_directory_path() / ("hinflow_test_table_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "s.toml") << "[study]\n[study.grid]\n\"design.sensor_spacing\" = [\"2pi\", \"2.2pi\"]\n"
                                   "\"channel.re\" = [9000.0]\n";
  auto spec = study::read_study_spec((dir / "s.toml").string(), {}, {"channel", "freqresp", "design"});
  std::vector<io::Json> rec(2);
  rec[0] = {{"id", 0}, {"name", "p000"}, {"parameters", {{"design.sensor_spacing", "2pi"}, {"channel.re", 9000.0}}},
            {"status", "ok"}, {"error", ""}, {"design", {{"gamma", 0.9454}, {"reduction_022", 43.25}, {"closed_loop_stable", true},
            {"reduced_orders", "32 24"}, {"rs_norm", nullptr}}}, {"warm_start", {{"used", false}, {"from", ""}}},
            {"seconds", 12.0}, {"rank", 1}};
  rec[1] = {{"id", 1}, {"name", "p001"}, {"parameters", {{"design.sensor_spacing", "2.2pi"}, {"channel.re", 9000.0}}},
            {"status", "failed"}, {"error", "design: offset 2.33 pi is not on the output grid, \"5 delta\""},
            {"warm_start", {{"used", true}, {"from", "p000"}}}, {"rank", nullptr}};
  study::write_table(dir.string(), spec, rec);

  const auto cols = study::table_columns(spec);
  ASSERT_EQ(cols[2], "design.sensor_spacing");
  ASSERT_EQ(cols[3], "channel.re");
  io::H5Reader r((dir / "study.h5").string());
  EXPECT_EQ(r.read_strings("/table/name"), (std::vector<std::string>{"p000", "p001"}));
  EXPECT_EQ(r.read_strings("/table/design.sensor_spacing"), (std::vector<std::string>{"2pi", "2.2pi"}));
  EXPECT_EQ(r.read("/table/channel.re"), (std::vector<double>{9000.0, 9000.0}));
  EXPECT_EQ(r.read_strings("/table/status"), (std::vector<std::string>{"ok", "failed"}));
  EXPECT_EQ(r.read_strings("/table/error")[1], rec[1]["error"].get<std::string>());
  const auto g = r.read("/table/gamma");
  EXPECT_EQ(g[0], 0.9454);
  EXPECT_TRUE(std::isnan(g[1]));
  EXPECT_TRUE(std::isnan(r.read("/table/rs_norm")[0]));
  EXPECT_EQ(r.read("/table/closed_loop_stable")[0], 1.0);
  EXPECT_EQ(r.read("/table/warm_started"), (std::vector<double>{0.0, 1.0}));
  EXPECT_EQ(r.read_strings("/table/warm_start_from")[1], "p000");
  EXPECT_EQ(r.read("/table/id"), (std::vector<double>{0.0, 1.0}));
  EXPECT_EQ(r.attr_string("/", "git_revision"), io::git_revision());
  EXPECT_NE(r.attr_string("/", "configuration").find("[study.grid]"), std::string::npos);
  EXPECT_EQ(io::Json::parse(r.attr_string("/table", "columns")).get<std::vector<std::string>>(), cols);

  std::ifstream in(dir / "study.csv");
  std::string line, provenance;
  std::vector<std::vector<std::string>> rows;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '#') provenance += line + "\n";
    else rows.push_back(csv_fields(line));
  }
  EXPECT_NE(provenance.find("# git_revision: " + io::git_revision()), std::string::npos);
  EXPECT_NE(provenance.find("#   [study.grid]"), std::string::npos);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0], cols);
  auto col = [&](const std::string& c) { return static_cast<std::size_t>(std::find(cols.begin(), cols.end(), c) - cols.begin()); };
  EXPECT_EQ(rows[1][col("gamma")], "0.9454");     // shortest round-trip form
  EXPECT_EQ(std::stod(rows[1][col("gamma")]), 0.9454);
  EXPECT_EQ(rows[2][col("gamma")], "");           // NaN
  EXPECT_EQ(rows[2][col("error")], rec[1]["error"].get<std::string>());  // comma and quotes survive
  EXPECT_EQ(rows[1][col("design.sensor_spacing")], "2pi");
  EXPECT_EQ(rows[1][col("reduced_orders")], "32 24");
  EXPECT_EQ(rows[1][col("rank")], "1");
  EXPECT_EQ(rows[2][col("rank")], "");
  fs::remove_all(dir);
}
