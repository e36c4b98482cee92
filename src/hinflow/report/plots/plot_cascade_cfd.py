#!/usr/bin/python3
"""Cascaded control blocks in the nonlinear flow, from the stored runs, beside the linear analysis.

Usage: /usr/bin/python3 src/hinflow/report/plots/plot_cascade_cfd.py RESULTS_DIR CASE [CASCADE_DIR]
Reads RESULTS_DIR/cfd_CASE_uncontrolled, cfd_CASE_block1 and cfd_CASE_blocks3 (hinflow simulate of
examples/cfd_cascade.toml) and, when given, CASCADE_DIR/cascade.h5 (hinflow cascade with the same
blocks). Writes RESULTS_DIR/cfd_CASE_cascade.png:
  left   the envelope of the wall-shear perturbation along x at the last stored wall time (the
         modulus of the analytic signal of tau'(x) over x < L, log axis), uncontrolled, one block and
         three blocks, the blocks' extents shaded;
  right  the reduction at each probe that is not fed back (amplitude at the inlet mode's omega over
         the last quarter, summary.json "reduction_against_reference"; for several inlet modes, a
         packet, the rms ratio of the forced content, "forced_rms"), one and three blocks, and the
         linear prediction of the coupled loops at the same points and omega (cascade.h5, blocks 1..n),
         log axis.
and RESULTS_DIR/cfd_CASE_cascade.json: those numbers side by side (for hinflow report).
"""
import json
import os
import sys
import tomllib

import h5py
import matplotlib
import numpy as np
from scipy.signal import hilbert

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from plotting import cplx, save  # noqa: E402


def wall_envelope(run):
    with h5py.File(os.path.join(run, "simulation.h5"), "r") as f:
        x = f["/wall/x"][()]
        shear = f["/wall/shear"][()]
        length = f.attrs.get("length")
        rev = f.attrs.get("git_revision")
    tau = np.atleast_2d(shear)[-1]
    keep = x < (length if length is not None else x.max())
    tau = tau - tau[keep].mean() if tau[keep].mean() > 1.0 else tau  # perturbation (the mean shear is 2)
    return x[keep], np.abs(hilbert(tau[keep])), rev


def summary(run):
    with open(os.path.join(run, "summary.json")) as fh:
        return json.load(fh)


def main(results, case, cascade_dir=None):
    runs = {n: os.path.join(results, f"cfd_{case}_{n}") for n in ("uncontrolled", "block1", "blocks3")}
    for n, r in runs.items():
        if not os.path.isfile(os.path.join(r, "summary.json")):
            print(f"plot_cascade_cfd: {r} has no summary.json", file=sys.stderr)
            return 1
    s3 = summary(runs["blocks3"])
    conf = tomllib.loads(s3["configuration"])
    x0 = conf["cfd"]["actuators"]["x0"][0]  # pair 1 of block 1: x - x0 of the linear analysis
    blocks = s3.get("blocks", [])
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(13, 4.6))
    rev = None
    for n, style, label in (("uncontrolled", "k-", "uncontrolled"), ("block1", "C0-", "one block"),
                            ("blocks3", "C3-", "three blocks")):
        x, env, rev = wall_envelope(runs[n])
        a1.semilogy(x, env, style, lw=1.0, label=label)
    for b in blocks:
        a1.axvspan(b["x_start"], b["x_end"], color="0.85", lw=0)
    a1.set_xlabel("x")
    a1.set_ylabel("envelope of |wall shear perturbation|")
    a1.set_title(f"t = {conf['cfd'].get('t_end', '')}: the wave along the channel (blocks shaded)")
    a1.legend(loc="lower right")
    a1.grid(True, which="both", alpha=0.3)

    # the reduction at each probe: at the inlet mode's omega (one mode), or of the forced content
    # sqrt(sum_f |A_u,f|^2 / sum_f |A_c,f|^2) (a packet), whose prediction weighs the linear
    # reduction R(omega_f) by the uncontrolled amplitudes: sqrt(sum |A_u,f|^2 / sum |A_u,f|^2 / R_f^2)
    rows = []
    meas = {}
    su = summary(runs["uncontrolled"])
    amp_u = {round(x, 6): a for x, a in zip(su["sensor_x"], su["sensor_amplitude_last_quarter"])}
    for n in ("block1", "blocks3"):
        m = summary(runs[n])["reduction_against_reference"]["measured"]
        omegas = m["omega"]
        vals = [r[0] for r in m["per_omega"]] if len(omegas) == 1 else m["forced_rms"]
        meas[n] = {round(x, 6): (v, fb) for x, v, fb in zip(m["x"], vals, m["fed_back"])}
    omega = omegas[0]
    probes = sorted(x for x, (r, fb) in meas["blocks3"].items() if not fb)
    pred = {}
    if cascade_dir and os.path.isfile(os.path.join(cascade_dir, "cascade.h5")):
        with h5py.File(os.path.join(cascade_dir, "cascade.h5"), "r") as f:
            w, xl = f["omega"][()], f["x"][()]
            zu = cplx(f["Z_uncontrolled"][()])
            pre = cplx(f["Z_controlled_prefix"][()])
        for n, k in (("block1", 0), ("blocks3", pre.shape[0] - 1)):
            vals = []
            for xp in probes:
                i = int(np.argmin(np.abs(xl - (xp - x0))))
                r = np.interp(omegas, w, np.abs(zu[:, i]) / np.abs(pre[k][:, i]))
                a2u = np.asarray(amp_u[round(xp, 6)]) ** 2
                v = float(np.sqrt(a2u.sum() / (a2u / r ** 2).sum())) if len(omegas) > 1 else float(r[0])
                vals.append(v if abs(xl[i] - (xp - x0)) < 0.5 else None)
            pred[n] = vals
    for j, xp in enumerate(probes):
        row = {"x": xp, "x_minus_x0": xp - x0}
        for n in ("block1", "blocks3"):
            row[f"measured_{n}"] = meas[n].get(xp, (None, False))[0]
            if n in pred:
                row[f"predicted_{n}"] = pred[n][j]
        rows.append(row)
    for n, c, label in (("block1", "C0", "one block"), ("blocks3", "C3", "three blocks")):
        nan = float("nan")
        a2.semilogy(probes, [nan if r[f"measured_{n}"] is None else r[f"measured_{n}"] for r in rows], "o", color=c,
                    label=f"{label}, nonlinear")
        if n in pred:
            a2.semilogy(probes, [nan if v is None else v for v in pred[n]], "x--", color=c,
                        label=f"{label}, linear prediction")
    a2.set_xlabel("probe x (not fed back)")
    a2.set_ylabel(f"reduction at omega = {omega:.4f}" if len(omegas) == 1 else
                  f"reduction of the forced content, omega = {min(omegas):.3f} .. {max(omegas):.3f}")
    a2.set_title("reduction behind the blocks: measured and predicted")
    a2.legend(loc="upper left", fontsize=8)
    a2.grid(True, which="both", alpha=0.3)
    out = os.path.join(results, f"cfd_{case}_cascade")
    save(fig, out + ".png", rev)
    with open(out + ".json", "w") as fh:
        json.dump({"case": case, "omega": omega, "omegas": omegas, "x0": x0, "probes": rows,
                   "linear": os.path.join(cascade_dir, "cascade.h5") if pred else None}, fh, indent=1)
    print(out + ".png")
    return 0


if __name__ == "__main__":
    if len(sys.argv) not in (3, 4):
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    sys.exit(main(*sys.argv[1:]))
