// End-to-end tests of `hinflow synth`, `hinflow hinfnorm`, `hinflow reduce` and `hinflow tune`: the
// test writes input .mat files with io::MatWriter, runs the built executable
// (HINFLOW_BINARY_DIR/hinflow) through std::system, parses its --json output and
// checks the written controller/model against an independent computation.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include "hinflow/control/hinf.hpp"
#include "hinflow/control/interconnect.hpp"
#include "hinflow/control/norms.hpp"
#include "hinflow/io/h5.hpp"
#include "hinflow/io/json.hpp"
#include "hinflow/io/matfile.hpp"
#include "plants.hpp"

using namespace hinflow;
using namespace hinflow::control;
using Eigen::MatrixXd;
namespace fs = std::filesystem;

namespace {
const std::string kExe = std::string(HINFLOW_BINARY_DIR) + "/hinflow";

struct CliRun {
  int status = -1;
  std::string out, err;
};
CliRun run(const std::string& args, const fs::path& dir) {
  const fs::path o = dir / "stdout.txt", e = dir / "stderr.txt";
  const std::string cmd = kExe + " " + args + " > " + o.string() + " 2> " + e.string();
  CliRun r;
  const int s = std::system(cmd.c_str());
  r.status = WIFEXITED(s) ? WEXITSTATUS(s) : -1;
  auto slurp = [](const fs::path& p) {
    std::ifstream f(p);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
  };
  r.out = slurp(o);
  r.err = slurp(e);
  return r;
}

fs::path workdir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("hinflow_synth_cli_" + name + "_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

void write_model(const fs::path& p, const StateSpace& g, int nmeas = -1, int ncon = -1, bool omit_c = false) {
  io::MatWriter w(p.string());
  w.write("A", g.A);
  w.write("B", g.B);
  if (!omit_c) w.write("C", g.C);
  w.write("D", g.D);
  if (nmeas >= 0) w.write("nmeas", double(nmeas));
  if (ncon >= 0) w.write("ncon", double(ncon));
  w.commit();
}

MatrixXd rows(std::initializer_list<std::initializer_list<double>> v) {
  MatrixXd m(v.size(), v.begin()->size());
  int i = 0;
  for (const auto& r : v) {
    int j = 0;
    for (double x : r) m(i, j++) = x;
    ++i;
  }
  return m;
}

StateSpace mit_plant(double gain = 8000.0) {  // gain: the plant's numerator (8000 published)
  const StateSpace g(rows({{0, 1, 0}, {0, 0, 1}, {-40.0, -404.0, -40.1}}), rows({{0}, {0}, {1}}),
                     rows({{gain, 0, 0}}), rows({{0}}));
  const StateSpace ws(rows({{-1e-3}}), rows({{1}}), rows({{10.0 - 1e-3 / 1.5}}), rows({{1.0 / 1.5}}));
  return mixed_sensitivity_plant(g, ws, StateSpace::gain(rows({{0.1}})), StateSpace{});
}
}  // namespace

TEST(Cli, SynthWritesVerifiedController) {
  ASSERT_TRUE(fs::exists(kExe)) << kExe << " not built: these tests run the CLI (the test target depends on it)";
  const fs::path d = workdir("synth");
  const StateSpace p = mit_plant();
  write_model(d / "P.mat", p, 1, 1);  // nmeas/ncon read from the file
  const CliRun r = run("synth --plant " + (d / "P.mat").string() + " --out " + (d / "K.mat").string() + " --json", d);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = io::Json::parse(r.out);
  std::printf("synth: gamma = %.7f (REFERENCES.md: 0.92342)\n", j["gamma"].get<double>());
  // the default --gamma-tol 1e-4 (relative) above the optimum, plus the reference's rounding 5e-6;
  // measured 0.9234353 (1.5e-5 above)
  EXPECT_NEAR(j["gamma"].get<double>(), 0.92342, 1e-4);
  EXPECT_TRUE(j["closed_loop_stable"].get<bool>());
  EXPECT_EQ(j["order"].get<int>(), 4);
  ASSERT_TRUE(fs::exists(d / "K.mat"));
  ASSERT_TRUE(fs::exists(d / "K.h5"));
  // Independent check of the written controller: close the loop and compute the norm.
  const StateSpace k = read_statespace_mat((d / "K.mat").string());
  const StateSpace cl = lft(p, k, 1, 1);
  EXPECT_TRUE(is_stable(cl));
  EXPECT_LE(linf_norm_bisection(cl, 1e-9).norm, j["gamma"].get<double>() * (1 + 1e-6));
  io::H5Reader h((d / "K.h5").string());
  EXPECT_EQ(h.read_matrix("A").rows(), 4);
  EXPECT_FALSE(h.attr_string("/", "git_revision").empty());
  io::MatReader m((d / "K.mat").string());
  EXPECT_TRUE(m.has("gamma"));
  fs::remove_all(d);
}

TEST(Cli, HinfnormAndReduce) {
  ASSERT_TRUE(fs::exists(kExe)) << kExe << " not built: these tests run the CLI (the test target depends on it)";
  const fs::path d = workdir("norm");
  std::mt19937_64 rng(99);
  std::printf("[seed] HinfnormAndReduce: 99\n");
  std::normal_distribution<double> N(0.0, 1.0);
  const int n = 10;
  MatrixXd A(n, n), B(n, 2), C(2, n), D(2, 2);
  for (auto* m : {&A, &B, &C, &D})
    for (int i = 0; i < m->size(); ++i) m->data()[i] = N(rng);
  A /= std::sqrt(double(n));
  A.diagonal().array() -= 2.0;
  const StateSpace g(A, B, C, D);
  write_model(d / "G.mat", g);
  CliRun r = run("hinfnorm --model " + (d / "G.mat").string() + " --json", d);
  ASSERT_EQ(r.status, 0) << r.err;
  auto j = io::Json::parse(r.out);
  const double ref = linf_norm_bisection(g, 1e-10).norm;
  EXPECT_NEAR(j["hinf_norm"].get<double>(), ref, 1e-8 * ref);
  EXPECT_TRUE(j.contains("peak_frequency"));

  for (const std::string method : {"hankel", "balanced"}) {
    r = run("reduce --model " + (d / "G.mat").string() + " --order 4 --method " + method + " --out " +
                (d / ("Gr_" + method + ".mat")).string() + " --json",
            d);
    ASSERT_EQ(r.status, 0) << r.err;
    j = io::Json::parse(r.out);
    EXPECT_EQ(j["order"].get<int>(), 4);
    const StateSpace gr = read_statespace_mat((d / ("Gr_" + method + ".mat")).string());
    ASSERT_TRUE(fs::exists(d / ("Gr_" + method + ".h5")));
    StateSpace neg = gr;
    neg.C = -neg.C;
    neg.D = -neg.D;
    const double err = linf_norm_bisection(parallel(g, neg), 1e-9).norm;
    EXPECT_LE(err, j["error_bound"].get<double>() * (1 + 1e-7)) << method;
    EXPECT_GE(err, j["error_lower_bound"].get<double>() * (1 - 1e-7)) << method;
  }
  fs::remove_all(d);
}

TEST(Cli, ReduceControllerInItsLoop) {
  // hinflow reduce --plant: the closed-loop gamma it reports is that of the file it writes
  // (recomputed here by the Hamiltonian bisection), for the performance method with the level
  // rule (gamma_p = one of --levels x the full-order gamma) and with --gamma-p, and closed_loop.
  // The plant: control::test::general_plant (D12' C1, D22 != 0; D11 = 0).
  ASSERT_TRUE(fs::exists(kExe)) << kExe << " not built: these tests run the CLI (the test target depends on it)";
  const fs::path d = workdir("reduce");
  std::mt19937_64 rng(606);
  std::printf("[seed] 606\n");
  const StateSpace p = control::test::general_plant(6, 2, 2, rng);
  write_model(d / "P.mat", p, 2, 2);
  CliRun r = run("synth --plant " + (d / "P.mat").string() + " --gamma-max 10 --out " + (d / "K.mat").string(), d);
  ASSERT_EQ(r.status, 0) << r.err;
  const double gamma_full = linf_norm_bisection(lft(p, read_statespace_mat((d / "K.mat").string()), 2, 2), 1e-10).norm;
  for (const std::string extra : {"--method performance --levels 1.01,1.05", "--method performance --gamma-p 0.5",
                                  "--method closed_loop", "--method closed_loop --refine 2"}) {
    r = run("reduce --model " + (d / "K.mat").string() + " --plant " + (d / "P.mat").string() + " --order 5 " + extra +
                " --out " + (d / "Kr.mat").string() + " --json",
            d);
    ASSERT_EQ(r.status, 0) << extra << ": " << r.err;
    const auto j = io::Json::parse(r.out);
    const StateSpace kr = read_statespace_mat((d / "Kr.mat").string());
    EXPECT_EQ(kr.states(), 5);
    const double g = linf_norm_bisection(lft(p, kr, 2, 2), 1e-10).norm;
    std::printf("%s: closed-loop gamma %.6f (reported %.6f), full order %.6f%s\n", extra.c_str(), g,
                j["closed_loop_gamma"].get<double>(), gamma_full,
                j.contains("gamma_p") ? (", gamma_p " + std::to_string(j["gamma_p"].get<double>())).c_str() : "");
    EXPECT_NEAR(g / j["closed_loop_gamma"].get<double>(), 1.0, 1e-6) << extra;
    EXPECT_NEAR(j["closed_loop_gamma_full"].get<double>() / gamma_full, 1.0, 1e-6) << extra;
    if (extra.find("--levels") != std::string::npos) {
      const double level = j["gamma_p"].get<double>() / gamma_full;
      EXPECT_TRUE(std::abs(level - 1.01) < 1e-6 || std::abs(level - 1.05) < 1e-6) << level;
    }
    if (extra.find("--gamma-p") != std::string::npos) {
      EXPECT_EQ(j["gamma_p"].get<double>(), 0.5);
    }
    if (extra.find("--refine") != std::string::npos) {  // the descent never ends above its start
      const double g0 = j["closed_loop_gamma_unrefined"].get<double>();
      std::printf("  refined from %.6f\n", g0);
      EXPECT_LE(j["closed_loop_gamma"].get<double>(), g0);
      EXPECT_EQ(j["refine_rounds"].get<int>(), 2);
    }
  }
  // a level at or below 1, a gamma_p below the optimum, no plant: one line each, exit 2
  for (const auto& [args, needle] : std::vector<std::pair<std::string, std::string>>{
           {"--plant " + (d / "P.mat").string() + " --levels 0.9", "level"},
           {"--plant " + (d / "P.mat").string() + " --gamma-p 0.3", "below the optimum"},
           {"", "needs --plant"},
           {"--plant " + (d / "P.mat").string() + " --refine -1", "--refine"}}) {
    r = run("reduce --model " + (d / "K.mat").string() + " --order 5 --method performance " + args + " --out " +
                (d / "R.mat").string(),
            d);
    EXPECT_EQ(r.status, 2) << args;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  fs::remove_all(d);
}

TEST(Cli, BadInputsExitTwoWithOneLine) {
  ASSERT_TRUE(fs::exists(kExe)) << kExe << " not built: these tests run the CLI (the test target depends on it)";
  const fs::path d = workdir("bad");
  write_model(d / "noC.mat", mit_plant(), 1, 1, /*omit_c=*/true);
  for (const std::string& args : {"synth --plant " + (d / "noC.mat").string() + " --out " + (d / "K.mat").string(),
                                 "hinfnorm --model " + (d / "noC.mat").string(),
                                 "reduce --model " + (d / "noC.mat").string() + " --order 2 --out " +
                                     (d / "R.mat").string()}) {
    const CliRun r = run(args, d);
    EXPECT_EQ(r.status, 2) << args;
    EXPECT_NE(r.err.find("C"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  // nmeas missing from both the command line and the file.
  write_model(d / "P.mat", mit_plant());
  CliRun r = run("synth --plant " + (d / "P.mat").string() + " --out " + (d / "K.mat").string(), d);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("nmeas"), std::string::npos) << r.err;
  // A plant violating an assumption: D12 = 0 (drop the control weight).
  StateSpace p = mit_plant();
  p.D.setZero();
  p.D(2, 0) = 1.0;  // keep D21 = 1
  write_model(d / "Pbad.mat", p, 1, 1);
  r = run("synth --plant " + (d / "Pbad.mat").string() + " --out " + (d / "K.mat").string(), d);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("D12"), std::string::npos) << r.err;
  fs::remove_all(d);
}

// `hinflow tune` over two plants (the MIT loop with plant gain 6000 and 11000), from a stabilising
// one-state controller: the written controller, closed with each plant read back, has the norm
// the JSON reports for that plant (AB13DD here, on the interconnection built in the test), the
// worst of them is the reported objective and lies below the start's; bad sets exit 2 naming
// the culprit and write nothing.
TEST(Cli, TuneOverASetOfPlants) {
  ASSERT_TRUE(fs::exists(kExe)) << kExe << " not built: these tests run the CLI (the test target depends on it)";
  const fs::path d = workdir("tune");
  const std::vector<StateSpace> plants{mit_plant(6000), mit_plant(11000)};
  write_model(d / "P1.mat", plants[0], 1, 1);
  write_model(d / "P2.mat", plants[1], 1, 1);
  write_model(d / "K0.mat", StateSpace(rows({{-100}}), rows({{1}}), rows({{0.1}}), rows({{0.6}})));
  const std::string set = " --plant " + (d / "P1.mat").string() + " --plant " + (d / "P2.mat").string();
  CliRun r = run("tune" + set + " --start " + (d / "K0.mat").string() + " --out " + (d / "K.mat").string() +
                     " --rounds 2 --iterations 40 --json",
                 d);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = io::Json::parse(r.out);
  const StateSpace k = read_statespace_mat((d / "K.mat").string());
  EXPECT_EQ(k.states(), 1);
  double worst = 0;
  for (int i = 0; i < 2; ++i) {
    const double own = hinf_norm(lft(plants[i], k, 1, 1)).norm, got = j["plants"][i]["gamma"].get<double>();
    std::printf("tune: plant %d gamma %.6f -> %.6f (recomputed %.6f)\n", i + 1,
                j["plants"][i]["gamma_start"].get<double>(), got, own);
    EXPECT_NEAR(got, own, 1e-8 * own);  // the same AB13DD on the same loop: measured to round-off
    worst = std::max(worst, own);
  }
  EXPECT_NEAR(j["worst_gamma"].get<double>(), worst, 1e-8 * worst);
  EXPECT_LT(j["worst_gamma"].get<double>(), 0.9 * j["worst_gamma_start"].get<double>());
  EXPECT_TRUE(fs::exists(d / "K.h5"));
  // a plant with other channel counts; a start that destabilises a plant; a missing plant
  StateSpace wide = plants[1];
  write_model(d / "P3.mat", wide, 2, 0);
  write_model(d / "Kbad.mat", StateSpace(rows({{-100}}), rows({{1}}), rows({{0.1}}), rows({{5.0}})));
  const std::vector<std::pair<std::string, std::string>> bad{
      {"tune --plant " + (d / "P1.mat").string() + " --plant " + (d / "P3.mat").string() + " --start " +
           (d / "K0.mat").string() + " --out " + (d / "Kx.mat").string(),
       "P3.mat"},
      {"tune" + set + " --start " + (d / "Kbad.mat").string() + " --out " + (d / "Kx.mat").string(), "stabilise"},
      {"tune --plant " + (d / "none.mat").string() + " --start " + (d / "K0.mat").string() + " --out " +
           (d / "Kx.mat").string(),
       "none.mat"}};
  for (const auto& [args, culprit] : bad) {
    r = run(args, d);
    EXPECT_EQ(r.status, 2) << args;
    EXPECT_NE(r.err.find(culprit), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  EXPECT_FALSE(fs::exists(d / "Kx.mat"));
  fs::remove_all(d);
}
