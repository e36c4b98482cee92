// Controllers in the loop: the exact discretisation of [controller; pumps] (eqs. (18)-(19)),
// the implicit superposition coupling of the wall feedback, and a controller file (.mat)
// driving panel pairs (eq. (20)) through the whole simulation driver.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

#include "hinflow/cfd/actuation.hpp"
#include "hinflow/cfd/simulate.hpp"
#include "hinflow/control/statespace.hpp"
#include "hinflow/io/config.hpp"

using namespace hinflow;
constexpr double kPi = std::numbers::pi;

// Pump q = 100/(s+1) u with u = y = t (static gain 1): q(t) = 100 (t - 1 + e^{-t}) exactly;
// the interpolating (implicit) update is exact for inputs linear in time.
TEST(DiscreteLoop, PumpResponseToRampIsExact) {
  const double dt = 0.025;
  cfd::DiscreteLoop loop(control::StateSpace::gain(Eigen::MatrixXd::Ones(1, 1)), cfd::PumpModel{}, dt);
  const Eigen::MatrixXd r = Eigen::MatrixXd::Zero(1, 1);
  double err = 0;
  for (int n = 0; n < 400; ++n) {
    const double t1 = (n + 1) * dt;
    Eigen::VectorXd yn(1), y1(1);
    yn << n * dt;
    y1 << t1;
    const Eigen::VectorXd q = loop.solve_implicit(yn, y1, r);
    loop.commit(y1);
    err = std::max(err, std::abs(q(0) - 100 * (t1 - 1 + std::exp(-t1))) / (100 * t1));
  }
  std::printf("pump ramp response: max rel. error %.2e\n", err);
  EXPECT_LT(err, 2e-14);  // measured 2.4e-15
}

// After a step with the implicit coupling the sensors read exactly y0 + R q: the wall
// response used to solve the loop is the solver's own (superposition is exact).
TEST(DiscreteLoop, ImplicitCouplingIsConsistentWithTheFlow) {
  cfd::DnsOptions o;
  o.re = 1e4, o.dt = 0.05, o.nx = 96, o.ny = 25, o.length = 10 * kPi, o.fringe.length = 4 * kPi;
  cfd::ChannelDns dns(o);
  cfd::PanelPairGeometry g;
  g.x0 = 3 * kPi;
  const Eigen::VectorXd shape = cfd::panel_pair_shape(dns, g);
  const std::vector<double> xs{3.6 * kPi, 5 * kPi};
  control::StateSpace k(Eigen::MatrixXd::Constant(1, 1, -0.5), Eigen::MatrixXd::Constant(1, 2, 0.3),
                        Eigen::MatrixXd::Constant(1, 1, 1.0), Eigen::MatrixXd::Constant(1, 2, 0.05));
  cfd::DiscreteLoop loop(k, cfd::PumpModel{}, o.dt);
  Eigen::VectorXd y = Eigen::VectorXd::Constant(2, 1e-3);
  double worst = 0;
  for (int n = 0; n < 20; ++n) {
    const bool bdf2 = dns.next_step_bdf2();
    Eigen::MatrixXd r(2, 1);
    r.col(0) = dns.wall_shear_response(shape, bdf2, xs);
    dns.set_lower_wall(Eigen::VectorXd::Zero(dns.nx()));
    dns.step();
    Eigen::VectorXd y0(2);
    for (int s = 0; s < 2; ++s) y0(s) = dns.wall_shear_at(xs[s]);
    const Eigen::VectorXd q = loop.solve_implicit(y, y0, r);
    dns.add_wall_correction(q(0) * shape);
    const Eigen::VectorXd ypred = y0 + r * q;
    loop.commit(ypred);
    for (int s = 0; s < 2; ++s) {
      const double meas = dns.wall_shear_at(xs[s]);
      worst = std::max(worst, std::abs(meas - ypred(s)) / std::max(1e-12, std::abs(meas)));
    }
    y = ypred;
  }
  std::printf("implicit coupling: max rel. mismatch sensor vs prediction %.2e\n", worst);
  EXPECT_LT(worst, 2e-11);  // measured 3.0e-12
}

// A controller file in the loop, end to end (tiny grid, short time).
TEST(SimulationDriver, ControllerFileInTheLoop) {
  const auto dir = std::filesystem::temp_directory_path() / "hinflow_cfd_test_loop";
  std::filesystem::create_directories(dir);
  control::StateSpace k(Eigen::MatrixXd::Identity(2, 2) * -0.5, Eigen::MatrixXd::Constant(2, 3, 0.01),
                        Eigen::MatrixXd::Constant(2, 2, 0.1), Eigen::MatrixXd::Zero(2, 3));
  control::write_statespace_mat((dir / "K.mat").string(), k, "");
  auto cfg = io::Config::from_string(
      "[cfd]\nre = 1e4\ndt = 0.05\nt_end = 5.0\nlength = 31.41592653589793\n"
      "[cfd.grid]\nnx = 96\nny = 25\n[cfd.fringe]\nlength = 12.566370614359172\n"
      "[cfd.inflow]\nalpha_r = [1.0]\namplitude = [1e-4]\nos_n = 60\n"
      "[cfd.actuators]\nx0 = [10.0, 16.3]\n[cfd.sensors]\nx = [5.0, 12.0, 18.0]\n"
      "[cfd.control]\ntype = \"statespace\"\nfile = \"" + (dir / "K.mat").string() + "\"\n"
      "sensor_order = [0, 1, 2]\nactuator_order = [1, 0]\n"
      "[cfd.output]\nseries_every = 1\nwall_times = [5.0]\nfield_times = []\n");
  auto sim = cfd::read_simulation_config(cfg);
  cfg.check_unknown({"cfd"}, {"cfd"});
  cfd::RunOptions opt;
  opt.out_dir = dir.string();
  opt.progress = false;
  const auto res = cfd::run_simulation(sim, opt, cfg.resolved_toml());
  EXPECT_FALSE(res.diverged) << res.message;
  EXPECT_EQ(res.steps, 100);
  EXPECT_TRUE(std::filesystem::exists(dir / "simulation.h5"));
  std::filesystem::remove_all(dir);
}
