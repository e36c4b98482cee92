#!/usr/bin/python3
"""Figures from `hinflow simulate` output (paper Figs. 12-17), made from the stored HDF5 data.

Usage: /usr/bin/python3 src/hinflow/report/plots/plot_cfd.py OUTDIR [--compare OTHER_OUTDIR]
Writes OUTDIR/wall_shear.png (lower-wall shear perturbation and transpiration along x at the
stored times; transpiration scaled by Re/24 as in Figs. 15 and 17) and OUTDIR/sensors.png
(shear at the sensors against time, Figs. 13 and 16, and its running rms on a log axis). With --compare, the other run's wall
shear is drawn dashed (e.g. the uncontrolled run).
"""
import os
import sys

import h5py
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from plotting import save  # noqa: E402


def running_rms(t, y, window):
    """rms of y over [t - window, t] for every t at least one window after the start (uniform steps
    not assumed: a cumulative trapezoid integral of y^2)."""
    if len(t) < 3 or t[-1] - t[0] <= window:
        return t[:0], y[:0]
    c = np.concatenate([[0.0], np.cumsum(0.5 * (y[1:] ** 2 + y[:-1] ** 2) * np.diff(t))])
    ok = t - t[0] >= window
    return t[ok], np.sqrt(np.maximum(c[ok] - np.interp(t[ok] - window, t, c), 0.0) / window)


def main(argv):
    if len(argv) < 2:
        print(__doc__)
        return 1
    out = argv[1]
    other = argv[argv.index("--compare") + 1] if "--compare" in argv else None
    f = h5py.File(out + "/simulation.h5", "r")
    L = float(f.attrs["physical_length"])
    re = float(f.attrs["re"])
    x = f["wall/x"][()]
    keep = x < L
    rev = f.attrs.get("git_revision", "")
    rev = rev.decode() if isinstance(rev, bytes) else rev
    if "wall/shear" in f and f["wall/t"].shape[0] > 0:
        tw, sh, vw = f["wall/t"][()], f["wall/shear"][()], f["wall/v"][()]
        fig, ax = plt.subplots(figsize=(10, 4))
        i = len(tw) - 1
        ax.plot(x[keep], sh[i, keep], "k-", lw=0.8, label=f"shear perturbation, t = {tw[i]:g}")
        ax.plot(x[keep], vw[i, keep] * re / 24, "r-", lw=0.8, label="transpiration x Re/24")
        if other:
            g = h5py.File(other + "/simulation.h5", "r")
            if g["wall/t"].shape[0] > 0:
                ax.plot(g["wall/x"][()][keep], g["wall/shear"][()][-1, keep], "k--", lw=0.6, label=f"shear, {os.path.basename(os.path.normpath(other))}")
        for xs in f["sensors/x"][()]:
            ax.axvline(xs, color="0.8", lw=0.5)
        ax.set_xlabel("x")
        ax.set_ylabel("lower wall")
        ax.legend(fontsize=8)
        ax.set_title(f"hinflow simulate {out} ({rev})", fontsize=8)
        save(fig, out + "/wall_shear.png")
    t, y = f["series/t"][()], f["series/sensor_shear"][()] if "series/sensor_shear" in f else None
    if y is not None and y.size:
        # top: the signals (Figs. 13, 16); bottom: their rms over a sliding window of one period of
        # the growth-band centre (2 pi / 0.22) on a log axis, so that the decay of the controlled
        # shear stays visible over the whole run when it is 100x below the uncontrolled one
        fig, (ax, ar) = plt.subplots(2, 1, figsize=(10, 7), sharex=True, gridspec_kw={"height_ratios": [1, 1]})
        xs = f["sensors/x"][()]
        window = 2 * np.pi / 0.22
        lines = []
        for s in range(y.shape[1]):
            (ln,) = ax.plot(t, y[:, s], lw=0.6, label=f"sensor at x = {xs[s]:.2f}")
            lines.append(ln)
            tr, r = running_rms(t, y[:, s], window)
            ar.semilogy(tr, r, lw=0.9, color=ln.get_color())
        if other:  # the other run's most downstream sensor, for the reduction at a glance (Figs. 13, 16)
            g = h5py.File(other + "/simulation.h5", "r")
            go, gx = g["series/sensor_shear"][()], g["sensors/x"][()]
            if go.size:
                k = int(gx.argmax())
                name = os.path.basename(os.path.normpath(other))
                ax.plot(g["series/t"][()], go[:, k], "k--", lw=0.4, label=f"x = {gx[k]:.2f}, {name}")
                tr, r = running_rms(g["series/t"][()], go[:, k], window)
                ar.semilogy(tr, r, "k--", lw=0.8)
        ax.set_ylabel("wall shear perturbation")
        ax.legend(fontsize=8)
        ar.set_xlabel("t")
        ar.set_ylabel(f"rms over {window:.1f} time units")
        ar.grid(True, which="both", lw=0.3, color="0.85")
        save(fig, out + "/sensors.png")
    print("figures written to", out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
