// Every example configuration of the nonlinear solver (examples/cfd_*.toml) is valid as shipped:
// it parses with no unknown keys and no bad values (the same checks as `hinflow simulate`), and
// it runs to t = 0.25 on a tiny grid without diverging. The controller-file examples (statespace,
// and every member of a scheduled one) get a small stable controller of the right shape written
// here (the real one is the design stage's output, not part of the checkout), the FXLMS example a
// small generalised plant of the design's shape (nmeas = 5, ncon = 4). Deterministic.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "hinflow/cfd/simulate.hpp"
#include "hinflow/control/statespace.hpp"
#include "hinflow/io/config.hpp"
#include "hinflow/io/matfile.hpp"

using namespace hinflow;
namespace fs = std::filesystem;

TEST(Examples, EveryCfdExampleParsesAndRuns) {
  const fs::path src = HINFLOW_SOURCE_DIR;
  const fs::path tmp = fs::temp_directory_path() / "hinflow_cfd_test_examples";
  fs::create_directories(tmp);
  // 5 sensor inputs, 4 pump outputs, as the design stage writes them
  control::StateSpace k(-Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Constant(2, 5, 1e-3),
                        Eigen::MatrixXd::Constant(4, 2, 1e-3), Eigen::MatrixXd::Zero(4, 5));
  control::write_statespace_mat((tmp / "K.mat").string(), k, "");
  {  // inputs [w; u (4)], outputs [z; y (5)]
    io::MatWriter w((tmp / "plant.mat").string());
    w.write("A", Eigen::MatrixXd(-Eigen::MatrixXd::Identity(2, 2)));
    w.write("B", Eigen::MatrixXd(Eigen::MatrixXd::Constant(2, 5, 1.0)));
    w.write("C", Eigen::MatrixXd(Eigen::MatrixXd::Constant(6, 2, 1e-4)));
    w.write("D", Eigen::MatrixXd(Eigen::MatrixXd::Zero(6, 5)));
    w.write("nmeas", 5.0);
    w.write("ncon", 4.0);
    w.commit();
  }
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(src / "examples"))
    if (e.path().filename().string().rfind("cfd_", 0) == 0 && e.path().extension() == ".toml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 7u);
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    auto cfg = io::Config::from_file(f.string());
    for (const char* s : {"cfd.grid.nx=96", "cfd.grid.ny=17", "cfd.t_end=0.25", "cfd.inflow.os_n=60",
                          "cfd.output.wall_times=[0.25]", "cfd.output.field_times=[]", "cfd.threads=1"})
      cfg.set(s);
    if (cfg.get("cfd.control.type", std::string("none")) == "statespace")
      cfg.set("cfd.control.file=\"" + (tmp / "K.mat").string() + "\"");
    if (cfg.get("cfd.control.type", std::string("none")) == "fxlms")
      cfg.set("cfd.control.fxlms.plant=\"" + (tmp / "plant.mat").string() + "\"");
    if (cfg.get("cfd.control.type", std::string("none")) == "scheduled") {  // every member: the small controller
      const auto n = cfg.get("cfd.control.schedule.re", std::vector<double>{}).size();
      std::string files = "cfd.control.schedule.files=[";
      for (std::size_t i = 0; i < n; ++i) files += (i ? ", \"" : "\"") + (tmp / "K.mat").string() + "\"";
      cfg.set(files + "]");
    }
    const auto sim = cfd::read_simulation_config(cfg);
    cfg.check_unknown({"cfd"}, {"cfd"});
    cfd::RunOptions opt;
    opt.out_dir = (tmp / f.stem()).string();
    opt.progress = false;
    const auto res = cfd::run_simulation(sim, opt, cfg.resolved_toml());
    EXPECT_FALSE(res.diverged) << res.message;
    EXPECT_EQ(res.steps, std::lround(0.25 / sim.dns.dt));
    std::printf("%s: %ld steps, ok\n", f.filename().string().c_str(), res.steps);
  }
  fs::remove_all(tmp);
}
