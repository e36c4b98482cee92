// A Reynolds number that drifts during a run (cfd.reynolds_drift) and a controller scheduled on it
// (cfd.control.type = "scheduled"):
//   1. ChannelDns::set_reynolds(re2) and stepping on equals a solver constructed at re2 from the
//      same state (both kernels);
//   2. a drift whose points all hold the same Re equals the run without a drift at that Re, bit for bit;
//   3. a scheduled controller with one member equals type statespace with its file, bit for bit;
//   4. a drifting, switching run stopped half way and restarted from its checkpoint equals the
//      straight run bit for bit (series, Re history, active member, switch times, final state);
//   5. at a switch the pump input u is continuous with bumpless transfer (and with warm_bumpless)
//      and jumps without it;
//   6. interpolated (method "interpolate"): at a member's design Re it is that member (type
//      statespace with its file), and while Re drifts across the members u has no step that stands
//      out from its neighbours; it restarts bit for bit (in 4).
// Tiny grids (96 x 25); deterministic (no random input).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "hinflow/cfd/actuation.hpp"
#include "hinflow/cfd/disturbance.hpp"
#include "hinflow/cfd/simulate.hpp"
#include "hinflow/control/statespace.hpp"
#include "hinflow/io/config.hpp"
#include "hinflow/io/h5.hpp"
#include "hinflow/io/json.hpp"
#include "hinflow/stability/orr_sommerfeld.hpp"

using namespace hinflow;
namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;

namespace {

// Two small stable controllers (2 sensors -> 2 actuators) with different C: their outputs differ
// by O(1) of their size for the same state history, so a cold switch is visible.
control::StateSpace member(int which) {
  Eigen::MatrixXd A(2, 2), B(2, 2), C(2, 2), D(2, 2);
  A << -0.5, 0.0, 0.1, -0.8;
  B << 2e-4, -1e-4, -4e-5, 1.5e-4;
  C << 0.3, -0.1, 0.05, 0.2;
  D << 1e-6, -5e-6, 2e-7, 8e-6;
  if (which == 1) {
    A << -0.6, 0.05, 0.0, -0.7;
    C << -0.2, 0.25, 0.15, -0.1;
    D << -2e-6, 3e-6, 1e-6, -4e-6;
  }
  return {A, B, C, D};
}

struct DriftRun {
  fs::path dir;
  cfd::RunResult res;
  io::Json summary;
};

const char* kBase =
    "[cfd]\nre = 1e4\ndt = 0.05\nlength = 31.41592653589793\nthreads = 1\n"
    "[cfd.grid]\nnx = 96\nny = 25\n[cfd.fringe]\nlength = 12.566370614359172\n"
    "[cfd.inflow]\nalpha_r = [1.0]\namplitude = [1e-4]\nos_n = 60\n"
    "[cfd.actuators]\nx0 = [10.0, 16.3]\n[cfd.sensors]\nx = [5.0, 18.0]\n";

fs::path test_dir(const std::string& tag) {
  const auto dir = fs::temp_directory_path() / ("hinflow_cfd_test_drift_" + tag);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Runs kBase with `extra` into dir/out; extra starts with the t_end line (a key of [cfd], put there),
// then its tables; restart: a checkpoint to continue from.
DriftRun run(const fs::path& dir, const std::string& extra, const std::string& restart = "") {
  const std::size_t eol = extra.find('\n') + 1;
  auto cfg = io::Config::from_string("[cfd]\n" + extra.substr(0, eol) + std::string(kBase).substr(6) + extra.substr(eol));
  const cfd::SimulationConfig sim = cfd::read_simulation_config(cfg);
  cfg.check_unknown({"cfd"}, {"cfd"});
  cfd::RunOptions opt;
  opt.out_dir = (dir / "out").string();
  opt.progress = false;
  opt.restart = restart;
  DriftRun r;
  r.dir = dir / "out";
  r.res = cfd::run_simulation(sim, opt, cfg.resolved_toml());
  EXPECT_FALSE(r.res.diverged) << r.res.message;
  r.summary = io::read_json((r.dir / "summary.json").string());
  return r;
}

std::string controller_files(const fs::path& dir) {
  control::write_statespace_mat((dir / "K0.mat").string(), member(0), "");
  control::write_statespace_mat((dir / "K1.mat").string(), member(1), "");
  return (dir / "K0.mat").string();
}

std::string scheduled(const fs::path& dir, const std::string& transfer) {
  return "[cfd.control]\ntype = \"scheduled\"\n[cfd.control.schedule]\nfiles = [\"" + (dir / "K0.mat").string() +
         "\", \"" + (dir / "K1.mat").string() + "\"]\nre = [9000.0, 11000.0]\noutside = \"nearest\"\ntransfer = \"" +
         transfer + "\"\n";  // the drift runs 8000 .. 12000: outside the members, the nearest runs
}

std::string interpolated(const fs::path& dir) {
  return scheduled(dir, "auto") + "method = \"interpolate\"\n";
}

// Largest |a - b| over the datasets of two HDF5 files (-1: a shape differs or a dataset is missing).
double max_diff(const fs::path& a, const fs::path& b, const std::vector<std::string>& names) {
  io::H5Reader x(a.string()), y(b.string());
  double d = 0;
  for (const auto& n : names) {
    if (!x.exists(n) || !y.exists(n)) return -1;
    if (n == "/psih" || n == "/zetah_prev" || n == "/nh_prev") {  // complex
      const Eigen::MatrixXcd u = x.read_complex_matrix(n), v = y.read_complex_matrix(n);
      if (u.rows() != v.rows() || u.cols() != v.cols()) return -1;
      d = std::max(d, (u - v).cwiseAbs().maxCoeff());
      continue;
    }
    const auto u = x.read(n), v = y.read(n);
    if (u.size() != v.size()) return -1;
    for (std::size_t i = 0; i < u.size(); ++i) d = std::max(d, std::abs(u[i] - v[i]));
  }
  return d;
}

const std::vector<std::string> kSeries{"/series/t", "/series/sensor_shear", "/series/q", "/series/u", "/series/re",
                                       "/series/max_abs_wall_velocity", "/wall/shear", "/wall/v"};

}  // namespace

// 1. The operators rebuilt by set_reynolds are the operators of a solver built at that Re: stepping on
// from the same state gives the same answer (the same code builds them from the same numbers), for
// SBDF2 steps (rebuilt at once) and for an SBDF1 start-up step after set_state (rebuilt when first
// needed), with both kernels and the sparse-LU baseline.
TEST(ReynoldsDrift, SetReynoldsEqualsSolverBuiltAtTheNewRe) {
  for (const int variant : {0, 1, 2}) {
    const auto kernel = variant == 0 ? cfd::StepKernel::Fast : cfd::StepKernel::Reference;
    const char* name = variant == 0 ? "fast" : variant == 1 ? "reference" : "sparse-LU";
    cfd::DnsOptions o;
    o.re = 8000, o.dt = 0.05, o.nx = 96, o.ny = 25, o.length = 10 * kPi, o.fringe.length = 4 * kPi, o.threads = 1;
    o.kernel = kernel;
    if (variant == 2) o.implicit = cfd::ImplicitSolve::SparseLu;
    cfd::ChannelDns a(o);
    stability::OrrSommerfeld os(8000, stability::OrrSommerfeldOptions{60});
    const std::vector<cfd::InflowMode> modes{cfd::inflow_mode(os.spatial_mode_for_alpha_r(1.0), a.y(), {1e-4, 0})};
    a.set_inflow(modes);
    a.set_state(cfd::mode_field(a, modes, 0.0), 0.0);
    for (int n = 0; n < 30; ++n) a.step();
    a.set_reynolds(12000);
    cfd::DnsOptions o2 = o;
    o2.re = 12000;
    cfd::ChannelDns b(o2);
    b.set_inflow(modes);
    b.restore(a.state());
    for (int n = 0; n < 30; ++n) a.step(), b.step();
    const double d = (a.psi_hat() - b.psi_hat()).cwiseAbs().maxCoeff(), s = a.psi_hat().cwiseAbs().maxCoeff();
    // an SBDF1 start-up step (and its wall response) at the new Re
    cfd::ChannelDns::State sa = a.state();
    sa.have_prev = false;
    a.restore(sa);
    b.restore(sa);
    const Eigen::VectorXd g = 1e-5 * a.x().array().sin().matrix();
    const double dw = (a.wall_shear_response(g, false, {}) - b.wall_shear_response(g, false, {})).cwiseAbs().maxCoeff();
    for (int n = 0; n < 5; ++n) a.step(), b.step();
    const double d1 = (a.psi_hat() - b.psi_hat()).cwiseAbs().maxCoeff();
    std::printf("%s: set_reynolds(12000) after 30 steps at 8000, 30 more: max |psi_hat - psi_hat(built at "
                "12000)| = %.3e (max |psi_hat| %.3e); SBDF1 restart + 5 steps %.3e, SBDF1 wall response %.3e\n",
                name, d, s, d1, dw);
    EXPECT_LE(d, 1e-15 * s);   // measured 0 (bit-identical)
    EXPECT_LE(d1, 1e-15 * s);  // measured 0
    EXPECT_EQ(dw, 0.0);        // measured 0
    EXPECT_EQ(a.reynolds(), 12000.0);
    // and the change matters: a solver that stayed at 8000 differs
    cfd::ChannelDns c(o);
    c.set_inflow(modes);
    c.set_state(cfd::mode_field(c, modes, 0.0), 0.0);
    for (int n = 0; n < 60; ++n) c.step();
    c.restore(sa);
    for (int n = 0; n < 5; ++n) c.step();
    const double dc = (a.psi_hat() - c.psi_hat()).cwiseAbs().maxCoeff();
    std::printf("  against a solver that stayed at Re = 8000: %.3e\n", dc);
    EXPECT_GT(dc, 1e-6 * s);
  }
}

TEST(ReynoldsDrift, PiecewiseLinear) {
  cfd::ReynoldsDrift d;
  EXPECT_EQ(d.at(3.0, 7000.0), 7000.0);
  d.times = {1.0, 3.0, 5.0};
  d.re = {8000, 12000, 8000};
  EXPECT_EQ(d.at(0.0, 1.0), 8000.0);
  EXPECT_EQ(d.at(2.0, 1.0), 10000.0);
  EXPECT_EQ(d.at(3.0, 1.0), 12000.0);
  EXPECT_EQ(d.at(4.5, 1.0), 9000.0);
  EXPECT_EQ(d.at(9.0, 1.0), 8000.0);
}

// 2. A drift that does not move equals no drift (at the drift's Re, not cfd.re: cfd.re is replaced).
TEST(ReynoldsDrift, ConstantDriftEqualsNoDrift) {
  const auto dir = test_dir("const");
  controller_files(dir);
  const std::string ctl = "[cfd.control]\ntype = \"statespace\"\nfile = \"" + (dir / "K0.mat").string() + "\"\n";
  const std::string out = "[cfd.output]\nseries_every = 1\nwall_times = [4.0]\nfield_times = []\n";
  const DriftRun a = run(dir / "a", "t_end = 4.0\n" + ctl + out);  // cfd.re = 1e4
  const DriftRun b = run(dir / "b",
                    "t_end = 4.0\n[cfd.reynolds_drift]\ntimes = [0.0, 2.0, 5.0]\nre = [1e4, 1e4, 1e4]\ntolerance = 0.0\n" +
                        ctl + out);
  const DriftRun c = run(dir / "c", "t_end = 4.0\n[cfd.reynolds_drift]\ntimes = [1.0]\nre = [1e4]\n" + ctl + out);
  const double dab = max_diff(a.dir / "simulation.h5", b.dir / "simulation.h5", kSeries);
  const double dac = max_diff(a.dir / "simulation.h5", c.dir / "simulation.h5", kSeries);
  const double dck = max_diff(a.dir / "checkpoint.h5", b.dir / "checkpoint.h5", {"/psih", "/loop/state"});
  std::printf("constant drift against no drift: series max diff %.3e (3 points), %.3e (1 point), state %.3e; "
              "operator updates %ld\n", dab, dac, dck, long(b.summary["reynolds"]["operator_updates"]));
  EXPECT_EQ(dab, 0.0);
  EXPECT_EQ(dac, 0.0);
  EXPECT_EQ(dck, 0.0);
  EXPECT_EQ(long(b.summary["reynolds"]["operator_updates"]), 0);
  fs::remove_all(dir);
}

// 3. One member equals type statespace with its file, also while Re drifts.
TEST(ScheduledControl, OneMemberEqualsStatespace) {
  const auto dir = test_dir("one");
  const std::string k0 = controller_files(dir);
  const std::string rest = "t_end = 4.0\n[cfd.reynolds_drift]\ntimes = [0.0, 4.0]\nre = [9000.0, 11000.0]\n"
                           "[cfd.output]\nseries_every = 1\nwall_times = [4.0]\nfield_times = []\n";
  const DriftRun a = run(dir / "a", rest + "[cfd.control]\ntype = \"statespace\"\nfile = \"" + k0 + "\"\n");
  const DriftRun b = run(dir / "b", rest + "[cfd.control]\ntype = \"scheduled\"\n[cfd.control.schedule]\nfiles = [\"" + k0 +
                                   "\"]\nre = [10000.0]\noutside = \"nearest\"\n");  // one member: every other Re is outside
  const double d = max_diff(a.dir / "simulation.h5", b.dir / "simulation.h5", kSeries);
  const double dk = max_diff(a.dir / "checkpoint.h5", b.dir / "checkpoint.h5", {"/psih", "/loop/state", "/loop/y_prev"});
  double umax = 0;
  for (double v : io::H5Reader((a.dir / "simulation.h5").string()).read("/series/u")) umax = std::max(umax, std::abs(v));
  std::printf("scheduled (1 member) against statespace: series max diff %.3e, state %.3e (max |u| %.3e, operator "
              "updates %ld)\n", d, dk, umax, long(a.summary["reynolds"]["operator_updates"]));
  EXPECT_EQ(d, 0.0);
  EXPECT_EQ(dk, 0.0);
  EXPECT_GT(umax, 0.0);
  EXPECT_GT(long(a.summary["reynolds"]["operator_updates"]), 10);
  fs::remove_all(dir);
}

// 4. Stop half way, restart, compare: the drift (operators, inlet modes, implicit coupling) and the
// scheduler (active member, switch history, the members' states) are restored exactly.
TEST(ScheduledControl, DriftingSwitchingRunRestartsBitIdentically) {
  for (const std::string transfer : {"bumpless", "warm", "interpolate"}) {
    const auto dir = test_dir("restart_" + transfer);
    controller_files(dir);
    const bool interp = transfer == "interpolate";
    const std::string ctl = interp ? interpolated(dir) : scheduled(dir, transfer);
    // 8000 -> 12000 -> 8000 over 8 time units: switches up near t = 2.1 (Re > 10000 (1 + 1 %)) and down near t = 6.1
    const std::string drift = "[cfd.reynolds_drift]\ntimes = [0.0, 4.0, 8.0]\nre = [8000.0, 12000.0, 8000.0]\n";
    const std::string out = "[cfd.output]\nseries_every = 1\nwall_times = [3.0, 8.0]\nfield_times = []\n";
    const DriftRun straight = run(dir / "straight", "t_end = 8.0\n" + drift + ctl + out);
    const DriftRun half = run(dir / "half", "t_end = 4.0\n" + drift + ctl + out);
    const DriftRun cont = run(dir / "cont", "t_end = 8.0\n" + drift + ctl + out, (half.dir / "checkpoint.h5").string());
    std::vector<std::string> names = kSeries;
    names.push_back("/series/active_member");
    const double ds = max_diff(straight.dir / "simulation.h5", cont.dir / "simulation.h5", names);
    const double dk = max_diff(straight.dir / "checkpoint.h5", cont.dir / "checkpoint.h5",
                               {"/psih", "/zetah_prev", "/nh_prev", "/g", "/loop/state", "/loop/y_prev",
                                "/drift/re_operator", "/drift/updates", "/schedule/active", "/schedule/switch_t",
                                "/schedule/member0/state", "/schedule/member1/state"});
    const auto& sw = straight.summary["schedule"]["switch_times"];
    std::printf("%s: restart at t = 4 against the straight run: series max diff %.3e, state %.3e; switches at",
                transfer.c_str(), ds, dk);
    for (const auto& t : sw) std::printf(" %.2f", double(t));
    std::printf("; operator updates %ld\n", long(straight.summary["reynolds"]["operator_updates"]));
    EXPECT_EQ(ds, 0.0);
    EXPECT_EQ(dk, 0.0);
    if (interp) {
      EXPECT_EQ(sw.size(), 0u);  // nothing switches
      EXPECT_EQ(straight.summary["schedule"]["method"].get<std::string>(), "interpolate");
      fs::remove_all(dir);
      continue;
    }
    ASSERT_EQ(sw.size(), 2u);  // up once, down once
    EXPECT_TRUE(double(sw[0]) < 4.0 && double(sw[1]) > 4.0);  // one before the restart, one after
    EXPECT_EQ(straight.summary["schedule"]["switch_times"], cont.summary["schedule"]["switch_times"]);
    EXPECT_EQ(straight.summary["reynolds"]["operator_updates"], cont.summary["reynolds"]["operator_updates"]);
    fs::remove_all(dir);
  }
}

// 5. The pump input at the switch: the change of u over the switching step, against the largest
// change over one of the 20 steps before it.
TEST(ScheduledControl, BumplessTransferKeepsThePumpInputContinuous) {
  const auto dir = test_dir("bump");
  controller_files(dir);
  const std::string drift = "[cfd.reynolds_drift]\ntimes = [0.0, 4.0]\nre = [8000.0, 12000.0]\n";
  const std::string out = "[cfd.output]\nseries_every = 1\nwall_times = [4.0]\nfield_times = []\n";
  double ratio[5] = {0, 0, 0, 0, 0}, jump[5] = {0, 0, 0, 0, 0}, size[5] = {0, 0, 0, 0, 0};
  const char* names[5] = {"bumpless", "none", "warm", "warm_bumpless", "auto"};
  for (int m = 0; m < 5; ++m) {
    const DriftRun r = run(dir / names[m], "t_end = 4.0\n" + drift + scheduled(dir, names[m]) + out);
    // the transfer used, in summary.json: auto is warm_bumpless for these stable members
    EXPECT_EQ(r.summary["schedule"]["transfer"].get<std::string>(), m == 4 ? std::string("warm_bumpless") : std::string(names[m]));
    io::H5Reader s((r.dir / "simulation.h5").string());
    const auto u = s.read("/series/u"), mem = s.read("/series/active_member");
    const std::size_t na = 2, nt = mem.size();
    std::size_t k = 1;
    while (k < nt && mem[k] == mem[k - 1]) ++k;
    ASSERT_LT(k, nt) << names[m] << ": no switch";
    ASSERT_GT(k, 21u);
    auto du = [&](std::size_t i) {
      double d = 0;
      for (std::size_t a = 0; a < na; ++a) d = std::max(d, std::abs(u[i * na + a] - u[(i - 1) * na + a]));
      return d;
    };
    double before = 0, after = 0;
    for (std::size_t i = k - 20; i < k; ++i) before = std::max(before, du(i));
    for (std::size_t i = k + 1; i < k + 21 && i < nt; ++i) after = std::max(after, du(i));
    for (std::size_t i = 0; i < k; ++i)
      for (std::size_t a = 0; a < na; ++a) size[m] = std::max(size[m], std::abs(u[i * na + a]));
    jump[m] = du(k);
    ratio[m] = jump[m] / std::max(before, after);
    std::printf("%s: switch at t = %.2f (sample %zu): |du| at the switch %.3e, largest |du| of the 20 steps before "
                "%.3e and after %.3e, ratio %.3f (max |u| before %.3e)\n",
                names[m], double(r.summary["schedule"]["switch_times"][0]), k, jump[m], before, after, ratio[m], size[m]);
  }
  // bumpless: the step across the switch moves u no more than the steps around it do
  EXPECT_LT(ratio[0], 2.0);           // measured 1.035 (|du| 5.6e-9 at the switch, 5.4e-9 after it; |u| 6.9e-8)
  // cold start (the check can fail): u jumps to D y, by about |u|
  EXPECT_GT(ratio[1], 10.0);          // measured 26.1
  EXPECT_GT(jump[1], 0.5 * size[1]);  // measured 7.5e-8 against max |u| 6.9e-8
  // warm: the inactive member ran open loop on the sensors; its u differs (measured ratio 95)
  EXPECT_GT(ratio[2], 10.0);
  // warm, corrected at the switch: continuous again
  EXPECT_LT(ratio[3], 2.0);  // measured 1.035 (these members' C is square: the same state as bumpless)
  EXPECT_EQ(jump[4], jump[3]);  // auto is warm_bumpless, bit for bit
  fs::remove_all(dir);
}

// 6. Interpolation between the members: at a member's design Re the run is that member's (type
// statespace with its file: the same controller to rounding, since the interpolated loop sums the
// same terms in another order); while Re drifts from 8000 to 12000 across both members (9000,
// 11000) no step of u stands out: every |du| at most twice the largest of the 20 steps around it
// (the measure test 5 applies at a switch, where a cold start fails it).
TEST(ScheduledControl, InterpolationIsEachMemberAtItsReAndContinuousBetween) {
  const auto dir = test_dir("interp");
  const std::string k0 = controller_files(dir);
  const std::string out = "[cfd.output]\nseries_every = 1\nwall_times = [4.0]\nfield_times = []\n";
  // a drift of one point holds Re constant (test 2)
  auto constant_re = [](const std::string& re) { return "[cfd.reynolds_drift]\ntimes = [0.0]\nre = [" + re + "]\n"; };
  const std::string at9000 = constant_re("9000.0");
  const DriftRun a = run(dir / "a", "t_end = 4.0\n" + at9000 + out + "[cfd.control]\ntype = \"statespace\"\nfile = \"" + k0 + "\"\n");
  const DriftRun b = run(dir / "b", "t_end = 4.0\n" + at9000 + out + interpolated(dir));
  io::H5Reader sa((a.dir / "simulation.h5").string()), sb((b.dir / "simulation.h5").string());
  double du = 0, umax = 0;
  {
    const auto ua = sa.read("/series/u"), ub = sb.read("/series/u");
    ASSERT_EQ(ua.size(), ub.size());
    for (std::size_t i = 0; i < ua.size(); ++i) du = std::max(du, std::abs(ua[i] - ub[i])), umax = std::max(umax, std::abs(ua[i]));
  }
  const double dq = max_diff(a.dir / "simulation.h5", b.dir / "simulation.h5", {"/series/q", "/series/sensor_shear"});
  std::printf("interpolated at member 0's Re against type statespace: max |du| %.3e (max |u| %.3e), q and sensors %.3e\n",
              du, umax, dq);
  EXPECT_LT(du, 1e-12 * umax);  // measured 0: bit for bit on this case
  EXPECT_GT(umax, 0.0);
  // the drift: u continuous across the members (weights change at every operator update)
  const std::string drift = "[cfd.reynolds_drift]\ntimes = [0.0, 4.0]\nre = [8000.0, 12000.0]\n";
  const DriftRun c = run(dir / "c", "t_end = 4.0\n" + drift + interpolated(dir) + out);
  io::H5Reader sc((c.dir / "simulation.h5").string());
  const auto u = sc.read("/series/u"), mem = sc.read("/series/active_member");
  const std::size_t na = 2, nt = u.size() / na;
  auto step = [&](std::size_t i) {
    double d = 0;
    for (std::size_t k = 0; k < na; ++k) d = std::max(d, std::abs(u[i * na + k] - u[(i - 1) * na + k]));
    return d;
  };
  double worst = 0;
  std::size_t at = 0;
  for (std::size_t i = 11; i + 10 < nt; ++i) {  // against the 20 steps around it, as test 5 does at a switch
    double around = 0;
    for (std::size_t j = i - 10; j <= i + 10; ++j)
      if (j != i) around = std::max(around, step(j));
    const double r = step(i) / around;
    if (r > worst) worst = r, at = i;
  }
  std::printf("interpolated, Re 8000 -> 12000: operator updates %ld, largest |du| against the 20 steps around it %.3f (sample "
              "%zu of %zu); member of the largest weight %g at the start, %g at the end\n",
              long(c.summary["reynolds"]["operator_updates"]), worst, at, nt, mem.front(), mem.back());
  EXPECT_GT(long(c.summary["reynolds"]["operator_updates"]), 20);
  EXPECT_LT(worst, 2.0);  // measured 1.055
  EXPECT_EQ(mem.front(), 0.0);
  EXPECT_EQ(mem.back(), 1.0);
  EXPECT_EQ(c.summary["schedule"]["switch_times"].size(), 0u);
  // a blend zone of half the interval (cfd.control.schedule.blend = 0.5: 9500 .. 10500): at 9400
  // member 0 runs alone, at the midpoint the zone's weights are those of the whole-interval blend
  const std::string half = "blend = 0.5\n";
  const std::string at9400 = constant_re("9400.0"), at10000 = constant_re("10000.0");
  const DriftRun d = run(dir / "d", "t_end = 4.0\n" + at9400 + out + "[cfd.control]\ntype = \"statespace\"\nfile = \"" + k0 + "\"\n");
  const DriftRun e = run(dir / "e", "t_end = 4.0\n" + at9400 + out + interpolated(dir) + half);
  const DriftRun f = run(dir / "f", "t_end = 4.0\n" + at10000 + out + interpolated(dir));
  const DriftRun g = run(dir / "g", "t_end = 4.0\n" + at10000 + out + interpolated(dir) + half);
  const double dde = max_diff(d.dir / "simulation.h5", e.dir / "simulation.h5", kSeries);
  const double dfg = max_diff(f.dir / "simulation.h5", g.dir / "simulation.h5", kSeries);
  std::printf("blend 0.5: at 9400 against member 0 alone %.3e, at the midpoint against blend 1 %.3e\n", dde, dfg);
  EXPECT_EQ(dde, 0.0);
  EXPECT_EQ(dfg, 0.0);
  fs::remove_all(dir);
}
