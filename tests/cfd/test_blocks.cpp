// Cascaded control blocks ([cfd.blocks], simulate.hpp ControlBlock): the expansion of the blocks
// into shifted sensors, actuators and routing, the block-diagonal controller against a hand-built
// one (the same loop written out by hand), and the messages for blocks that cannot be placed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "hinflow/cfd/simulate.hpp"
#include "hinflow/control/interconnect.hpp"
#include "hinflow/control/statespace.hpp"
#include "hinflow/io/config.hpp"
#include "hinflow/io/error.hpp"
#include "hinflow/io/h5.hpp"

using namespace hinflow;
namespace fs = std::filesystem;

namespace {

// Two controllers with 3 inputs and 2 outputs, distinct so that a swapped block shows.
control::StateSpace controller(double scale) {
  Eigen::MatrixXd A(2, 2), B(2, 3), C(2, 2), D(2, 3);
  A << -0.5, 0.0, 0.1, -0.8;
  B << 2e-4, -1e-4, 5e-5, -4e-5, 1.5e-4, 1e-4;
  C << 0.3, -0.1, 0.05, 0.2;
  D << 1e-5, 0.0, -5e-6, 2e-6, 8e-6, 0.0;
  return {A, scale * B, C, scale * D};
}

struct Files {
  fs::path dir;
  std::string k1, k2, both;
};

const Files& files() {
  static const Files f = [] {
    Files r;
    r.dir = fs::temp_directory_path() / "hinflow_cfd_test_blocks";
    fs::remove_all(r.dir);
    fs::create_directories(r.dir);
    r.k1 = (r.dir / "K1.mat").string();
    r.k2 = (r.dir / "K2.mat").string();
    r.both = (r.dir / "K12.mat").string();
    control::write_statespace_mat(r.k1, controller(1.0), "");
    control::write_statespace_mat(r.k2, controller(-0.7), "");
    control::write_statespace_mat(r.both, control::append(controller(1.0), controller(-0.7)), "");
    return r;
  }();
  return f;
}

// A 50 long channel; block 1: sensors [5, 12, 18] routed [2, 0, 1], pairs at x0 = 10, 16.3 routed
// [1, 0]; it spans x in [5, 19.44] (sensor 5 to the end of the second pair's second panel).
std::string base_toml(const std::string& sensors, const std::string& actuators, const std::string& control) {
  return "[cfd]\nre = 1e4\ndt = 0.05\nt_end = 2.5\nlength = 50.0\nthreads = 1\n"
         "[cfd.grid]\nnx = 160\nny = 25\n[cfd.fringe]\nlength = 12.566370614359172\n"
         "[cfd.inflow]\nalpha_r = [1.0]\namplitude = [1e-4]\nos_n = 60\n"
         "[cfd.actuators]\nx0 = " + actuators + "\n[cfd.sensors]\nx = " + sensors + "\n" + control +
         "[cfd.output]\nseries_every = 1\nwall_times = [2.5]\nfield_times = []\n";
}

std::string cascade_toml(const std::string& blocks) {
  return base_toml("[5.0, 12.0, 18.0]", "[10.0, 16.3]",
                   "[cfd.control]\ntype = \"statespace\"\nfile = \"" + files().k1 +
                       "\"\nsensor_order = [2, 0, 1]\nactuator_order = [1, 0]\n" + blocks);
}

cfd::SimulationConfig read(const std::string& toml) {
  auto cfg = io::Config::from_string(toml);
  return cfd::read_simulation_config(cfg);
}

std::string error_of(const std::string& toml) {
  try {
    cfd::check_block_controllers(read(toml));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::vector<double> sensor_series(const cfd::SimulationConfig& sim, const std::string& tag, std::string toml) {
  const fs::path out = files().dir / tag;
  cfd::RunOptions opt;
  opt.out_dir = out.string();
  opt.progress = false;
  const auto res = cfd::run_simulation(sim, opt, toml);
  EXPECT_FALSE(res.diverged) << res.message;
  io::H5Reader s((out / "simulation.h5").string());
  return s.read("/series/sensor_shear");
}

}  // namespace

TEST(CascadeBlocks, ExpandIntoShiftedSensorsActuatorsAndRouting) {
  const auto s = read(cascade_toml("[cfd.blocks]\nshifts = [20.0]\nfiles = [\"" + files().k2 + "\"]\n"));
  ASSERT_EQ(s.blocks.size(), 2u);
  const std::vector<double> xs{5, 12, 18, 18 + 20.0, 5 + 20.0, 12 + 20.0};  // block 2 in block 1's routing order
  ASSERT_EQ(s.sensor_x.size(), xs.size());
  for (std::size_t i = 0; i < xs.size(); ++i) EXPECT_DOUBLE_EQ(s.sensor_x[i], xs[i]) << i;
  EXPECT_EQ(s.sensor_order, (std::vector<int>{2, 0, 1, 3, 4, 5}));
  ASSERT_EQ(s.actuators.size(), 4u);
  EXPECT_DOUBLE_EQ(s.actuators[2].x0, 16.3 + 20.0);  // block 1's output 0 drives pair 1 (x0 = 16.3)
  EXPECT_DOUBLE_EQ(s.actuators[3].x0, 10.0 + 20.0);
  EXPECT_EQ(s.actuator_order, (std::vector<int>{1, 0, 2, 3}));
  const auto& b1 = s.blocks[0];
  const auto& b2 = s.blocks[1];
  EXPECT_EQ(b1.file, files().k1);
  EXPECT_EQ(b2.file, files().k2);
  EXPECT_EQ(b2.first_sensor, 3);
  EXPECT_EQ(b2.first_actuator, 2);
  EXPECT_DOUBLE_EQ(b1.start, 5.0);
  EXPECT_DOUBLE_EQ(b1.end, 16.3 + M_PI);  // the second pair's second panel ends at x0 + spacing
  EXPECT_DOUBLE_EQ(b2.start, 25.0);
  // no files: block 1's controller in every block
  const auto same = read(cascade_toml("[cfd.blocks]\nshifts = [20.0]\n"));
  EXPECT_EQ(same.blocks[1].file, files().k1);
}

// The cascade's loop equals the loop of one controller file holding blockdiag(K1, K2), routed by hand
// to the same sensors and pairs: the same arithmetic, so the series agree to rounding (reached: 0).
TEST(CascadeBlocks, LoopEqualsTheHandRoutedBlockDiagonalController) {
  const std::string cascade = cascade_toml("[cfd.blocks]\nshifts = [20.0]\nfiles = [\"" + files().k2 + "\"]\n");
  const std::string by_hand = base_toml("[5.0, 12.0, 18.0, 38.0, 25.0, 32.0]", "[10.0, 16.3, 36.3, 30.0]",
                                        "[cfd.control]\ntype = \"statespace\"\nfile = \"" + files().both +
                                            "\"\nsensor_order = [2, 0, 1, 3, 4, 5]\nactuator_order = [1, 0, 2, 3]\n");
  const auto a = sensor_series(read(cascade), "cascade", cascade);
  const auto b = sensor_series(read(by_hand), "by_hand", by_hand);
  ASSERT_EQ(a.size(), b.size());
  double err = 0, size = 0;
  for (std::size_t i = 0; i < a.size(); ++i) err = std::max(err, std::abs(a[i] - b[i])), size = std::max(size, std::abs(b[i]));
  // the second block acts: its sensors differ from a run where block 2's controller is block 1's
  const std::string other = cascade_toml("[cfd.blocks]\nshifts = [20.0]\n");
  const auto c = sensor_series(read(other), "other", other);
  double diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) diff = std::max(diff, std::abs(a[i] - c[i]));
  std::printf("cascade against the hand-routed blockdiag controller: max |dy| / max |y| = %.2e (max |y| %.2e); "
              "with block 1's controller in block 2 instead: %.2e\n", err / size, size, diff / size);
  EXPECT_LE(err, 1e-14 * size);  // reached: 0 (bit-identical)
  EXPECT_GT(diff, 0.06 * size);  // reached: 0.64 (block 2's sensors, beside its panels): its controller acts
}

TEST(CascadeBlocks, BadPlacementAndControllersNameTheBlock) {
  auto blocks = [](const std::string& shifts, const std::string& extra = "") {
    return cascade_toml("[cfd.blocks]\nshifts = " + shifts + "\n" + extra);
  };
  std::string e = error_of(blocks("[10.0]"));  // block 2 from 15, block 1 ends at 19.44
  EXPECT_NE(e.find("cfd.blocks.shifts: block 2"), std::string::npos) << e;
  EXPECT_NE(e.find("overlaps block 1"), std::string::npos) << e;
  e = error_of(blocks("[20.0, 30.0]"));
  EXPECT_NE(e.find("block 3"), std::string::npos) << e;
  EXPECT_NE(e.find("overlaps block 2"), std::string::npos) << e;
  e = error_of(blocks("[40.0]"));  // ends at 59.44 > length 50: inside the fringe
  EXPECT_NE(e.find("block 2"), std::string::npos) << e;
  EXPECT_NE(e.find("past the outflow"), std::string::npos) << e;
  // a controller with the wrong channel counts, named with its block and file
  const std::string wrong = (files().dir / "K_wrong.mat").string();
  control::write_statespace_mat(wrong, control::StateSpace::gain(Eigen::MatrixXd::Zero(2, 2)), "");
  e = error_of(blocks("[20.0, 45.0]", "files = [\"" + files().k2 + "\", \"" + wrong + "\"]\n"));
  EXPECT_NE(e.find("past the outflow"), std::string::npos) << e;  // placement first
  e = error_of(blocks("[20.0]", "files = [\"" + wrong + "\"]\n"));
  EXPECT_NE(e.find("cfd.blocks.files: block 2"), std::string::npos) << e;
  EXPECT_NE(e.find("2 inputs and 2 outputs"), std::string::npos) << e;
  EXPECT_NE(e.find("3 sensors and 2 actuators"), std::string::npos) << e;
  e = error_of(blocks("[20.0]", "files = [\"" + (files().dir / "missing.mat").string() + "\"]\n"));
  EXPECT_NE(e.find("block 2: controller file"), std::string::npos) << e;
  e = error_of(blocks("[20.0]", "files = [\"a.mat\", \"b.mat\"]\n"));
  EXPECT_NE(e.find("one controller per entry"), std::string::npos) << e;
  e = error_of(base_toml("[5.0]", "[10.0]", "[cfd.control]\ntype = \"proportional\"\n[cfd.blocks]\nshifts = [20.0]\n"));
  EXPECT_NE(e.find("need cfd.control.type = \"statespace\""), std::string::npos) << e;
}
