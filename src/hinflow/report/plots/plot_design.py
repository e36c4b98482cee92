#!/usr/bin/python3
"""Figures 6, 8-11 of Baramov, Tutty & Rogers (2004) and the fit quality, from `hinflow design` output.

usage: plot_design.py DESIGN_DATA.h5 CLOSEDLOOP.h5 DESIGN.json OUTDIR
Everything plotted is read from these files.
"""
import json
import sys
import tomllib

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from plotting import cplx, save  # noqa: E402


def main(data_path, cl_path, json_path, out):
    with open(json_path) as f:
        rep = json.load(f)
    rev = rep.get("git_revision", "?")
    d = h5py.File(data_path, "r")
    om = d["omega"][()]
    pi = np.pi

    # Fig. 6: F_2pi(jw, x) data and 4th-order fit
    F = cplx(d["F2pi_data"][()])
    Ff = cplx(d["F2pi_fit"][()])
    lo, hi = 0.15, 0.3
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    a1.semilogx(om, 20 * np.log10(np.abs(F)), label=r"data $G(x+2\pi)/G(x)$")
    a1.semilogx(om, 20 * np.log10(np.abs(Ff)), "--", label=f"fit, order {rep['disturbance']['order_F2pi']}")
    a1.axvspan(lo, hi, color="0.9")
    a1.set_ylabel("magnitude (dB)")
    a1.set_ylim(-40, 10)
    a1.legend(fontsize=8)
    a1.grid(True, which="both", alpha=0.3)
    a2.semilogx(om, np.degrees(np.unwrap(np.angle(F))), label="data")
    a2.semilogx(om, np.degrees(np.unwrap(np.angle(Ff))), "--", label="fit")
    a2.axvspan(lo, hi, color="0.9")
    a2.set_ylabel("phase (deg)")
    a2.set_xlabel(r"$\omega$")
    a2.grid(True, which="both", alpha=0.3)
    a1.set_title(rf"Fig. 6: $F_{{2\pi}}(j\omega, x)$, x - x0 = {rep['disturbance']['x'] / pi:.0f}$\pi$ (grey: fitting range)")
    save(fig, f"{out}/fig6_disturbance_model.png", rev)

    # Fig. 8: weights
    wl = d["weight_omega"][()]
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.loglog(wl, d["w2_mag"][()], "-", label=r"$w_2(s)$")
    ax.loglog(wl, d["w3_mag"][()], "--", label=r"$w_3(s) = 5.12\cdot10^5 W_4(s)^{-3}$")
    ax.loglog(wl, d["W4_mag"][()], "-.", label=r"$W_4(s)$")
    ax.set_xlabel(r"$\omega$")
    ax.set_ylabel("magnitude")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    ax.set_title("Fig. 8: frequency-dependent weights")
    save(fig, f"{out}/fig8_weights.png", rev)

    # Fit quality: |data| and |fit| for the diagonal and first-column entries
    G = cplx(d["G_data"][()])
    Gf = cplx(d["G_fit"][()])
    k = G.shape[1]
    fig, axs = plt.subplots(2, 2, figsize=(9, 6), sharex=True)
    for i, ax in enumerate(axs.flat[:k]):
        for j in range(G.shape[2]):
            line, = ax.loglog(om, np.abs(G[:, i, j]), lw=1)
            ax.loglog(om, np.abs(Gf[:, i, j]), "--", color=line.get_color(), lw=1)
        row = rep["fit"]["rows"][i]
        ax.set_title(f"row {i + 1}, order {row['order']}: rel. error {row['relative_error_in_band']:.2e} in [0.03, 0.4]", fontsize=8)
        ax.axvspan(0.03, 0.4, color="0.93")
        ax.grid(True, which="both", alpha=0.3)
    fig.suptitle("Row fits of G_uz (solid: data, dashed: fit; one colour per panel pair)")
    save(fig, f"{out}/fit_rows.png", rev)

    # Figs. 9-11: closed loop
    c = h5py.File(cl_path, "r")
    w = c["omega"][()]
    x = c["x"][()]
    Zu = cplx(c["Z_uncontrolled"][()])
    Zc = cplx(c["Z_controlled"][()])
    U = cplx(c["U"][()])
    sens = c["sensors"][()]
    pc = c["pair_centres"][()]
    vmax = np.log10(np.abs(Zu).max())
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    for ax, Z, t in ((a1, Zu, "uncontrolled"), (a2, Zc, "controlled (full-order controller)")):
        pcm = ax.pcolormesh(x / pi, w, np.log10(np.abs(Z) + 1e-300), shading="nearest", vmin=vmax - 4, vmax=vmax)
        ax.set_ylabel(r"$\omega$")
        ax.set_title(f"Fig. 9: shear response, {t}", fontsize=10)
        for s in sens:
            ax.axvline(s / pi, color="w", ls=":", lw=0.8)
        fig.colorbar(pcm, ax=ax, label=r"$\log_{10}|z|$")
    a2.set_xlabel(r"$(x - x_{0,1})/\pi$")
    save(fig, f"{out}/fig9_closed_loop_map.png", rev)

    q = int(np.argmin(np.abs(w - 0.22)))
    fig, ax = plt.subplots(figsize=(8, 4.2))
    ax.plot(x / pi, np.abs(Zc[q]), "-", label="controlled shear")
    ax.plot(x / pi, np.abs(Zu[q]), "--", label="uncontrolled shear disturbance")
    ax.plot(pc / pi + 0.25, np.abs(U[q]) * 1e4, "o:", label=r"control $|u_j|\times 10^4$ (at pair centres)")
    ax.plot(sens / pi, np.zeros_like(sens), "k^", ms=8, label="sensors")
    ax.set_xlabel(r"$(x - x_{0,1})/\pi$")
    ax.set_ylabel("magnitude")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    ax.set_title(rf"Fig. 10: magnitude versus distance, $\omega$ = {w[q]:.3f}")
    save(fig, f"{out}/fig10_along_x.png", rev)

    xd = rep["closed_loop_analysis"]["downstream_x"]
    i = int(np.argmin(np.abs(x - xd)))
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.semilogy(w, np.abs(Zu[:, i]), "--", label="uncontrolled")
    ax.semilogy(w, np.abs(Zc[:, i]), "-", label="controlled")
    ax.set_xlabel(r"$\omega$")
    ax.set_ylabel(r"$|z|$")
    ax.legend()
    ax.grid(True, which="both", alpha=0.3)
    r = rep["closed_loop_analysis"]["reduction_factor_at_0.22"]
    ax.set_title(rf"Fig. 11: shear at x - x0,1 = {xd / pi:.1f}$\pi$ (reduction {r:.1f}x at $\omega$=0.22)", fontsize=10)
    save(fig, f"{out}/fig11_downstream.png", rev)

    # The controller at other Reynolds numbers (design.json "reynolds_robustness", if analysed):
    # linear downstream reduction at omega = 0.22 and its minimum over that Re's growth band.
    rr = rep.get("reynolds_robustness")
    if rr and rr.get("reynolds"):
        cla = rep["closed_loop_analysis"]
        nominal_re = tomllib.loads(rep.get("configuration", "")).get("channel", {}).get("re", 1e4)
        rows = [(nominal_re, cla["reduction_factor_at_0.22"], cla["reduction_factor_min_in_growth_band"], True)]
        for e in rr["reynolds"]:
            if "reduction_factor_at_0.22" in e:
                rows.append((e["re"], e["reduction_factor_at_0.22"], e["reduction_factor_min_in_growth_band"],
                             e["certified_stable"]))
        rows.sort()
        re_ = np.array([r[0] for r in rows])
        fig, ax = plt.subplots(figsize=(7, 4))
        ax.semilogy(re_, [r[1] for r in rows], "o-", label=r"at $\omega$ = 0.22")
        ax.semilogy(re_, [r[2] for r in rows], "s--", label="minimum over the growth band")
        for r in rows:
            if not r[3]:
                ax.plot(r[0], r[1], "x", color="red", ms=10)
        ax.axvline(nominal_re, color="gray", lw=0.8)
        ax.set_xlabel("Reynolds number")
        ax.set_ylabel("linear downstream reduction factor")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(title="red x: stability not certified")
        ax.set_title(f"One controller (designed at Re = {nominal_re:g}) at other Reynolds numbers", fontsize=10)
        save(fig, f"{out}/reynolds_reduction.png", rev)


if __name__ == "__main__":
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    main(*sys.argv[1:])
