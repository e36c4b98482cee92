#!/usr/bin/python3
"""The Reynolds-number trade-off of several designs (bench/bench_reynolds_tradeoff.sh).

usage: plot_reynolds_tradeoff.py DIR NAME...
Reads DIR/NAME/design.json (each analysed at other Reynolds numbers, design.robustness.analyse_re),
prints a table and writes DIR/reynolds_tradeoff.png: the linear downstream reduction at omega = 0.22
at the design point against its worst over the analysed Reynolds numbers.
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from plotting import save  # noqa: E402


def main(d, names):
    pts = []
    rev = "?"
    for n in names:
        rep = json.load(open(f"{d}/{n}/design.json"))
        rev = rep.get("git_revision", rev)
        s = rep["synthesis"]
        rr = rep["reynolds_robustness"]
        at = rep["closed_loop_analysis"]["reduction_factor_at_0.22"]
        rows = rr["reynolds"]
        worst = min([at] + [r["reduction_factor_at_0.22"] for r in rows if "reduction_factor_at_0.22" in r])
        cert = rr["certified_interval"]
        print(f"{n:10s} gamma {s['gamma']:.4f} rho* {s['rho']:.3g} c {rep['control_penalty_search'].get('c', float('nan')):.3g} "
              f"reduction at 1e4 {at:.1f}, worst {worst:.2f}; certified {cert}")
        for r in rows:
            print(f"    Re {r['re']:7.0f}: reduction {r.get('reduction_factor_at_0.22', float('nan')):7.2f}, "
                  f"Theorem-1 ratio {r.get('model_set_worst_ratio', float('nan')):.3f}, nu-gap {r['nu_gap']:.3f} "
                  f"(b = {rr['stability_margin_b']:.3f}), certified {r['certified_stable']}")
        pts.append((n, worst, at, cert))
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for n, w, a, c in pts:
        ax.loglog(w, a, "o", ms=8)
        lab = f"{n}: certified {c[0]:.0f}-{c[1]:.0f}" if c else f"{n}: no certificate off design"
        ax.annotate(lab, (w, a), textcoords="offset points", xytext=(6, 4), fontsize=8)
    ax.set_xlim(min(p[1] for p in pts) / 1.3, max(p[1] for p in pts) * 4)
    ax.set_xlabel("worst linear reduction at omega = 0.22 over Re in [8000, 12000]")
    ax.set_ylabel("linear reduction at omega = 0.22, Re = 1e4")
    ax.grid(True, which="both", alpha=0.3)
    ax.set_title("One controller for Re in [8000, 12000]: certificate against performance", fontsize=10)
    save(fig, f"{d}/reynolds_tradeoff.png", rev)


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2:])
