#include "hinflow/stability/schema.hpp"

namespace hinflow::stability {

const io::Section& config_section() {
  static const io::Section section = [] {
    const OsConfig d;
    io::Section s("stability", "Orr-Sommerfeld eigenvalues of plane Poiseuille flow (hinflow os; --re and --n override)");
    s.number("re", d.re, "Reynolds number U0 h / nu (critical 5772.22)").above(0);
    s.integer("n", d.options.n, "Chebyshev order N of the collocation (N + 1 Lobatto points); 100 gives |d alpha| < 1e-10 at Re = 1e4")
        .at_least(20)
        .at_most(1000);
    s.check([](io::Config& c) { read_os_config(c); });
    return s;
  }();
  return section;
}

OsConfig read_os_config(io::Config& cfg) {
  io::SectionReader r(cfg, config_section());
  OsConfig c;
  c.re = r.number("re");
  c.options.n = r.integer("n");
  return c;
}

}  // namespace hinflow::stability
