// libFuzzer target: restarting a simulation from a checkpoint (hinflow simulate --restart).
// A tiny simulation (16 x 9 grid, a sensor-to-panel gain loop) writes a real checkpoint once;
// each input changes it (h5_mutator.hpp: datasets dropped, resized, retyped, renamed, filled
// with NaN/Inf/huge numbers, groups in their place) and the run restarts from it and goes on
// for two steps. Only InputError is an acceptable failure: a damaged or foreign checkpoint must
// never reach the solver.
// Seeds: tests/fuzz/corpus/h5_checkpoint (the empty input is the untouched checkpoint).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

#include "h5_mutator.hpp"
#include "hinflow/cfd/simulate.hpp"
#include "hinflow/io/error.hpp"
#include "hinflow/io/h5.hpp"

using hinflow::fuzz::H5Object;

namespace {

const char* kConfig =
    "[cfd]\nre = 1e4\ndt = 0.05\nt_end = 0.2\nlength = 6.283185307179586\nthreads = 1\n"
    "[cfd.grid]\nnx = 16\nny = 9\n[cfd.fringe]\nlength = 3.141592653589793\n"
    "[cfd.actuators]\nx0 = [3.0]\n[cfd.sensors]\nx = [1.0, 5.0]\n"
    "[cfd.control]\ntype = \"gain\"\nsensor_order = [1]\nactuator_order = [0]\n"
    "[cfd.output]\nseries_every = 1\nwall_times = [0.1]\nfield_times = []\n";

struct Setup {
  std::string dir, checkpoint, out;
  hinflow::cfd::SimulationConfig restart_cfg;
  std::vector<H5Object> tmpl;
  std::vector<std::string> names;
};

const Setup& setup() {
  static const Setup s = [] {
    using namespace hinflow;
    Setup st;
    st.dir = (std::filesystem::temp_directory_path() / ("hinflow_fuzz_ckpt_" + std::to_string(::getpid()))).string();
    st.checkpoint = st.dir + "/fuzzed.h5";
    st.out = st.dir + "/out";
    io::Config c = io::Config::from_string(kConfig, "fuzz.toml");
    cfd::RunOptions opt;
    opt.out_dir = st.dir + "/first";
    opt.progress = false;
    cfd::run_simulation(cfd::read_simulation_config(c), opt, "");
    c.set("cfd.t_end=0.3");
    st.restart_cfg = cfd::read_simulation_config(c);
    // the template: every dataset of the checkpoint the run wrote
    io::H5Reader r(opt.out_dir + "/checkpoint.h5");
    for (const char* n : {"/t", "/step", "/have_prev", "/last_bdf2", "/g", "/loop/state", "/loop/y_prev",
                          "/loop/have_prev", "/series/t", "/series/y", "/series/q", "/series/u", "/series/wall_t",
                          "/series/wall_tau", "/series/wall_v", "/series/vmax", "/series/taumax"}) {
      st.names.push_back(n);
      if (!r.exists(n)) continue;
      auto d = r.dims(n);
      st.tmpl.push_back(fuzz::real_object(n, {d.begin(), d.end()}, r.read(n)));
    }
    for (const char* n : {"/psih", "/zetah_prev", "/nh_prev"}) {
      st.names.push_back(n);
      auto d = r.dims(n);
      H5Object o;
      o.kind = H5Object::Complex;
      o.name = n;
      o.dims = {d.begin(), d.end()};
      for (auto z : r.read_complex(n)) o.values.push_back(z.real()), o.values.push_back(z.imag());
      st.tmpl.push_back(o);
    }
    return st;
  }();
  return s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hinflow;
  if (size > 4096) return -1;
  const Setup& s = setup();
  std::vector<H5Object> objs = s.tmpl;
  FuzzedDataProvider in(data, size);
  fuzz::mutate(objs, in, s.names);
  fuzz::write_h5(objs, s.checkpoint);
  cfd::RunOptions opt;
  opt.out_dir = s.out;
  opt.restart = s.checkpoint;
  opt.progress = false;
  try {
    (void)cfd::run_simulation(s.restart_cfg, opt, "");
  } catch (const InputError&) {
  }
  return 0;
}
