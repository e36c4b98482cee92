#!/usr/bin/python3
"""The design's prediction beside the flow's measurement, from the stored data of a results folder.

Usage: /usr/bin/python3 src/hinflow/report/plots/plot_downstream.py RESULTS_DIR
Reads RESULTS_DIR/downstream.json (written by `hinflow report`), RESULTS_DIR/design/closedloop.h5
and design.json, and the runs' simulation.h5. Writes
  RESULTS_DIR/downstream_reduction.png  reduction factor against omega at every sensor and probe of
      the design: the linear prediction |Zu|/|Zc| (line) and the nonlinear measurements of the runs
      with the full-order controller at the design's Re (markers), the growth band shaded;
  RESULTS_DIR/downstream_wall_shear.png  |wall shear perturbation| along x at the last stored time,
      uncontrolled and controlled (the single inlet mode run when there is one), log axis, with its
      envelope (maximum over one TS wavelength, 2 pi) and the sensors (solid) and probes (dashed).
"""
import json
import os
import sys

import h5py
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from plotting import save  # noqa: E402


def envelope(x, y, width):
    """max |y| over [x - width/2, x + width/2] at every x (x ascending, uniform)."""
    a = np.abs(y)
    h = max(1, int(round(0.5 * width / (x[1] - x[0]))))
    pad = np.concatenate([np.zeros(h), a, np.zeros(h)])
    return np.array([pad[i:i + 2 * h + 1].max() for i in range(len(a))])


def reduction_figure(res, pm, rev):
    """One panel per point; per design folder (the runs' controllers' design.json) its linear curve and
    the runs of its full-order controller at its Re as markers of the same colour."""
    runs = [r for r in pm["runs"] if r["prediction"].startswith("design.json closed_loop_analysis") and r["design"]]
    designs = []
    for r in runs:
        if r["design"] not in designs:
            designs.append(r["design"])
    curves, bands = {}, {}
    for d in designs:
        cl = os.path.join(d, "closedloop.h5")
        if not os.path.exists(cl):
            continue
        with h5py.File(cl, "r") as f:
            if "probes" not in f:
                continue
            names = f["probes/x"].attrs["names"]
            names = (names.decode() if isinstance(names, bytes) else str(names)).split(";")
            curves[d] = (f["omega"][()], f["probes/x"][()], f["probes/reduction"][()], names)
        with open(os.path.join(d, "design.json")) as fh:
            bands[d] = json.load(fh)["closed_loop_analysis"]["probes"]["growth_band"]
    if not curves:
        return
    omega, px, _, names = next(iter(curves.values()))
    band = next(iter(bands.values()))  # shaded: the first design's growth band (one configuration per folder)
    keep = [i for i, n in enumerate(names) if n != "upstream sensor"]
    ncol = 3
    nrow = (len(keep) + ncol - 1) // ncol
    fig, grid = plt.subplots(nrow + 1, ncol, figsize=(12, 3.4 * nrow + 1.8), squeeze=False,
                             gridspec_kw={"height_ratios": [1.0] * nrow + [0.5]})
    for a in grid[-1]:
        a.axis("off")
    axes = grid[:-1]
    markers = "osD^v<>ph*"
    for a, i in zip(axes.flat, keep):
        a.axvspan(band[0], band[1], color="0.92", zorder=0)
        a.axhline(1.0, color="r", lw=0.6, ls=":")
        for di, (d, (w, x, red, _)) in enumerate(curves.items()):
            col = f"C{di}"
            a.semilogy(w, red[i], "-", color=col, lw=1.2, label=f"linear prediction, {os.path.basename(d)}")
            for ri, r in enumerate([r for r in runs if r["design"] == d]):
                for p in r["probes"]:
                    if abs(p["x_minus_x0"] - x[i]) > 1e-2:
                        continue
                    m = [(wv, v) for wv, v in zip(r["omega"], p["measured"]) if v is not None]
                    if m:
                        a.semilogy([wv for wv, _ in m], [v for _, v in m], markers[ri % len(markers)], color=col, ms=5,
                                   mfc="none", label=r["run"])
        a.set_title(f"{names[i]} (x - x0 = {px[i]:.2f})", fontsize=9)
        a.set_xlabel("omega")
        a.set_ylabel("reduction |Zu| / |Zc|")
        a.grid(True, which="both", alpha=0.3)
    for a in list(axes.flat)[len(keep):]:
        a.axis("off")
    seen = {}
    for a in axes.flat:
        for hh, ll in zip(*a.get_legend_handles_labels()):
            seen.setdefault(ll, hh)
    # in the blank bottom row (a figure legend: tight_layout leaves it out)
    fig.legend(list(seen.values()), list(seen.keys()), loc="lower center", fontsize=6.5, ncol=5, frameon=False)
    fig.suptitle("Downstream reduction: linear prediction (lines) and nonlinear runs (markers, the same colour per design); "
                 "growth band shaded", fontsize=10)
    save(fig, os.path.join(res, "downstream_reduction.png"), rev)


def wall_figure(res, pm, rev):
    runs = [r for r in pm["runs"] if r["controller"].endswith(".mat")]
    pick = [r for r in runs if r["run"].startswith("cfd_single")] or runs
    for r in pick:
        fc, fu = os.path.join(res, r["run"], "simulation.h5"), os.path.join(res, r["reference"], "simulation.h5")
        if not (os.path.exists(fc) and os.path.exists(fu)):
            continue
        with h5py.File(fc, "r") as c, h5py.File(fu, "r") as u:
            if c["wall/t"].shape[0] == 0 or u["wall/t"].shape[0] == 0:
                continue
            L = float(c.attrs["physical_length"])
            x = c["wall/x"][()]
            keep = x < L
            fig, ax = plt.subplots(figsize=(11, 4.2))
            for g, name, col in ((u, r["reference"], "0.4"), (c, r["run"], "C0")):
                tau = g["wall/shear"][()][-1]
                t = g["wall/t"][()][-1]
                ax.semilogy(x[keep], np.abs(tau[keep]) + 1e-300, color=col, lw=0.4, alpha=0.6)
                ax.semilogy(x[keep], envelope(x[keep], tau[keep], 2 * np.pi), color=col, lw=1.6,
                            label=f"{name}, t = {t:g} (envelope over 2 pi)")
            for p in r["probes"]:
                ax.axvline(p["x"], color="k", lw=0.6, ls="-" if p["fed_back"] else "--")
            ax.set_xlabel("x")
            ax.set_ylabel("|wall shear perturbation|")
            ax.set_ylim(bottom=max(1e-9, ax.get_ylim()[0]))
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=8, loc="lower right")
            ax.set_title("Wall shear along x at one instant (Fig. 12's view, log axis): sensors solid, probes dashed")
            save(fig, os.path.join(res, "downstream_wall_shear.png"), rev)
            return


def main(argv):
    if len(argv) < 2:
        print(__doc__)
        return 1
    res = argv[1]
    with open(os.path.join(res, "downstream.json")) as fh:
        pm = json.load(fh)
    rev = pm.get("git_revision")
    reduction_figure(res, pm, rev)
    wall_figure(res, pm, rev)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
