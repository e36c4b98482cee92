#include "hinflow/channel/schema.hpp"

#include "hinflow/channel/freqresp.hpp"
#include "hinflow/channel/model.hpp"

namespace hinflow::channel {
// The defaults are ModelParameters' and FreqRespJob's own (each exists once); lengths are shown as
// a user writes them (io::length_text).
const io::Section& model_section() {
  static const io::Section section = [] {
    const ModelParameters d;
    io::Section s("channel", "the linear model of Section II-A (hinflow freqresp, hinflow design)");
    s.number("re", d.re, "Reynolds number U0 h / nu; the paper: 1e4 (critical 5772)").above(0);
    s.integer("chebyshev_order", d.chebyshev_order, "M of eq. (8): M + 1 Galerkin functions across the channel").at_least(4).at_most(400);
    s.length("delta", d.delta, "grid spacing in x of the central differences (10)").above(0);
    s.length("x0", d.x0, "position of the panel pair, eq. (20)");
    s.length("data_begin", d.data_begin, "first output point (absolute x)");
    s.length("data_end", d.data_end, "last output point (absolute x); > data_begin");
    s.integer("sample_every", d.sample_every, "outputs every 5 grid points: one per 5-point segment, eqs. (13)-(17) (must be 5)")
        .at_least(1);
    s.length("padding", d.padding, "extra channel at each end with zero end conditions").at_least(0);
    s.string("actuator", d.actuator, {"pair", "single"},
             "\"pair\": eq. (20), zero net mass flux; \"single\": one panel [x0 - L, x0]");
    s.length("panel_length", d.panel_length, "length L of one panel").above(0);
    s.length("panel_gap", d.panel_gap, "gap between the two panels of a pair (centres pi apart)").at_least(0);
    s.length("panel_edge_width", d.panel_edge_width,
             "0: sharp panel edges (eq. (20)); > 0: each edge of dl/dx spread over this width, centred on it (C2 step, "
             "flux unchanged): the profile of cfd.actuators.edge_width")
        .at_least(0);
    s.string("lifting", d.lifting, {"cubic", "quartic"},
             "lifting f(y) of eqs. (4)-(5): cubic (2 - 3y + y^3)/4 or quartic (cubic + (1 - y^2)^2/2)");
    s.integer("quadrature_points", d.quadrature_points, "Gauss-Legendre points for the Galerkin integrals; 0: M + 10 (exact)").at_least(0);
    s.table("pump", "pump dynamics (18)-(19): x' = Ap x + Bp u, q = Cp x");
    s.number("pump.Ap", d.pump.Ap, "pole of the pump (a stable pump)").below(0);
    s.number("pump.Bp", d.pump.Bp, "input gain (nonzero)");
    s.number("pump.Cp", d.pump.Cp, "output gain (nonzero)");
    s.check([](io::Config& c) { read_model_parameters(c); });
    return s;
  }();
  return section;
}

const io::Section& freqresp_section() {
  static const io::Section section = [] {
    const FreqRespJob d;
    io::Section s("freqresp", "frequency responses G_uz(jw, x - x0) of the channel (hinflow freqresp, hinflow design)");
    s.computed("omega", io::KeyType::NumberList,
               "the paper's 320 frequencies (40 log-spaced in [0.001, 0.1), 240 linear in [0.1, 1], 40 log-spaced in (1, 10])",
               "frequencies (rad per unit time); --omega replaces them")
        .non_empty();
    s.string("method", method_name(d.options.method), {"fast", "star", "direct"},
             "fast (modal Green's function), star (the paper's star products), direct (banded LU)");
    s.integer("threads", d.options.threads, "OpenMP threads over frequencies; 0: all cores").at_least(0);
    s.check([](io::Config& c) { read_freqresp_job(c); });
    return s;
  }();
  return section;
}

}  // namespace hinflow::channel
