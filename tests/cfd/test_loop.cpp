// Controllers in the loop: the exact discretisation of [controller; pumps] (eqs. (18)-(19)),
// the implicit superposition coupling of the wall feedback, and a controller file (.mat)
// driving panel pairs (eq. (20)) through the whole simulation driver.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <random>

#include "hinflow/cfd/actuation.hpp"
#include "hinflow/cfd/disturbance.hpp"
#include "hinflow/cfd/simulate.hpp"
#include "hinflow/control/lyapunov.hpp"
#include "hinflow/control/statespace.hpp"
#include "hinflow/io/config.hpp"
#include "hinflow/io/h5.hpp"
#include "hinflow/stability/orr_sommerfeld.hpp"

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
// Bumpless transfer (DiscreteLoop::bumpless_map): the incoming state x solves C x = r (u continuous)
// with the least free-response output energy x^T W x. Checked against a second method, for a
// stable and an unstable controller (the discounted energy): W from the complex-Schur Lyapunov
// solver and the closed form x = W^{-1} C^T (C W^{-1} C^T)^{-1} r, energy r^T (C W^{-1} C^T)^{-1} r;
// and realisation independence: the same controller in coordinates scaled by 1e-3 .. 1e3 gets
// the state T x (the free response is the same), where the minimum-norm state is not T times the
// other's and its energy is larger. Seeds (std::mt19937): 17 for the matrices, 18 for the warm state.
TEST(DiscreteLoop, BumplessTransferIsTheLeastEnergyStateInAnyRealisation) {
  std::mt19937 gen(17);
  std::normal_distribution<double> nd;
  auto rnd = [&](int r, int c) { return Eigen::MatrixXd(Eigen::MatrixXd::NullaryExpr(r, c, [&] { return nd(gen); })); };
  const int n = 6, m = 2, p = 3;
  for (const double shift : {-1.5, 0.3}) {  // stable, then unstable (spectral abscissa > 0)
    Eigen::MatrixXd A = 0.5 * rnd(n, n);
    A -= (A.eigenvalues().real().maxCoeff() - shift) * Eigen::MatrixXd::Identity(n, n);  // alpha(A) = shift
    const Eigen::MatrixXd B = rnd(n, p), C = rnd(m, n), D = 1e-2 * rnd(m, p);
    Eigen::VectorXd scale(n);
    scale << 1e-3, 1e-2, 1.0, 10.0, 1e2, 1e3;
    const Eigen::MatrixXd T = scale.asDiagonal() * Eigen::MatrixXd(Eigen::HouseholderQR<Eigen::MatrixXd>(rnd(n, n)).householderQ());
    const Eigen::MatrixXd Ti = T.inverse();
    const control::StateSpace k1(A, B, C, D), k2(T * A * Ti, T * B, C * Ti, D);
    cfd::DiscreteLoop from(k1, cfd::PumpModel{}, 0.025), in1(k1, cfd::PumpModel{}, 0.025), in2(k2, cfd::PumpModel{}, 0.025);
    from.state_ = rnd(n + m, 1);
    from.state_.head(n) *= 0.3;
    const Eigen::VectorXd y = rnd(p, 1);
    const Eigen::VectorXd r = from.pump_input(y) - D * y;
    in1.take_over(from, y, cfd::DiscreteLoop::Transfer::Bumpless);
    in2.take_over(from, y, cfd::DiscreteLoop::Transfer::Bumpless);
    const Eigen::VectorXd x1 = in1.state_.head(n), x2 = in2.state_.head(n);
    // second method: the closed form with the independently solved Gramian
    const double s = std::max(0.0, shift + cfd::DiscreteLoop::kBumplessDiscountMargin);
    const Eigen::MatrixXd As = A - s * Eigen::MatrixXd::Identity(n, n);
    const Eigen::MatrixXd W = control::solve_lyapunov_complex_schur(As.transpose(), C.transpose() * C);
    const Eigen::MatrixXd Wi = W.inverse();
    const Eigen::MatrixXd S = C * Wi * C.transpose();
    const Eigen::VectorXd xref = Wi * C.transpose() * S.ldlt().solve(r);
    const double eref = r.dot(S.ldlt().solve(r));
    const double e1 = x1.dot(W * x1), e2 = (Ti * x2).dot(W * (Ti * x2));
    const Eigen::VectorXd xmn = C.completeOrthogonalDecomposition().solve(r);
    cfd::DiscreteLoop mn2(k2, cfd::PumpModel{}, 0.025);
    mn2.take_over(from, y, cfd::DiscreteLoop::Transfer::MinimumNorm);
    const Eigen::VectorXd xmn2 = mn2.state_.head(n);
    const double cont = (C * x1 - r).norm() / r.norm(), ref = (x1 - xref).norm() / xref.norm();
    const double inv = (x2 - T * x1).norm() / (T * x1).norm(), mn_dep = (xmn2 - T * xmn).norm() / (T * xmn).norm();
    const double emn = xmn.dot(W * xmn), emn2 = (Ti * xmn2).dot(W * (Ti * xmn2));
    std::printf("alpha(A) = %+.1f: |C x - r|/|r| %.1e, |x - closed form|/|x| %.1e, energy %.6e (closed form %.6e), "
                "(rel. %.1e, other realisation %.1e), other realisation's state %.1e; minimum-norm: realisation "
                "dependence %.2f, energy %.3e / %.3e\n",
                shift, cont, ref, e1, eref, std::abs(e1 - eref) / eref, std::abs(e2 - eref) / eref, inv, mn_dep, emn, emn2);
    EXPECT_LT(cont, 1e-13);              // measured <= 8.4e-15
    EXPECT_LT(ref, 5e-11);               // measured <= 4.8e-12 (W's condition number enters)
    EXPECT_NEAR(e1, eref, 5e-13 * eref);  // measured <= 6.0e-14 relative
    EXPECT_NEAR(e2, eref, 5e-13 * eref);  // measured <= 2.3e-14 relative
    EXPECT_LT(inv, 1e-9);                // measured <= 9.0e-11 (T's condition number 1e6 enters)
    EXPECT_GT(mn_dep, 0.1);                    // the minimum-norm state depends on the realisation
    EXPECT_GT(emn, eref);                      // and costs more energy
    EXPECT_GT(emn2, eref);
    // pumps and the last sample are carried over whatever the transfer
    EXPECT_EQ(in1.state_.tail(m), from.state_.tail(m));
    // Correct (warm_bumpless): a warm state x0 moved by the least-energy correction: u continuous,
    // and the correction costs the energy of the mismatch r - C x0 alone (closed form again)
    cfd::DiscreteLoop warm(k1, cfd::PumpModel{}, 0.025);
    std::mt19937 gen_warm(18);  // its own seed: the matrices of the next case stay those of seed 17
    warm.state_.head(n) = Eigen::VectorXd::NullaryExpr(n, [&] { return nd(gen_warm); });
    const Eigen::VectorXd x0 = warm.state_.head(n), miss = r - C * x0;
    warm.take_over(from, y, cfd::DiscreteLoop::Transfer::Correct);
    const Eigen::VectorXd dx = warm.state_.head(n) - x0;
    const double cont_w = (C * warm.state_.head(n) - r).norm() / r.norm();
    const double e_dx = dx.dot(W * dx), e_miss = miss.dot(S.ldlt().solve(miss));
    std::printf("  warm state corrected: |C x - r|/|r| %.1e, correction energy %.6e (closed form %.6e, rel. %.1e)\n",
                cont_w, e_dx, e_miss, std::abs(e_dx - e_miss) / e_miss);
    EXPECT_LT(cont_w, 5e-13);                 // measured <= 3.6e-14
    EXPECT_NEAR(e_dx, e_miss, 5e-13 * e_miss);  // measured <= 2.8e-13 relative
  }
}

// Interpolation of a schedule's members: the loop assembled from the members' own discretisations
// (DiscreteLoop::interpolated, no new exponential) against a second method, the exact discretisation
// of the parallel controller sum_i w_i K_i built directly; and at a member's weight e_i it runs
// exactly like that member alone. Random stable members (seed 23) of different orders, random
// sensor samples, the implicit step with a random sensor response R.
TEST(DiscreteLoop, InterpolatedLoopIsTheLoopOfTheWeightedSum) {
  std::mt19937 gen(23);
  std::normal_distribution<double> nd;
  auto rnd = [&](int r, int c) { return Eigen::MatrixXd(Eigen::MatrixXd::NullaryExpr(r, c, [&] { return nd(gen); })); };
  const int m = 2, p = 3, orders[3] = {4, 5, 3};
  const double dt = 0.025;
  std::vector<control::StateSpace> ks;
  std::vector<cfd::DiscreteLoop> members;
  for (int n : orders) {
    Eigen::MatrixXd A = 0.5 * rnd(n, n);
    A -= (A.eigenvalues().real().maxCoeff() + 0.2) * Eigen::MatrixXd::Identity(n, n);
    ks.emplace_back(A, rnd(n, p), rnd(m, n), 1e-2 * rnd(m, p));
    members.emplace_back(ks.back(), cfd::PumpModel{}, dt);
  }
  const Eigen::MatrixXd R = 1e-3 * rnd(p, m);
  std::vector<Eigen::VectorXd> ys;
  for (int k = 0; k < 400; ++k) ys.push_back(rnd(p, 1));
  // runs a loop over the samples (implicit step, y^{n+1} = y0 + R q), returns the largest |q| and
  // the history of q and u
  auto drive = [&](cfd::DiscreteLoop l, std::vector<Eigen::VectorXd>& hist) {
    hist.clear();
    for (std::size_t k = 0; k + 1 < ys.size(); ++k) {
      const Eigen::VectorXd q = l.solve_implicit(ys[k], ys[k + 1], R);
      const Eigen::VectorXd y1 = ys[k + 1] + R * q;
      l.commit(y1);
      Eigen::VectorXd h(2 * m);
      h << q, l.pump_input(y1);
      hist.push_back(h);
    }
  };
  auto max_rel = [](const std::vector<Eigen::VectorXd>& a, const std::vector<Eigen::VectorXd>& b) {
    double d = 0, s = 0;
    for (std::size_t k = 0; k < a.size(); ++k) d = std::max(d, (a[k] - b[k]).cwiseAbs().maxCoeff()), s = std::max(s, a[k].cwiseAbs().maxCoeff());
    return d / s;
  };
  std::vector<Eigen::VectorXd> ha, hb;
  // a member alone: weight e_i
  double worst_member = 0;
  for (int i = 0; i < 3; ++i) {
    std::vector<double> w(3, 0.0);
    w[std::size_t(i)] = 1.0;
    drive(cfd::DiscreteLoop::interpolated(members, w), ha);
    drive(members[std::size_t(i)], hb);
    worst_member = std::max(worst_member, max_rel(hb, ha));
  }
  // between members: the weighted sum as one controller, discretised by its own exponential
  double worst_blend = 0;
  for (const double l : {0.25, 0.5, 0.8}) {
    const std::vector<double> w{0.0, 1.0 - l, l};
    const int n = orders[0] + orders[1] + orders[2];
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n), B(n, p), C(m, n), D = Eigen::MatrixXd::Zero(m, p);
    int o = 0;
    for (int i = 0; i < 3; ++i) {
      const int ni = orders[i];
      A.block(o, o, ni, ni) = ks[std::size_t(i)].A;
      B.middleRows(o, ni) = ks[std::size_t(i)].B;
      C.middleCols(o, ni) = w[std::size_t(i)] * ks[std::size_t(i)].C;
      D += w[std::size_t(i)] * ks[std::size_t(i)].D;
      o += ni;
    }
    drive(cfd::DiscreteLoop::interpolated(members, w), ha);
    drive(cfd::DiscreteLoop(control::StateSpace(A, B, C, D), cfd::PumpModel{}, dt), hb);
    worst_blend = std::max(worst_blend, max_rel(hb, ha));
  }
  std::printf("interpolated loop (seed 23): a member's weight against the member alone %.1e, weights (0, 1-l, l) against "
              "the weighted sum's own discretisation %.1e (relative to max |q|, |u| over 399 steps)\n",
              worst_member, worst_blend);
  // rounding only (the same numbers summed in another order), amplified over the run by the random
  // members' non-normal transients: the error grows from 1e-16 at the first steps
  EXPECT_LT(worst_member, 3e-12);  // measured 3.7e-13
  EXPECT_LT(worst_blend, 1e-11);   // measured 2.0e-12 (the exponentials of different matrices)
}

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

// A controller file in the loop, end to end (tiny grid, short time), checked against two
// independent references (the previous version passed with a disconnected
// controller or with permuted channels):
//   1. the controller and the pumps replayed outside the loop: x' = A x + B y_routed, u = C x + D y,
//      q' = a q + b u (q = c x_q), integrated by RK4 (20 substeps per step) from the RECORDED sensor
//      shears (linear in time over each step, as the loop's exact discretisation assumes), routed by
//      sensor_order / actuator_order as documented, give the recorded pump inputs u and panel
//      amplitudes q of every actuator: the controller is connected, and its routing is the
//      documented one (a permuted routing or an unconnected controller gives O(1) differences);
//   2. the flow replayed open loop: a bare ChannelDns with the same inlet mode, whose lower wall is
//      set to sum_a q_a(t^{n+1}) l_a(x) before each step from the RECORDED q (no controller), gives
//      the recorded sensor shears: the recorded q is what acted on the flow, on the panels it names;
//   3. the loop changes the flow measurably (controlled against uncontrolled: the sensor shear
//      differs by 35 % of its largest value), and swapping actuator_order changes it measurably too (so
//      2 would see a routing error in the solver).
// Deterministic (no random input).
namespace {

// The controller: A = diag(-0.5, -0.8) plus a coupling; distinct columns of B and rows of C, so that
// any permutation of the sensors or actuators changes the loop; D != 0 (direct feedthrough through
// the implicit solve).
control::StateSpace test_controller() {
  Eigen::MatrixXd A(2, 2), B(2, 3), C(2, 2), D(2, 3);
  A << -0.5, 0.0, 0.1, -0.8;
  B << 2e-4, -1e-4, 5e-5, -4e-5, 1.5e-4, 1e-4;
  C << 0.3, -0.1, 0.05, 0.2;
  D << 1e-5, 0.0, -5e-6, 2e-6, 8e-6, 0.0;
  return {A, B, C, D};
}

struct LoopRun {
  std::vector<double> t, y, q, u;  // series: y (nt x 3 sensors), q, u (nt x 2 actuators), row-major
  cfd::SimulationConfig sim;
};

LoopRun run_loop(const std::string& tag, const std::string& control, const std::string& actuator_order) {
  const auto dir = std::filesystem::temp_directory_path() / ("hinflow_cfd_test_loop_" + tag);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  control::write_statespace_mat((dir / "K.mat").string(), test_controller(), "");
  const std::string ctl =
      control == "statespace"
          ? "[cfd.control]\ntype = \"statespace\"\nfile = \"" + (dir / "K.mat").string() + "\"\n"
            "sensor_order = [2, 0, 1]\nactuator_order = " + actuator_order + "\n"
          : "";
  auto cfg = io::Config::from_string(
      "[cfd]\nre = 1e4\ndt = 0.05\nt_end = 5.0\nlength = 31.41592653589793\nthreads = 1\n"
      "[cfd.grid]\nnx = 96\nny = 25\n[cfd.fringe]\nlength = 12.566370614359172\n"
      "[cfd.inflow]\nalpha_r = [1.0]\namplitude = [1e-4]\nos_n = 60\n"
      "[cfd.actuators]\nx0 = [10.0, 16.3]\n[cfd.sensors]\nx = [5.0, 12.0, 18.0]\n" + ctl +
      "[cfd.output]\nseries_every = 1\nwall_times = [5.0]\nfield_times = []\n");
  LoopRun r;
  r.sim = cfd::read_simulation_config(cfg);
  cfg.check_unknown({"cfd"}, {"cfd"});
  cfd::RunOptions opt;
  opt.out_dir = dir.string();
  opt.progress = false;
  const auto res = cfd::run_simulation(r.sim, opt, cfg.resolved_toml());
  EXPECT_FALSE(res.diverged) << res.message;
  EXPECT_EQ(res.steps, 100);
  io::H5Reader s((dir / "simulation.h5").string());
  r.t = s.read("/series/t"), r.y = s.read("/series/sensor_shear"), r.q = s.read("/series/q"), r.u = s.read("/series/u");
  std::filesystem::remove_all(dir);
  return r;
}

}  // namespace

TEST(SimulationDriver, ControllerFileInTheLoop) {
  const LoopRun run = run_loop("k", "statespace", "[1, 0]");
  const int nt = int(run.t.size()), ns = 3, na = 2;
  ASSERT_EQ(nt, 101);
  ASSERT_EQ(run.y.size(), std::size_t(nt * ns));
  ASSERT_EQ(run.q.size(), std::size_t(nt * na));
  const double dt = run.sim.dns.dt;
  const std::vector<int> sensor_order{2, 0, 1}, actuator_order{1, 0};

  // 1. controller and pumps replayed from the recorded sensor shears
  const control::StateSpace K = test_controller();
  const Eigen::MatrixXd &A = K.A, &B = K.B, &C = K.C, &D = K.D;
  const cfd::PumpModel pump;
  auto routed = [&](int n) {
    Eigen::VectorXd y(3);
    for (int i = 0; i < 3; ++i) y(i) = run.y[std::size_t(n) * ns + sensor_order[i]];
    return y;
  };
  // z = [x (2); x_q (2)], x_q of controller output o drives actuator actuator_order[o]
  auto rhs = [&](const Eigen::VectorXd& z, const Eigen::VectorXd& y) {
    Eigen::VectorXd dz(4);
    const Eigen::VectorXd x = z.head(2), uk = C * x + D * y;
    dz.head(2) = A * x + B * y;
    dz.tail(2) = pump.a * z.tail(2) + pump.b * uk;
    return dz;
  };
  Eigen::VectorXd z = Eigen::VectorXd::Zero(4);
  double err_u = 0, err_q = 0, size_u = 0, size_q = 0;
  for (int n = 0; n < nt; ++n) {
    const Eigen::VectorXd y = routed(n), uk = C * z.head(2) + D * y, qk = pump.c * z.tail(2);
    for (int o = 0; o < 2; ++o) {
      const int a = actuator_order[o];
      err_u = std::max(err_u, std::abs(run.u[std::size_t(n) * na + a] - uk(o)));
      err_q = std::max(err_q, std::abs(run.q[std::size_t(n) * na + a] - qk(o)));
      size_u = std::max(size_u, std::abs(uk(o)));
      size_q = std::max(size_q, std::abs(qk(o)));
    }
    if (n + 1 == nt) break;
    const Eigen::VectorXd y1 = routed(n + 1);
    const int sub = 20;
    const double h = dt / sub;
    for (int k = 0; k < sub; ++k) {  // RK4, y linear over the step
      auto yat = [&](double f) { return Eigen::VectorXd((1 - f) * y + f * y1); };
      const double f0 = double(k) / sub, fm = (k + 0.5) / sub, f1 = (k + 1.0) / sub;
      const Eigen::VectorXd k1 = rhs(z, yat(f0)), k2 = rhs(z + 0.5 * h * k1, yat(fm)),
                            k3 = rhs(z + 0.5 * h * k2, yat(fm)), k4 = rhs(z + h * k3, yat(f1));
      z += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
  }
  std::printf("controller replayed from the recorded shears: max |u - u_rec| / max |u| = %.2e (max |u| %.2e), "
              "max |q - q_rec| / max |q| = %.2e (max |q| %.2e)\n", err_u / size_u, size_u, err_q / size_q, size_q);
  EXPECT_GT(size_q, 1e-6);           // measured 8.4e-6: the controller drives the pumps
  EXPECT_LT(err_u, 5e-13 * size_u);  // measured 5.2e-14
  EXPECT_LT(err_q, 5e-12 * size_q);  // measured 4.9e-13

  // 2. the flow replayed open loop with the recorded q on the named panels
  cfd::ChannelDns dns(run.sim.dns);
  stability::OrrSommerfeld os(run.sim.dns.re, stability::OrrSommerfeldOptions{run.sim.os_n});
  const std::vector<cfd::InflowMode> modes{
      cfd::inflow_mode(os.spatial_mode_for_alpha_r(1.0), dns.y(), std::polar(1e-4, run.sim.inflow_phase[0]))};
  dns.set_inflow(modes);
  dns.set_state(cfd::mode_field(dns, modes, 0.0), 0.0);
  std::vector<Eigen::VectorXd> shapes;
  for (const auto& g : run.sim.actuators) shapes.push_back(cfd::panel_pair_shape(dns, g));
  const auto probe = dns.wall_probe(run.sim.sensor_x);
  double err_y = 0, size_y = 0;
  for (int n = 0; n < nt; ++n) {
    const Eigen::VectorXd y = dns.wall_shear_at(probe);
    for (int s = 0; s < ns; ++s) {
      err_y = std::max(err_y, std::abs(y(s) - run.y[std::size_t(n) * ns + s]));
      size_y = std::max(size_y, std::abs(y(s)));
    }
    if (n + 1 == nt) break;
    Eigen::VectorXd g = Eigen::VectorXd::Zero(dns.nx());
    for (int a = 0; a < na; ++a) g += run.q[std::size_t(n + 1) * na + a] * shapes[std::size_t(a)];
    dns.set_lower_wall(g);
    dns.step();
  }
  std::printf("flow replayed open loop with the recorded q: max |y - y_rec| / max |y| = %.2e (max |y| %.2e)\n",
              err_y / size_y, size_y);
  EXPECT_LT(err_y, 1e-11 * size_y);  // measured 1.2e-12

  // 3. the loop acts, and the routing matters
  const LoopRun open = run_loop("open", "none", "");
  const LoopRun swapped = run_loop("swapped", "statespace", "[0, 1]");
  double d_open = 0, d_swap = 0;
  for (std::size_t i = 0; i < run.y.size(); ++i) {
    d_open = std::max(d_open, std::abs(run.y[i] - open.y[i]));
    d_swap = std::max(d_swap, std::abs(run.y[i] - swapped.y[i]));
  }
  double s_open = 0, s_swap = 0;
  for (std::size_t i = 0; i < run.y.size(); ++i) s_open = std::max(s_open, std::abs(open.y[i])), s_swap = std::max(s_swap, std::abs(swapped.y[i]));
  std::printf("max |y - y_uncontrolled| %.2e, max |y - y_actuators_swapped| %.2e (max |y| %.2e, uncontrolled %.2e, swapped %.2e)\n", d_open, d_swap,
              size_y, s_open, s_swap);
  EXPECT_GT(d_open, 0.1 * size_y);  // measured 0.35
  EXPECT_GT(d_swap, 0.1 * size_y);  // measured 0.53
}
