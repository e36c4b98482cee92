"""The table and figures of bench_operating_range.sh, from the stored runs.

Usage: operating_range_table.py OUT

Every number comes from OUT/runs/<name>/simulation.h5 (the series of the sensors and of the peak
wall velocity) and OUT/robust_32.json (the robust controller's gamma on each plant): the rms wall
shear at sensor 4 (column 4 of cfd.sensors.x) and at the far probe (column 6, 20 pi past sensor 4),
uncontrolled / controlled, over the last quarter of a fixed-Re run and over each quarter of the
drifting run; the peak |v_w| over the whole run. Writes OUT/operating_range.json,
OUT/operating_range.png (reduction against Re) and OUT/operating_range_drift.png.
"""
import json
import pathlib
import sys

import h5py
import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

OUT = pathlib.Path(sys.argv[1])
KINDS = ["nominal", "scheduled", "robust", "fxlms"]
RES = [8000, 9000, 10000, 11000, 12000]
POINTS = {"sensor 4": 4, "far probe": 6}


def series(name):
    f = h5py.File(OUT / "runs" / name / "simulation.h5", "r")
    s = f["series"]
    return (s["t"][()], s["sensor_shear"][()], s["max_abs_wall_velocity"][()],
            s["re"][()] if "re" in s else None)


def rms(y):
    """As summary.json's sensor_rms_last_quarter: the rms of the shear perturbation."""
    return np.sqrt((y ** 2).mean(axis=0))


def windows(t, parts):
    """Index ranges of the last quarter (parts = 1) or of the four quarters (parts = 4)."""
    n = len(t)
    if parts == 1:
        return [slice(n - max(1, n // 4), n)]
    return [slice(q * n // 4, (q + 1) * n // 4) for q in range(4)]


def reductions(run, ref, parts):
    t, y, v, _ = series(run)
    tr, yr, _, _ = series(ref)
    assert len(t) == len(tr) and np.allclose(t, tr), (run, ref)
    out = {}
    for label, col in POINTS.items():
        out[label] = [float(rms(yr[w, col]) / rms(y[w, col])) for w in windows(t, parts)]
    out["peak_wall_velocity"] = float(np.max(v))
    return out


table = {"fixed_re": {}, "drift": {}}
for k in KINDS:
    table["fixed_re"][k] = {}
    for re in RES:
        run = f"re{re}_{k}"
        if not (OUT / "runs" / run / "simulation.h5").exists():
            table["fixed_re"][k][str(re)] = None
            continue
        table["fixed_re"][k][str(re)] = reductions(run, f"re{re}_open", 1)
table["slow_drift"] = {}
for k in KINDS + ["scheduled_warm", "member"]:
    for key, pre in (("drift", "drift"), ("slow_drift", "slow")):
        run = f"{pre}_{k}"
        have = (OUT / "runs" / run / "simulation.h5").exists() and (OUT / "runs" / f"{pre}_open" / "simulation.h5").exists()
        table[key][k] = reductions(run, f"{pre}_open", 4) if have else None
robust = json.load(open(OUT / "robust_32.json"))
table["robust_gamma"] = {"start": [p["gamma_start"] for p in robust["plants"]],
                         "tuned": [p["gamma"] for p in robust["plants"]],
                         "plants": [p["plant"] for p in robust["plants"]]}
json.dump(table, open(OUT / "operating_range.json", "w"), indent=2)

# ---- printed table ----
print("Reduction of the rms wall shear (uncontrolled / controlled, last quarter), 768 x 49, t = 0..600")
print(f"{'controller':<10} {'point':<10} " + " ".join(f"{re:>8}" for re in RES) + "   peak |v_w|")
for k in KINDS:
    for label in POINTS:
        row = [table["fixed_re"][k][str(re)] for re in RES]
        cells = " ".join(f"{r[label][0]:8.1f}" if r else f"{'-':>8}" for r in row)
        peak = max((r["peak_wall_velocity"] for r in row if r), default=float("nan"))
        print(f"{k:<10} {label:<10} {cells}   {peak:.2e}")
for key, span in (("drift", 600), ("slow_drift", 2000)):
    print(f"Re drifting 8000 -> 12000 -> 8000 over t = 0..{span}: reduction per quarter of the run, peak |v_w|")
    for k in KINDS + ["scheduled_warm", "member"]:
        d = table[key].get(k)
        if not d:
            if k != "member":  # the member alone runs in the slow drift only
                print(f"{k:<14} (no run)")
            continue
        for label in POINTS:
            print(f"{k:<14} {label:<10} " + " ".join(f"{v:8.1f}" for v in d[label]) + f"   {d['peak_wall_velocity']:.2e}")
# the designs' linear prediction at the far probe at the drift's forcing frequency (frozen Re)
w_drift = json.load(open(OUT / "runs" / "slow_open" / "summary.json"))["forcing_omega"][0] \
    if (OUT / "runs" / "slow_open" / "summary.json").exists() else None
if w_drift:
    def far_at(design_dir, w):
        far = json.load(open(design_dir / "design.json"))["closed_loop_analysis"]["probes"]["points"][-1]
        return float(np.interp(w, far["omega"], far["reduction"]))
    members = sorted((json.load(open(p))["parameters"]["channel.re"], p.parent)
                     for p in (OUT / "schedule" / "points").glob("p*/point.json"))
    preds = [("nominal (Re 1e4)", OUT / "nominal")] + [(f"member {re:.0f}", d) for re, d in members]
    table["predicted_far_at_drift_omega"] = {"omega": w_drift, **{n: far_at(d, w_drift) for n, d in preds}}
    print(f"design's linear reduction at the far probe at the drift's omega {w_drift:.4f} (frozen Re of each design): " +
          ", ".join(f"{n} {far_at(d, w_drift):.1f}" for n, d in preds))
json.dump(table, open(OUT / "operating_range.json", "w"), indent=2)
print("robust controller (hinflow tune over the members' plants): gamma start -> tuned: " +
      ", ".join(f"{a:.3f} -> {b:.3f}" for a, b in zip(table["robust_gamma"]["start"], table["robust_gamma"]["tuned"])))

# ---- figures ----
fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
for ax, label in zip(axes, POINTS):
    for k in KINDS:
        xs = [re for re in RES if table["fixed_re"][k][str(re)]]
        ys = [table["fixed_re"][k][str(re)][label][0] for re in xs]
        ax.semilogy(xs, ys, "o-", label=k)
    ax.axhline(30, color="0.5", ls="--", lw=1)
    ax.set_xlabel("Re")
    ax.set_title(f"rms wall shear reduction, {label}")
    ax.grid(True, which="both", alpha=0.3)
axes[0].set_ylabel("uncontrolled / controlled")
axes[0].legend()
fig.tight_layout()
fig.savefig(OUT / "operating_range.png", dpi=120)

def running_rms(t, y, width):
    """rms over a sliding window of the given width in t (centred), the envelope of a wave."""
    n = max(1, int(round(width / (t[1] - t[0]))))
    c = np.concatenate([[0.0], np.cumsum(y ** 2)])
    r = np.sqrt((c[n:] - c[:-n]) / n)
    return t[n // 2: n // 2 + len(r)], r


fig, axes = plt.subplots(2, 1, figsize=(10, 7.5))
period = 2 * np.pi / 0.247  # the inlet mode's period at Re(0) = 8000 (omega 0.247)
col = POINTS["far probe"]
for ax, (key, pre, span) in zip(axes, (("drift", "drift", 600), ("slow_drift", "slow", 2000))):
    if not (OUT / "runs" / f"{pre}_open" / "simulation.h5").exists():
        ax.set_visible(False)
        continue
    t, y, _, re = series(f"{pre}_open")
    ax.semilogy(*running_rms(t, y[:, col], period), color="0.4", lw=1.5, label="uncontrolled")
    for k in KINDS + ["scheduled_warm"]:
        if table[key][k]:
            tk, yk, _, _ = series(f"{pre}_{k}")
            ax.semilogy(*running_rms(tk, yk[:, col], period), lw=1, label=k)
    ax.set_xlabel("t")
    ax.set_ylabel("rms shear, far probe (one period)")
    ax.legend(loc="lower left", ncol=3, fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    if re is not None:
        ax2 = ax.twinx()
        ax2.plot(t, re, "k--", lw=1)
        ax2.set_ylabel("Re(t) (dashed)")
    ax.set_title(f"Re drifting 8000 -> 12000 -> 8000 over t = 0..{span} (768 x 49)")
fig.tight_layout()
fig.savefig(OUT / "operating_range_drift.png", dpi=120)
