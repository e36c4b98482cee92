#!/usr/bin/python3
"""Figures 3-5 of Baramov, Tutty & Rogers (2004) from hinflow's stored frequency responses.

usage: plot_freqresp.py FREQRESP.h5 W022.h5 OS_W022.json OUTDIR

FREQRESP.h5 : `hinflow freqresp` output on the paper's frequencies (Figs. 3, 4)
W022.h5     : `hinflow freqresp --omega 0.22` output (Fig. 5)
OS_W022.json: `hinflow os --re 1e4 --omega 0.22 --json` (Orr-Sommerfeld overlay of Fig. 5)
Writes fig3_magnitude_map.png, fig4_bode.png, fig5_along_x.png into OUTDIR.
Everything plotted is read from these files; nothing is recomputed here.
"""
import json
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from plotting import cplx, save  # noqa: E402


def load(path):
    with h5py.File(path, "r") as f:
        G = cplx(f["G_uz"][()])
        panels = f["panels"][()] if "panels" in f else np.zeros((0, 2))
        return f["omega"][()], f["x"][()], G, panels, f.attrs.get("git_revision", b"")


def main(fr_path, w_path, os_path, out):
    omega, x, G, panels, rev = load(fr_path)
    pi = np.pi

    # ---- Fig. 3: |G_uz(jw, x - x0)| over omega and x ----------------------------------
    fig, ax = plt.subplots(figsize=(8, 4.8))
    band = (omega >= 0.05) & (omega <= 1.0)
    mag = np.log10(np.abs(G[band, :]) + 1e-300)
    pc = ax.pcolormesh(x / pi, omega[band], mag, shading="nearest", cmap="viridis",
                       vmin=max(mag.min(), mag.max() - 8), vmax=mag.max())
    fig.colorbar(pc, ax=ax, label=r"$\log_{10}|G_{uz}(j\omega, x-x_0)|$")
    for b, e in panels:
        for v in (b, e):
            ax.axvline(v / pi, color="w", ls="--", lw=0.8)
    ax.set_xlabel(r"$(x - x_0)/\pi$")
    ax.set_ylabel(r"$\omega$")
    ax.set_title("Fig. 3: shear magnitude along the channel (dashed: panels)")
    save(fig, f"{out}/fig3_magnitude_map.png", rev)

    # ---- Fig. 4: Bode plots at x0 + 10 pi, 20 pi, 40 pi --------------------------------
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for xs, ls in ((10, ":"), (20, "-."), (40, "-")):
        p = int(np.argmin(np.abs(x - xs * pi)))
        a1.loglog(omega, np.abs(G[:, p]), ls, label=rf"$x = x_0 + {xs}\pi$")
        a2.semilogx(omega, np.degrees(np.unwrap(np.angle(G[:, p]))), ls)
    a1.set_ylabel(r"$|G_{uz}|$")
    a1.legend()
    a1.grid(True, which="both", alpha=0.3)
    a2.set_ylabel("phase (deg)")
    a2.set_xlabel(r"$\omega$")
    a2.grid(True, which="both", alpha=0.3)
    a1.set_title("Fig. 4: Bode plots downstream of the panels")
    save(fig, f"{out}/fig4_bode.png", rev)

    # ---- Fig. 5: magnitude and phase along x at omega = 0.22 ---------------------------
    w, xw, Gw, _, _ = load(w_path)
    with open(os_path) as f:
        osr = json.load(f)
    ar, ai = osr["alpha"]
    g = Gw[0, :]
    ph = np.degrees(np.unwrap(np.angle(g)))
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    a1.semilogy(xw / pi, np.abs(g), label="hinflow linear model")
    ref = int(np.argmin(np.abs(xw - 60 * pi)))
    a1.semilogy(xw / pi, np.abs(g[ref]) * np.exp(-ai * (xw - xw[ref])), "--",
                label=rf"Orr–Sommerfeld: $e^{{-\alpha_i x}}$, growth {np.exp(-ai * 2 * pi):.4f} per $2\pi$")
    a1.set_ylabel(r"$|G_{uz}(0.22j, x - x_0)|$")
    a1.legend(fontsize=8)
    a1.grid(True, alpha=0.3)
    a2.plot(xw / pi, ph, label="hinflow linear model")
    a2.plot(xw / pi, ph[ref] - np.degrees(ar) * (xw - xw[ref]), "--", label=rf"Orr–Sommerfeld: $\alpha_r$ = {ar:.5f}")
    a2.set_ylabel("phase (deg)")
    a2.set_xlabel(r"$(x - x_0)/\pi$")
    a2.legend(fontsize=8)
    a2.grid(True, alpha=0.3)
    a1.set_title(rf"Fig. 5: magnitude and phase along x at $\omega$ = {w[0]:.2f}")
    save(fig, f"{out}/fig5_along_x.png", rev)


if __name__ == "__main__":
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    main(*sys.argv[1:])
