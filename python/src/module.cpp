// hinflow._hinflow — the C++ stages for Python (pybind11). The Python package hinflow
// (python/hinflow/__init__.py) wraps these in the public API; see docs/python.md.
//
// Conventions
//   - Configurations arrive as a TOML path, a dict, or None (the defaults), plus a dict of dotted
//     overrides; they go through the same io::Config and schema as the CLI (app/schema.hpp), so a
//     bad key raises hinflow.InputError with the CLI's message.
//   - Matrices are numpy arrays. Results that C++ owns (frequency data, state-space matrices) are
//     returned as views into the C++ object (no copy), kept alive by it.
//   - Long calls (design, simulate, freqresp, synth, reduce, env steps) release the GIL; SIGINT and
//     SIGTERM stop them between steps as in the CLI, raised as KeyboardInterrupt.
#include <csignal>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <pybind11/complex.h>
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "hinflow/cfd/env.hpp"
#include "hinflow/cfd/simulate.hpp"
#include "hinflow/channel/freqresp.hpp"
#include "hinflow/control/hinf.hpp"
#include "hinflow/control/norms.hpp"
#include "hinflow/control/reduce_model.hpp"
#include "hinflow/control/statespace.hpp"
#include "hinflow/design/cascade.hpp"
#include "hinflow/design/design.hpp"
#include "hinflow/io/atomic.hpp"
#include "hinflow/io/config.hpp"
#include "hinflow/io/error.hpp"
#include "hinflow/io/interrupt.hpp"
#include "hinflow/io/json.hpp"
#include "hinflow/io/matfile.hpp"
#include "hinflow/io/progress.hpp"
#include "hinflow/io/version.hpp"
#include "hinflow/stability/orr_sommerfeld.hpp"
#include "hinflow/stability/schema.hpp"
#include "schema.hpp"  // app/: the program's configuration schema

namespace py = pybind11;
using namespace hinflow;

namespace {

// ---- configuration ----------------------------------------------------------------------------

std::string toml_value(py::handle v);

std::string toml_key(const std::string& k) {
  const bool bare = !k.empty() && k.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_-.") ==
                                      std::string::npos;
  return bare ? k : io::Json(k).dump();
}

std::string toml_value(py::handle v) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (PyIndex_Check(v.ptr()) && !PyFloat_Check(v.ptr())) return std::to_string(v.cast<long long>());
  if (py::isinstance<py::str>(v)) return io::Json(v.cast<std::string>()).dump();
  if (py::isinstance<py::dict>(v)) {
    std::string s = "{";
    bool first = true;
    for (auto [k, x] : v.cast<py::dict>()) {
      s += (first ? "" : ", ") + toml_key(py::str(k)) + " = " + toml_value(x);
      first = false;
    }
    return s + "}";
  }
  if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v) || py::hasattr(v, "tolist")) {
    py::object seq = py::hasattr(v, "tolist") ? v.attr("tolist")() : py::reinterpret_borrow<py::object>(v);
    if (!py::isinstance<py::list>(seq) && !py::isinstance<py::tuple>(seq)) return toml_value(seq);
    std::string s = "[";
    bool first = true;
    for (auto x : seq) {
      s += (first ? "" : ", ") + toml_value(x);
      first = false;
    }
    return s + "]";
  }
  if (PyNumber_Check(v.ptr())) {
    const double d = py::float_(py::reinterpret_borrow<py::object>(v)).cast<double>();
    if (std::isnan(d)) return "nan";
    if (std::isinf(d)) return d > 0 ? "inf" : "-inf";
    std::string s = fmt::format("{:.17g}", d);
    if (s.find_first_of(".e") == std::string::npos) s += ".0";
    return s;
  }
  throw InputError("configuration: cannot write a value of Python type " +
                   py::str(py::type::handle_of(v).attr("__name__")).cast<std::string>() + " as TOML");
}

/// config: None (defaults), a path (str or os.PathLike) or a dict (nested tables or dotted keys);
/// overrides: dotted key -> value, applied as --set. Validated by the program's schema.
io::Config make_config(const py::object& config, const py::dict& overrides) {
  io::Config cfg;
  if (config.is_none()) {
    cfg = io::Config::from_string("", "<defaults>");
  } else if (py::isinstance<py::dict>(config)) {
    std::string text;
    for (auto [k, v] : config.cast<py::dict>()) text += toml_key(py::str(k)) + " = " + toml_value(v) + "\n";
    cfg = io::Config::from_string(text, "<dict>");
  } else {
    const std::string path = py::str(py::module_::import("os").attr("fspath")(config));
    cfg = io::Config::from_file(path);
  }
  for (auto [k, v] : overrides) cfg.set(py::str(k).cast<std::string>() + "=" + toml_value(v));
  app::validate_config(cfg);
  return cfg;
}

py::object json_to_python(const io::Json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

// ---- long calls -------------------------------------------------------------------------------

/// SIGINT/SIGTERM handled as in the CLI for the duration of a call (the C++ loops check the flag
/// between steps), Python's handlers put back afterwards.
class InterruptScope {
 public:
  InterruptScope() : int_(std::signal(SIGINT, SIG_DFL)), term_(std::signal(SIGTERM, SIG_DFL)) {
    io::clear_stop_request();
    io::install_interrupt_handlers();
  }
  ~InterruptScope() {
    std::signal(SIGINT, int_);
    std::signal(SIGTERM, term_);
    io::clear_stop_request();
  }

 private:
  void (*int_)(int);
  void (*term_)(int);
};

template <class F>
auto long_call(bool progress, F&& f) {
  const bool quiet = io::Progress::is_quiet();
  io::Progress::set_quiet(!progress || quiet);
  InterruptScope scope;
  struct Restore {
    bool q;
    ~Restore() { io::Progress::set_quiet(q); }
  } restore{quiet};
  py::gil_scoped_release release;
  return f();
}

// ---- state-space models -----------------------------------------------------------------------

py::array view(const Eigen::MatrixXd& m, py::handle owner) {
  // column-major Eigen storage as a read-only Fortran-ordered numpy array over the same memory
  py::array a(py::dtype::of<double>(), {m.rows(), m.cols()},
              {long(sizeof(double)), long(sizeof(double) * std::max<Eigen::Index>(m.rows(), 1))}, m.data(), owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

py::array view(const std::vector<double>& v, py::handle owner) {
  return py::array_t<double>({v.size()}, {sizeof(double)}, v.data(), owner);
}

control::StateSpace statespace_from(const py::object& sys) {
  // a StateSpace, anything with A, B, C, D attributes (python-control), or a 4-tuple
  if (py::isinstance<control::StateSpace>(sys)) return sys.cast<control::StateSpace>();
  py::object a, b, c, d;
  if (py::hasattr(sys, "A") && py::hasattr(sys, "D")) {
    a = sys.attr("A"), b = sys.attr("B"), c = sys.attr("C"), d = sys.attr("D");
  } else if (py::isinstance<py::str>(sys) || py::hasattr(sys, "__fspath__")) {
    return control::read_statespace(py::str(py::module_::import("os").attr("fspath")(sys)));
  } else {
    auto t = sys.cast<py::tuple>();
    require(t.size() == 4, "a state-space model is (A, B, C, D), a StateSpace or a .mat/.h5 path");
    a = t[0], b = t[1], c = t[2], d = t[3];
  }
  auto mat = [](const py::object& o) {
    py::array_t<double, py::array::f_style | py::array::forcecast> m(o);
    if (m.ndim() == 0) return Eigen::MatrixXd(Eigen::MatrixXd::Constant(1, 1, *m.data()));
    if (m.ndim() == 1) return Eigen::MatrixXd(Eigen::Map<const Eigen::MatrixXd>(m.data(), 1, m.shape(0)));
    require(m.ndim() == 2, "state-space matrices must be 2-D");
    return Eigen::MatrixXd(Eigen::Map<const Eigen::MatrixXd>(m.data(), m.shape(0), m.shape(1)));
  };
  try {
    control::StateSpace g(mat(a), mat(b), mat(c), mat(d));
    g.check();
    return g;
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("inconsistent state-space model: ") + e.what());
  }
}

// ---- results ----------------------------------------------------------------------------------

struct DesignRun {
  design::DesignResult result;
  std::string toml;
};

struct SynthRun {
  control::HinfResult result;
};

// ---- state-space models
void bind_models(py::module_& m) {
  py::class_<control::StateSpace>(m, "StateSpace",
                                  "x' = A x + B u, y = C x + D u; A, B, C, D are read-only numpy views")
      .def(py::init([](const py::object& a, const py::object& b, const py::object& c, const py::object& d) {
             return statespace_from(py::make_tuple(a, b, c, d));
           }),
           py::arg("A"), py::arg("B"), py::arg("C"), py::arg("D"))
      .def_property_readonly("A", [](py::object s) { return view(s.cast<control::StateSpace&>().A, s); })
      .def_property_readonly("B", [](py::object s) { return view(s.cast<control::StateSpace&>().B, s); })
      .def_property_readonly("C", [](py::object s) { return view(s.cast<control::StateSpace&>().C, s); })
      .def_property_readonly("D", [](py::object s) { return view(s.cast<control::StateSpace&>().D, s); })
      .def_property_readonly("states", &control::StateSpace::states)
      .def_property_readonly("inputs", &control::StateSpace::inputs)
      .def_property_readonly("outputs", &control::StateSpace::outputs)
      .def("__call__", &control::StateSpace::eval, py::arg("s"), "G(s) = C (sI - A)^-1 B + D")
      .def("__iter__",
           [](py::object s) {
             return py::iter(py::make_tuple(s.attr("A"), s.attr("B"), s.attr("C"), s.attr("D")));
           })
      .def("__repr__", [](const control::StateSpace& g) {
        return fmt::format("<hinflow.StateSpace: {} states, {} inputs, {} outputs>", g.states(), g.inputs(),
                           g.outputs());
      });
  m.def("as_statespace", &statespace_from, py::arg("sys"),
        "A StateSpace from (A, B, C, D), an object with A, B, C, D (python-control) or a .mat/.h5 path.");
  m.def("read_statespace", [](const std::string& path) { return control::read_statespace(path); }, py::arg("path"));
  m.def(
      "mat_scalar",
      [](const std::string& path, const std::string& name) -> std::optional<double> {
        io::MatReader r(path);
        if (!r.has(name)) return std::nullopt;
        return r.scalar(name);
      },
      py::arg("path"), py::arg("name"), "A scalar variable of a .mat file (None when absent).");
  m.def(
      "write_statespace",
      [](const py::object& sys, const std::string& path) {
        const auto g = statespace_from(sys);
        const std::string toml = io::Config::from_string("", "<python>").resolved_toml();
        const bool h5 = path.size() > 3 && (path.ends_with(".h5") || path.ends_with(".hdf5"));
        if (h5) control::write_statespace_h5(path, g, toml, {});
        else control::write_statespace_mat(path, g, toml, {});
      },
      py::arg("sys"), py::arg("path"), "Writes A, B, C, D with provenance (.mat for MATLAB/Octave, or .h5).");
}

// ---- stability
void bind_stability(py::module_& m) {
  py::class_<stability::OsMode>(m, "OsMode")
      .def_readonly("alpha", &stability::OsMode::alpha)
      .def_readonly("omega", &stability::OsMode::omega)
      .def_property_readonly("c", [](const stability::OsMode& md) { return md.omega / md.alpha; })
      .def_property_readonly("growth_per_2pi", &stability::OsMode::growth_per_2pi)
      .def("phi", &stability::OsMode::phi, py::arg("y"), py::arg("deriv") = 0, "the eigenfunction at y in [-1, 1]");
  py::class_<stability::OrrSommerfeld>(m, "OrrSommerfeld")
      .def(py::init([](const py::object& config, const py::dict& overrides) {
             io::Config cfg = make_config(config, overrides);
             const auto oc = stability::read_os_config(cfg);
             return stability::OrrSommerfeld(oc.re, oc.options);
           }),
           py::arg("config") = py::none(), py::arg("overrides") = py::dict())
      .def_property_readonly("re", &stability::OrrSommerfeld::re)
      .def_property_readonly("n", &stability::OrrSommerfeld::n)
      .def("temporal_mode", &stability::OrrSommerfeld::temporal_mode, py::arg("alpha"))
      .def("spatial_mode", &stability::OrrSommerfeld::spatial_mode, py::arg("omega"))
      .def("spatial_mode_for_alpha_r", &stability::OrrSommerfeld::spatial_mode_for_alpha_r, py::arg("alpha_r"))
      .def("temporal_spectrum", &stability::OrrSommerfeld::temporal_spectrum, py::arg("alpha"))
      .def("spatial_spectrum", &stability::OrrSommerfeld::spatial_spectrum, py::arg("omega"))
      .def("neutral_frequencies", &stability::OrrSommerfeld::neutral_frequencies, py::arg("omega_min") = 0.05,
           py::arg("omega_max") = 0.6);
}

// ---- channel
void bind_channel(py::module_& m) {
  py::class_<channel::FrequencyResponseData>(m, "FrequencyResponse",
                                             "G_uz(j omega_k, x_p - x0): omega (K), x (P), G (K x P, complex)")
      .def_property_readonly("omega",
                             [](py::object s) { return view(s.cast<channel::FrequencyResponseData&>().omega, s); })
      .def_property_readonly("x",
                             [](py::object s) { return view(s.cast<channel::FrequencyResponseData&>().x, s); })
      .def_property_readonly("G", [](py::object s) {
        auto& d = s.cast<channel::FrequencyResponseData&>();
        using cd = std::complex<double>;
        return py::array_t<cd>({d.G.rows(), d.G.cols()}, {long(sizeof(cd)), long(sizeof(cd) * d.G.rows())},
                               d.G.data(), s);
      });
  m.def(
      "freqresp",
      [](const py::object& config, const py::dict& overrides, const std::string& out, bool progress) {
        io::Config cfg = make_config(config, overrides);
        auto params = channel::read_model_parameters(cfg);
        auto job = channel::read_freqresp_job(cfg);
        const std::string toml = cfg.resolved_toml();
        return long_call(progress, [&] {
          channel::ChannelModel model(params);
          auto data = channel::frequency_response(model, job.omega, job.options);
          if (!out.empty()) channel::write_frequency_response(out, data, model, job.options.method, toml);
          return data;
        });
      },
      py::arg("config") = py::none(), py::arg("overrides") = py::dict(), py::arg("out") = "",
      py::arg("progress") = true);
}

// ---- control
void bind_control(py::module_& m) {
  m.def(
      "hinfnorm",
      [](const py::object& sys) {
        const auto g = statespace_from(sys);
        const auto r = control::hinf_norm(g);
        py::dict d;  // the keys of `hinflow hinfnorm --json`
        d["hinf_norm"] = r.stable ? r.norm : std::numeric_limits<double>::infinity();
        d["linf_norm"] = r.norm;
        d["peak_frequency"] = r.peak_frequency;
        d["stable"] = r.stable;
        d["order"] = g.states();
        return d;
      },
      py::arg("sys"));
  py::class_<SynthRun>(m, "SynthResult")
      .def_property_readonly("controller", [](const SynthRun& s) { return s.result.controller; })
      .def_property_readonly("closed_loop", [](const SynthRun& s) { return s.result.closed_loop; })
      .def_property_readonly("gamma", [](const SynthRun& s) { return s.result.gamma; })
      .def_property_readonly("gamma_lower", [](const SynthRun& s) { return s.result.gamma_lower; })
      .def_property_readonly("closed_loop_norm", [](const SynthRun& s) { return s.result.closed_loop_norm; })
      .def_property_readonly("closed_loop_stable", [](const SynthRun& s) { return s.result.closed_loop_stable; })
      .def_property_readonly("iterations", [](const SynthRun& s) { return s.result.iterations; });
  m.def(
      "synth",
      [](const py::object& plant, int nmeas, int ncon, double gamma_tol, double gamma_max) {
        require(gamma_tol > 0 && gamma_tol < 1, "gamma_tol must lie in (0, 1)");
        require(gamma_max > 0, "gamma_max must be positive");
        const auto p = statespace_from(plant);
        control::HinfOptions o;
        o.gamma_tolerance = gamma_tol;
        o.gamma_max = gamma_max;
        return long_call(false, [&] { return SynthRun{control::hinf_synthesis(p, nmeas, ncon, o)}; });
      },
      py::arg("plant"), py::arg("nmeas"), py::arg("ncon"), py::arg("gamma_tol") = 1e-4, py::arg("gamma_max") = 1e8);
  m.def(
      "reduce",
      [](const py::object& model, int order, const std::string& method, const py::object& plant, int nmeas, int ncon,
         double gamma_p, const std::vector<double>& levels, int refine, bool progress) {
        control::ReduceRequest q;
        q.method = control::parse_reduction_method(method);
        q.order = order;
        q.gamma_p = gamma_p;
        q.levels = levels;
        q.refine = refine;
        if (!plant.is_none()) {
          q.plant = statespace_from(plant);
          q.has_plant = true;
          q.nmeas = nmeas;
          q.ncon = ncon;
        }
        const auto g = statespace_from(model);
        const auto o = long_call(progress, [&] { return control::reduce_model(g, q); });
        py::dict d;
        d["model"] = o.reduced.model;
        d["hankel_singular_values"] = o.reduced.hankel_singular_values;
        d["error_bound"] = o.reduced.error_bound;
        d["error_lower_bound"] = o.reduced.error_lower_bound;
        d["unstable_order"] = o.reduced.unstable_order;
        if (q.has_plant) {
          d["closed_loop_gamma_full"] = o.gamma_full;
          d["closed_loop_gamma"] = o.gamma;
          d["closed_loop_gamma_unrefined"] = o.gamma_unrefined;
        }
        if (o.gamma_p > 0) d["gamma_p"] = o.gamma_p;
        return d;
      },
      py::arg("model"), py::arg("order"), py::arg("method") = "hankel", py::arg("plant") = py::none(),
      py::arg("nmeas") = 0, py::arg("ncon") = 0, py::arg("gamma_p") = 0.0,
      py::arg("levels") = std::vector<double>{1.005, 1.01, 1.02, 1.05, 1.1}, py::arg("refine") = 0,
      py::arg("progress") = true);
}

// ---- design
void bind_design(py::module_& m) {
  py::class_<DesignRun>(m, "DesignResult")
      .def_property_readonly("gamma",
                             [](const DesignRun& d) { return d.result.gamma(); })
      .def_property_readonly("guaranteed", [](const DesignRun& d) { return d.result.guaranteed; })
      .def_property_readonly("status", [](const DesignRun& d) { return d.result.status; })
      .def_property_readonly("amplifies", [](const DesignRun& d) { return d.result.amplifies; })
      .def_property_readonly("succeeded", [](const DesignRun& d) { return d.result.succeeded(); })
      .def_property_readonly("warnings", [](const DesignRun& d) { return d.result.warnings; })
      .def_property_readonly("plant", [](const DesignRun& d) { return d.result.plant; })
      .def_property_readonly("controller", [](const DesignRun& d) { return d.result.controller; })
      .def_property_readonly("nmeas", [](const DesignRun& d) { return d.result.nmeas; })
      .def_property_readonly("ncon", [](const DesignRun& d) { return d.result.ncon; })
      .def_property_readonly("shear_scale", [](const DesignRun& d) { return d.result.shear_scale; })
      .def_property_readonly("report", [](const DesignRun& d) { return json_to_python(design::design_report(d.result)); })
      .def_property_readonly("configuration", [](const DesignRun& d) { return d.toml; })
      .def_property_readonly("reduced",
                             [](const DesignRun& d) {
                               py::list out;
                               for (const auto& r : d.result.reduced) {
                                 py::dict e;
                                 e["order"] = r.order;
                                 e["method"] = design::method_label(r);
                                 e["primary"] = r.primary;
                                 e["gamma"] = r.norms.total;
                                 e["stable"] = r.norms.stable;
                                 e["error"] = r.error;
                                 if (r.error.empty())
                                   e["controller"] = design::to_physical_controller(r.controller, d.result.shear_scale);
                                 out.append(e);
                               }
                               return out;
                             })
      .def("write", [](const DesignRun& d, const std::string& dir) {
        io::ensure_directory(dir);
        design::write_design(dir, d.result, d.toml);
      });
  m.def(
      "design",
      [](const py::object& config, const py::dict& overrides, const std::string& out, bool progress) {
        io::Config cfg = make_config(config, overrides);
        auto chan = channel::read_model_parameters(cfg);
        auto job = channel::read_freqresp_job(cfg);
        auto p = design::read_design_parameters(cfg);
        if (!out.empty()) io::ensure_directory(out);  // an unwritable folder is reported before the work starts
        DesignRun run{long_call(progress, [&] { return design::run_design(chan, p, job.omega, progress); }),
                      cfg.resolved_toml()};
        if (!out.empty()) design::write_design(out, run.result, run.toml);
        return run;
      },
      py::arg("config") = py::none(), py::arg("overrides") = py::dict(), py::arg("out") = "",
      py::arg("progress") = true);
  m.def(
      "cascade",
      [](const py::object& config, const py::dict& overrides, const py::object& controllers, const std::string& out,
         bool progress) {
        io::Config cfg = make_config(config, overrides);
        auto chan = channel::read_model_parameters(cfg);
        auto job = channel::read_freqresp_job(cfg);
        auto p = design::read_design_parameters(cfg);
        auto c = design::read_cascade_parameters(cfg, chan, p);
        std::vector<design::CascadeBlock> blocks;
        if (controllers.is_none()) {
          blocks = design::load_cascade_blocks(c);  // cascade.controllers: files
        } else {  // models from Python: one for every block, or one per block
          const auto list = controllers.cast<py::list>();
          require(list.size() == 1 || list.size() == c.shifts.size(),
                  fmt::format("controllers: one model for every block or one per block ({} shifts), got {}", c.shifts.size(),
                              list.size()));
          for (std::size_t b = 0; b < c.shifts.size(); ++b)
            blocks.push_back({c.shifts[b], statespace_from(list[list.size() == 1 ? 0 : b]),
                              fmt::format("controllers[{}]", list.size() == 1 ? 0 : b)});
        }
        const auto g = design::design_geometry(p);
        design::check_cascade(chan, g, p, blocks, c.x_end);
        if (!out.empty()) io::ensure_directory(out);
        const auto a = long_call(progress, [&] {
          const auto band = design::design_growth_band(chan, p, job.omega, progress);
          return design::cascade_analysis(chan, g, p, blocks, band, c.x_end, progress);
        });
        if (!out.empty()) design::write_cascade(out, a, cfg.resolved_toml());
        py::dict d = json_to_python(design::cascade_report(a)).cast<py::dict>();
        d["omega"] = a.omega;
        d["x"] = a.x;
        d["Z_uncontrolled"] = a.Zu;
        d["Z_controlled"] = a.Zc;
        py::list prefix;
        for (const auto& z : a.Zc_prefix) prefix.append(z);
        d["Z_controlled_prefix"] = prefix;
        return d;
      },
      py::arg("config") = py::none(), py::arg("overrides") = py::dict(), py::arg("controllers") = py::none(),
      py::arg("out") = "", py::arg("progress") = true);
}

// ---- cfd
void bind_cfd(py::module_& m) {
  m.def(
      "simulate",
      [](const py::object& config, const py::dict& overrides, const std::string& out, const std::string& restart,
         bool progress) {
        io::Config cfg = make_config(config, overrides);
        auto sim = cfd::read_simulation_config(cfg);
        cfd::RunOptions opt;
        opt.out_dir = out;
        opt.restart = restart;
        opt.progress = progress;
        const std::string toml = cfg.resolved_toml();
        // the numbers are summary.json's (the Python layer reads it back): one writer of them
        const auto res = long_call(progress, [&] { return cfd::run_simulation(sim, opt, toml); });
        return res.diverged ? res.message : std::string();
      },
      py::arg("config") = py::none(), py::arg("overrides") = py::dict(), py::arg("out") = "",
      py::arg("restart") = "", py::arg("progress") = true);

}

// ---- the stepping interface
void bind_env(py::module_& m) {
  py::class_<cfd::Env>(m, "Env", "the core of hinflow.ChannelEnv (src/hinflow/cfd/env.hpp)")
      .def(py::init([](const py::object& config, const py::dict& overrides) {
             io::Config cfg = make_config(config, overrides);
             auto sim = cfd::read_simulation_config(cfg);
             const std::string toml = cfg.resolved_toml();
             py::gil_scoped_release release;
             return std::make_unique<cfd::Env>(sim, toml);
           }),
           py::arg("config") = py::none(), py::arg("overrides") = py::dict())
      .def(
          "reset",
          [](cfd::Env& e, std::optional<std::uint64_t> seed) {
            py::gil_scoped_release release;
            return e.reset(seed);
          },
          py::arg("seed") = py::none())
      .def("step",
           [](cfd::Env& e, const Eigen::VectorXd& action) {
             cfd::EnvStep r;
             {
               InterruptScope scope;
               py::gil_scoped_release release;
               r = e.step(action);
             }
             return py::make_tuple(r.observation, r.reward, r.terminated, r.truncated, r.message);
           })
      .def("save", &cfd::Env::save, py::arg("path"), py::call_guard<py::gil_scoped_release>())
      .def("load", &cfd::Env::load, py::arg("path"), py::call_guard<py::gil_scoped_release>())
      .def_property_readonly("observations", &cfd::Env::observations)
      .def_property_readonly("actions", &cfd::Env::actions)
      .def_property_readonly("action_bound", &cfd::Env::action_bound)
      .def_property_readonly("time", &cfd::Env::time)
      .def_property_readonly("step_count", [](const cfd::Env& e) { return e.loop().step_count(); })
      .def_property_readonly("done", &cfd::Env::done)
      .def_property_readonly("phases", &cfd::Env::phases)
      .def_property_readonly("controller_inside", [](const cfd::Env& e) { return e.loop().controller_inside(); })
      .def_property_readonly("dt", [](const cfd::Env& e) { return e.loop().config().dns.dt; })
      .def_property_readonly("t_end", [](const cfd::Env& e) { return e.loop().config().t_end; })
      .def_property_readonly("steps_per_action",
                             [](const cfd::Env& e) { return e.loop().config().env.steps_per_action; })
      .def_property_readonly("sensor_x", [](const cfd::Env& e) { return e.loop().config().sensor_x; })
      .def_property_readonly("max_shear", [](const cfd::Env& e) { return e.loop().config().max_shear; })
      .def("observation", &cfd::Env::observation)
      .def("reward", &cfd::Env::reward)
      .def("actuator_state",
           [](const cfd::Env& e) {
             Eigen::VectorXd q, u;
             e.actuator_state(q, u);
             return py::make_tuple(q, u);
           })
      .def("wall_shear", [](const cfd::Env& e) { return Eigen::VectorXd(e.loop().dns().wall_shear()); })
      .def_property_readonly("x", [](const cfd::Env& e) { return Eigen::VectorXd(e.loop().dns().x()); });

  // n envs stepped together, one thread each (their solvers run one OpenMP thread each)
  m.def(
      "step_many",
      [](std::vector<cfd::Env*> envs, const Eigen::MatrixXd& actions) {
        require(actions.rows() == long(envs.size()),
                fmt::format("actions: {} rows for {} environments", actions.rows(), envs.size()));
        std::vector<cfd::EnvStep> res(envs.size());
        std::vector<std::string> errors(envs.size());
        {
          InterruptScope scope;
          py::gil_scoped_release release;
          std::vector<std::thread> pool;
          for (std::size_t i = 0; i < envs.size(); ++i)
            pool.emplace_back([&, i] {
              try {
                res[i] = envs[i]->step(actions.row(long(i)).transpose());
              } catch (const std::exception& ex) {
                errors[i] = ex.what();
              }
            });
          for (auto& t : pool) t.join();
        }
        for (std::size_t i = 0; i < envs.size(); ++i)
          if (!errors[i].empty()) throw InputError(fmt::format("environment {}: {}", i, errors[i]));
        py::list out;
        for (auto& r : res) out.append(py::make_tuple(r.observation, r.reward, r.terminated, r.truncated, r.message));
        return out;
      },
      py::arg("envs"), py::arg("actions"));
}

}  // namespace

PYBIND11_MODULE(_hinflow, m) {
  m.doc() = "hinflow: robust H-infinity control of spatially developing 2-D channel flow (C++ core)";
  m.attr("__version__") = io::version_string();
  py::register_exception<InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<NumericalError>(m, "NumericalError", PyExc_ArithmeticError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const io::Interrupted& e) {
      PyErr_SetString(PyExc_KeyboardInterrupt, e.what());
    }
  });

  m.def(
      "resolved_config",
      [](const py::object& config, const py::dict& overrides) {
        io::Config cfg = make_config(config, overrides);
        stability::read_os_config(cfg);  // every stage reads its keys: the defaults are recorded
        channel::read_model_parameters(cfg);
        channel::read_freqresp_job(cfg);
        design::read_design_parameters(cfg);
        cfd::read_simulation_config(cfg);
        return cfg.resolved_toml();
      },
      py::arg("config") = py::none(), py::arg("overrides") = py::dict(),
      "The validated configuration as TOML text (defaults of the keys read by the stages included).");
  m.def(
      "check_config", [](const py::object& config, const py::dict& overrides) { make_config(config, overrides); },
      py::arg("config") = py::none(), py::arg("overrides") = py::dict());
  bind_models(m);
  bind_stability(m);
  bind_channel(m);
  bind_control(m);
  bind_design(m);
  bind_cfd(m);
  bind_env(m);
}
