#!/usr/bin/python3
"""Figure of `hinflow cascade`: N control blocks along the channel, from the stored data.

Usage: /usr/bin/python3 src/hinflow/report/plots/plot_cascade.py CASCADE_H5 CASCADE_JSON OUT_DIR
Writes OUT_DIR/cascade.png with two panels:
  left   |wall shear| along x at omega = 0.22 (log axis, relative to the largest uncontrolled value):
         uncontrolled and with blocks 1..n for n = 1..N (one coupled loop each), the blocks' extents
         shaded, x_end marked;
  right  the reduction |Zu| / |Zc| at x_end against omega for each n (log axis), and the product of
         the blocks' single-block reductions there (dashed: what uncoupled blocks would give), the
         growth band shaded.
"""
import json
import os
import sys

import h5py
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from plotting import cplx, save  # noqa: E402


def main(h5, js, out):
    with h5py.File(h5, "r") as f:
        omega, x = f["omega"][()], f["x"][()]
        zu = cplx(f["Z_uncontrolled"][()])
        pre = cplx(f["Z_controlled_prefix"][()])
        alone = cplx(f["Z_alone_x_end"][()])
        lo, hi = f["extent_lo"][()], f["extent_hi"][()]
        rev = f.attrs.get("git_revision")
    with open(js) as fh:
        J = json.load(fh)
    band = J["growth_band"]
    q = int(np.argmin(np.abs(omega - 0.22)))
    n = pre.shape[0]
    colours = plt.cm.viridis(np.linspace(0.0, 0.85, n))
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4.5))
    scale = np.abs(zu[q]).max()
    a1.semilogy(x / np.pi, np.abs(zu[q]) / scale, color="k", lw=1.2, label="uncontrolled")
    for i in range(n):
        a1.semilogy(x / np.pi, np.abs(pre[i, q]) / scale, color=colours[i], lw=1.0,
                    label=f"{i + 1} block" + ("s" if i else ""))
    for i in range(len(lo)):
        a1.axvspan(lo[i] / np.pi, hi[i] / np.pi, color="0.85", zorder=0)
        a1.text(0.5 * (lo[i] + hi[i]) / np.pi, 0.98, f"block {i + 1}", ha="center", va="top",
                transform=a1.get_xaxis_transform(), fontsize=8)
    a1.axvline(x[-1] / np.pi, color="0.4", ls=":", lw=0.8)
    a1.set_xlabel(r"$(x - x_0)/\pi$ (pair 1 of block 1)")
    a1.set_ylabel(r"$|z(x)| / \max |z_u|$ at $\omega = %.3g$" % omega[q])
    a1.set_title("shear along the channel (blocks shaded)", fontsize=10)
    a1.legend(fontsize=8, loc="lower left")
    au = np.abs(zu[:, -1])
    for i in range(n):
        a2.semilogy(omega, au / np.abs(pre[i, :, -1]), color=colours[i], lw=1.2,
                    label=f"{i + 1} block" + ("s" if i else ""))
    prod = np.ones_like(au)
    for b in range(alone.shape[1]):
        prod *= au / np.abs(alone[:, b])
    if n > 1:
        a2.semilogy(omega, prod, color="C3", ls="--", lw=1.0, label="product of the blocks alone")
    a2.axhline(1.0, color="0.5", lw=0.6)
    a2.axvspan(band["lo"], band["hi"], color="0.9", zorder=0, label="growth band")
    a2.set_xlabel(r"$\omega$")
    a2.set_ylabel(r"$|Z_u| / |Z_c|$ at $x_{end}$")
    a2.set_title(r"reduction at $x_{end} = %.4g\pi$; coupling max $|\log_{10}|$ = %.2g in the band"
                 % (x[-1] / np.pi, J["coupling"]["max_abs_log10_in_band"]), fontsize=10)
    a2.legend(fontsize=8)
    save(fig, os.path.join(out, "cascade.png"), rev)


if __name__ == "__main__":
    main(*sys.argv[1:4])
