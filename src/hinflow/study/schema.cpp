#include "hinflow/study/schema.hpp"

namespace hinflow::study {

const io::Section& config_section() {
  static const io::Section section = [] {
    io::Section s("study", "a design study: a grid of designs over configuration keys (hinflow study only)");
    s.string("base", "", {},
             "base configuration, relative to the study file (\"\": the built-in paper configuration); the study "
             "file's other tables override it");
    s.boolean("warm_start", true,
              "a point starts its row fits from the poles of the nearest earlier finished point of its chain with the "
              "same row orders");
    s.integer("chain_length", 0,
              "warm-start chains (the points that differ only in the last grid axis) cut into pieces of this many "
              "points (0: the whole last axis)")
        .at_least(0);
    s.open_table("grid",
                 "the axes, in file order (the first varies slowest): \"key\" = [values] over one configuration key, or "
                 "name = [{ \"k1\" = a, \"k2\" = b }, ...] setting several keys together");
    s.table("check", "the nonlinear check of each point's controller (cfd.re, panels, pumps, sensors from the design)");
    s.boolean("check.enabled", false, "run the check");
    s.length("check.pair_x0", "4.5pi", "x0 (eq. (20)) of actuator pair 1 in the nonlinear channel").above(0);
    s.integer("check.controller_order", 0,
              "0: the full-order controller; n: the closed-loop-reduced controller_n.mat (one of "
              "design.reduction.orders)")
        .at_least(0);
    s.table("cascade",
            "cascaded blocks: each point's controller in every block of cascade.shifts, the coupled linear loop "
            "(hinflow cascade) and, with the check, the same blocks in the nonlinear channel, measured at the probe "
            "check.pair_x0 + cascade.x_end");
    s.boolean("cascade.enabled", false,
              "run the cascade analysis (the [cascade] keys of the points; cascade.controllers is set by the study)");
    return s;
  }();
  return section;
}

}  // namespace hinflow::study
