"""The table and figures of bench_operating_range.sh, from the stored runs (a run, a family or the
robust controller that is not there is left out: "-" in the tables).

Usage: operating_range_table.py OUT [HINFLOW]

Every number comes from OUT/runs/<name>/simulation.h5 (the series of the sensors and of the peak
wall velocity) and OUT/robust_32.json (the robust controller's gamma on each plant): the rms wall
shear at sensor 4 (column 4 of cfd.sensors.x) and at the far probe (column 6, 20 pi past sensor 4),
uncontrolled / controlled, over the last quarter of a fixed-Re run and over each quarter of the
drifting run; the peak |v_w| over the whole run; likewise between the dense families' members
(OUT/runs/mid<Re>_*, switched and interpolated) and at the paper's setting (OUT/runs/paper<Re>_*
and, the packet, paperpk<Re>_*, when HINFLOW_BENCH_PAPER=1 ran them); the interpolated families' gamma between the members from
OUT/interpolation_gamma.json. Writes OUT/operating_range.json, OUT/operating_range.png (reduction
against Re, the between-members runs as open squares / crosses) and OUT/operating_range_drift.png.

The certificates come from the designs' design.json "reynolds_robustness" (OUT/nominal and every
member of OUT/schedule, OUT/schedule_fine, OUT/schedule_down, OUT/schedule_fine_down,
OUT/schedule_fine_wide): on the 17-point grid 8000, 8250, ..., 12000, the
controller the scheduler runs there (the member nearest in Re; at a switching point both
neighbours, the worse counted), the Theorem-1 ratio of the data at that Re against its model set
(<= 1: covered, with gamma < 1 robust stability), and its linear reduction at the far probe at the
omega of the inlet TS mode (alpha_r = 1, from `HINFLOW os --alpha-r 1 --json` at that Re).
"""
import json
import pathlib
import subprocess
import sys
import tomllib

import h5py
import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

OUT = pathlib.Path(sys.argv[1])
HINFLOW = sys.argv[2] if len(sys.argv) > 2 else "build/hinflow"
FINE = [8000 + 250 * i for i in range(17)]
KINDS = ["nominal", "scheduled", "scheduled_fine", "scheduled_down", "scheduled_fine_down", "scheduled_fine_wide", "robust",
         "fxlms"]
FAMILIES = {"scheduled": ("schedule", 5), "scheduled_fine": ("schedule_fine", 9), "scheduled_down": ("schedule_down", 5),
            "scheduled_fine_down": ("schedule_fine_down", 9), "scheduled_fine_wide": ("schedule_fine_wide", 9)}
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
    s = json.load(open(OUT / "runs" / run / "summary.json"))
    if s["status"] == "diverged":  # a run that stopped: where and when, no reduction
        return {"diverged": True, "t_fail": s["t_fail"], "x_fail": s["x_fail"]}
    t, y, v, _ = series(run)
    tr, yr, _, _ = series(ref)
    assert len(t) == len(tr) and np.allclose(t, tr), (run, ref)
    out = {}
    for label, col in POINTS.items():
        out[label] = [float(rms(yr[w, col]) / rms(y[w, col])) for w in windows(t, parts)]
    out["peak_wall_velocity"] = float(np.max(v))
    return out


def fixed_re_table(pre, kinds, res):
    """{kind: {Re: last-quarter reductions}} of the runs OUT/runs/<pre><Re>_<kind> against <pre><Re>_open."""
    out = {}
    for k in kinds:
        out[k] = {}
        for re in res:
            run = f"{pre}{re}_{k}"
            have = (OUT / "runs" / run / "simulation.h5").exists() and (OUT / "runs" / f"{pre}{re}_open" / "simulation.h5").exists()
            out[k][str(re)] = reductions(run, f"{pre}{re}_open", 1) if have else None
    return out


def print_fixed_re(title, tab, kinds, res, width):
    """One row per kind and point: the reduction at each Re (div: diverged, -: not run) and the peak |v_w|."""
    print(title)
    print(f"{'controller':<{width}} {'point':<10} " + " ".join(f"{re:>8}" for re in res) + "   peak |v_w|")
    for k in kinds:
        for label in POINTS:
            row = [tab[k][str(re)] for re in res]
            cells = " ".join(f"{r[label][0]:8.1f}" if r and not r.get("diverged") else f"{'div' if r else '-':>8}" for r in row)
            peak = max((r["peak_wall_velocity"] for r in row if r and not r.get("diverged")), default=float("nan"))
            print(f"{k:<{width}} {label:<10} {cells}   {peak:.2e}")


table = {"fixed_re": fixed_re_table("re", KINDS, RES), "packet": fixed_re_table("pk", KINDS, RES), "drift": {}}
table["slow_drift"] = {}
DRIFT_KINDS = KINDS + ["scheduled_warm", "scheduled_down_warm", "scheduled_bumpless", "scheduled_fine_bumpless",
                       "scheduled_down_bumpless", "scheduled_min_norm", "scheduled_down_min_norm",
                       "scheduled_fine_interp", "scheduled_fine_down_interp", "scheduled_fine_down_blend25",
                       "scheduled_fine_down_blend50", "scheduled_fine_blend50"]
for k in DRIFT_KINDS + ["member"]:
    for key, pre in (("drift", "drift"), ("slow_drift", "slow")):
        run = f"{pre}_{k}"
        have = (OUT / "runs" / run / "simulation.h5").exists() and (OUT / "runs" / f"{pre}_open" / "simulation.h5").exists()
        table[key][k] = reductions(run, f"{pre}_open", 4) if have else None

# ---- certificates on the fine grid ----
def omega_ts(re):
    out = subprocess.run([HINFLOW, "-q", "os", "--re", str(float(re)), "--alpha-r", "1", "--json"],
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out)["omega"][0]


def analysed(design_dir):
    """{Re: (Theorem-1 ratio, certified, far-probe reduction per omega)} of one design, its own Re included."""
    j = json.load(open(design_dir / "design.json"))
    own = tomllib.loads(j["configuration"])["channel"]["re"]
    far = j["closed_loop_analysis"]["probes"]["points"][-1]
    out = {float(own): {"ratio": j["validation"]["final_worst_norm_ratio"], "certified": j["robust_stability_guaranteed"],
                        "omega": far["omega"], "reduction": far["reduction"], "gamma": j["synthesis"]["gamma"]}}
    for e in j.get("reynolds_robustness", {}).get("reynolds", []):
        f = e["probes"]["points"][-1]
        out[float(e["re"])] = {"ratio": e["model_set_worst_ratio"], "certified": e["certified_stable"],
                               "omega": f["omega"], "reduction": f["reduction"], "gamma": j["synthesis"]["gamma"]}
    return own, out


def certificates(dirs):
    """Per Re of FINE: the scheduler's member(s) there and what their analysis says (None: not analysed)."""
    members = sorted(analysed(d) for d in dirs)
    res = [m[0] for m in members]
    rows = {}
    for re in FINE:
        dist = [abs(re - r) for r in res]
        used = [i for i, d in enumerate(dist) if abs(d - min(dist)) < 1e-9]  # both at a switching point
        entries = [members[i][1].get(float(re)) for i in used]
        if any(e is None for e in entries):
            rows[str(re)] = None
            continue
        w = omega_ts(re)
        worst = max(entries, key=lambda e: e["ratio"])
        rows[str(re)] = {"members": [res[i] for i in used], "ratio": worst["ratio"],
                         "certified": all(e["certified"] for e in entries),
                         "omega_ts": w,
                         "reduction_far_ts": min(float(np.interp(w, e["omega"], e["reduction"])) for e in entries)}
    return rows


table["certificates"] = {}
for name, (folder, count) in {"nominal": ("nominal", 1), **FAMILIES}.items():
    dirs = [OUT / "nominal"] if name == "nominal" else sorted((OUT / folder / "points").glob("p*"))
    if len(dirs) == count and all((d / "design.json").exists() for d in dirs):
        table["certificates"][name] = certificates(dirs)
# between the dense families' members: switching against interpolation
MID = [8250, 9250, 10250, 11250, 11750]
MID_KINDS = ["nominal", "scheduled_fine", "scheduled_fine_interp", "scheduled_fine_down", "scheduled_fine_down_interp",
             "scheduled_fine_wide"]
table["between_members"] = fixed_re_table("mid", MID_KINDS, MID)
# the paper's setting (1536 x 65, t = 0..2000) at the ends of the range and at 1e4 (HINFLOW_BENCH_PAPER=1)
PAPER_RE, PAPER_KINDS = [8000, 10000, 12000], ["nominal", "scheduled_fine_down", "scheduled_fine_wide"]
table["paper_setting"] = fixed_re_table("paper", PAPER_KINDS, PAPER_RE)
PAPER_PACKET_KINDS = ["nominal", "scheduled_fine_wide"]
table["paper_setting_packet"] = fixed_re_table("paperpk", PAPER_PACKET_KINDS, PAPER_RE)
if (OUT / "interpolation_gamma.json").exists():
    table["interpolation_gamma"] = json.load(open(OUT / "interpolation_gamma.json"))

if (OUT / "robust_32.json").exists():
    robust = json.load(open(OUT / "robust_32.json"))
    table["robust_gamma"] = {"start": [p["gamma_start"] for p in robust["plants"]],
                             "tuned": [p["gamma"] for p in robust["plants"]],
                             "plants": [p["plant"] for p in robust["plants"]]}
json.dump(table, open(OUT / "operating_range.json", "w"), indent=2)

# ---- printed table ----
for key, what in (("fixed_re", "single inlet mode"), ("packet", "wave packet (five modes)")):
    print_fixed_re(f"Reduction of the rms wall shear (uncontrolled / controlled, last quarter), {what}, 768 x 49, t = 0..600",
                   table[key], KINDS, RES, 20)
print_fixed_re("Between the dense families' members (single inlet mode, last quarter): switching runs the member of the "
               "lower Re, interpolation the mean of both neighbours", table["between_members"], MID_KINDS, MID, 28)
if any(r for k in PAPER_KINDS for r in table["paper_setting"][k].values()):
    print_fixed_re("The paper's setting (1536 x 65, dt = 0.025, t = 0..2000), single inlet mode, last quarter",
                   table["paper_setting"], PAPER_KINDS, PAPER_RE, 28)
if any(r for k in PAPER_PACKET_KINDS for r in table["paper_setting_packet"][k].values()):
    print_fixed_re("The paper's setting (1536 x 65, dt = 0.025, t = 0..2000), wave packet (five modes), last quarter",
                   table["paper_setting_packet"], PAPER_PACKET_KINDS, PAPER_RE, 28)
for fam, rows in table.get("interpolation_gamma", {}).items():
    print(f"interpolated {fam}: gamma of (1 - l) K_i + l K_(i+1) on P_i at l = 0, 0.25, 0.5 | on P_(i+1) at l = 0.5, "
          "0.75, 1 | K_(i+1) on P_i, K_i on P_(i+1)")
    for r in rows:
        lo, up = r["lower"], r["upper"]
        print(f"  {r['re'][0]:>6.0f} / {r['re'][1]:<6.0f} {lo['0.0']:7.4f} {lo['0.25']:7.3f} {lo['0.5']:7.3f} | "
              f"{up['0.5']:7.3f} {up['0.75']:7.3f} {up['1.0']:7.4f} | {r['cross'][0]:6.3f} {r['cross'][1]:6.3f}  "
              f"{'certified' if r['certified'] else 'not certified'}")
for key, span in (("drift", 600), ("slow_drift", 2000)):
    print(f"Re drifting 8000 -> 12000 -> 8000 over t = 0..{span}: reduction per quarter of the run, peak |v_w|")
    for k in DRIFT_KINDS + ["member"]:
        d = table[key].get(k)
        if not d:
            if k != "member":  # the member alone runs in the slow drift only
                print(f"{k:<28} (no run)")
            continue
        if d.get("diverged"):
            print(f"{k:<28} diverged at t = {d['t_fail']:.1f}, x = {d['x_fail']:.1f}")
            continue
        for label in POINTS:
            print(f"{k:<28} {label:<10} " + " ".join(f"{v:8.1f}" for v in d[label]) + f"   {d['peak_wall_velocity']:.2e}")
# the designs' linear prediction at the far probe at the drift's forcing frequency (frozen Re)
w_drift = json.load(open(OUT / "runs" / "slow_open" / "summary.json"))["forcing_omega"][0] \
    if (OUT / "runs" / "slow_open" / "summary.json").exists() else None
if w_drift:
    def far_at(design_dir, w):
        far = json.load(open(design_dir / "design.json"))["closed_loop_analysis"]["probes"]["points"][-1]
        return float(np.interp(w, far["omega"], far["reduction"]))
    def members(family):
        return sorted((json.load(open(p))["parameters"]["channel.re"], p.parent)
                      for p in (OUT / family / "points").glob("p*/point.json"))
    preds = ([("nominal (Re 1e4)", OUT / "nominal")] + [(f"member {re:.0f}", d) for re, d in members("schedule")]
             + [(f"dense member {re:.0f}", d) for re, d in members("schedule_fine")]
             + [(f"downstream member {re:.0f}", d) for re, d in members("schedule_down")]
             + [(f"dense downstream member {re:.0f}", d) for re, d in members("schedule_fine_down")]
             + [(f"dense wide member {re:.0f}", d) for re, d in members("schedule_fine_wide")])
    preds = [(n, d) for n, d in preds if (d / "design.json").exists()]
    table["predicted_far_at_drift_omega"] = {"omega": w_drift, **{n: far_at(d, w_drift) for n, d in preds}}
    print(f"design's linear reduction at the far probe at the drift's omega {w_drift:.4f} (frozen Re of each design): " +
          ", ".join(f"{n} {far_at(d, w_drift):.1f}" for n, d in preds))
json.dump(table, open(OUT / "operating_range.json", "w"), indent=2)
for name, rows in table["certificates"].items():
    print(f"certificate of {name} on the fine grid: Re, member(s) used, Theorem-1 ratio (<= 1: covered), "
          "certified, linear reduction at the far probe at the TS omega")
    for re in FINE:
        r = rows[str(re)]
        if r is None:
            print(f"  {re:>6}  (not analysed)")
            continue
        print(f"  {re:>6}  {'/'.join(f'{m:.0f}' for m in r['members']):>11}  {r['ratio']:12.8g}  "
              f"{'yes' if r['certified'] else 'no ':>3}  {r['reduction_far_ts']:8.1f}")
    got = [r for r in rows.values() if r]
    print(f"  {sum(r['certified'] for r in got)} of {len(got)} analysed Re certified")
if "robust_gamma" in table:
    print("robust controller (hinflow tune over the members' plants): gamma start -> tuned: " +
          ", ".join(f"{a:.3f} -> {b:.3f}" for a, b in zip(table["robust_gamma"]["start"], table["robust_gamma"]["tuned"])))

# ---- figures ----
fig, axes = plt.subplots(2, 2, figsize=(10, 9.5), sharey=True, sharex=True)
for row, (key, what) in zip(axes, (("fixed_re", "single mode"), ("packet", "wave packet"))):
    for ax, label in zip(row, POINTS):
        for c, k in enumerate(KINDS):
            xs = [re for re in RES if table[key][k][str(re)] and not table[key][k][str(re)].get("diverged")]
            ys = [table[key][k][str(re)][label][0] for re in xs]
            if xs:
                ax.semilogy(xs, ys, "o", color=f"C{c}", label=k + " (nonlinear)")
            cert = table["certificates"].get(k)
            if key == "fixed_re" and label == "far probe" and cert:  # the design's linear prediction there
                xr = [re for re in FINE if cert[str(re)]]
                ax.semilogy(xr, [cert[str(re)]["reduction_far_ts"] for re in xr], "-", color=f"C{c}", lw=1,
                            label=k + " (linear)")
        if key == "fixed_re":  # between the dense families' members: squares switched, crosses interpolated
            for k in MID_KINDS:
                base = k.removesuffix("_interp")
                xs = [re for re in MID if table["between_members"][k][str(re)]]
                if xs:
                    ax.semilogy(xs, [table["between_members"][k][str(re)][label][0] for re in xs],
                                "x" if k.endswith("_interp") else "s", mfc="none", color=f"C{KINDS.index(base)}",
                                label=k.replace("_interp", " interpolated") + " (between members)")
        ax.axhline(30, color="0.5", ls="--", lw=1)
        ax.set_title(f"{what}: rms wall shear reduction, {label}", fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
    row[0].set_ylabel("uncontrolled / controlled")
for ax in axes[1]:
    ax.set_xlabel("Re")
handles, labels = axes[0][1].get_legend_handles_labels()  # every controller, nonlinear and linear
fig.tight_layout(rect=(0, 0.19, 1, 1))
fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=8)
fig.savefig(OUT / "operating_range.png", dpi=120)

def running_rms(t, y, width):
    """rms over a sliding window of the given width in t (centred), the envelope of a wave."""
    n = max(1, int(round(width / (t[1] - t[0]))))
    c = np.concatenate([[0.0], np.cumsum(y ** 2)])
    r = np.sqrt((c[n:] - c[:-n]) / n)
    return t[n // 2: n // 2 + len(r)], r


fig, axes = plt.subplots(2, 1, figsize=(10, 8.5))
# the controllers of the fixed-Re table (default transfer), the interpolated dense downstream family, and
# other transfers to show what they cost
DRAWN = KINDS + ["scheduled_bumpless", "scheduled_down_min_norm", "scheduled_fine_down_interp"]
period = 2 * np.pi / 0.247  # the inlet mode's period at Re(0) = 8000 (omega 0.247)
col = POINTS["far probe"]
for ax, (key, pre, span) in zip(axes, (("drift", "drift", 600), ("slow_drift", "slow", 2000))):
    if not (OUT / "runs" / f"{pre}_open" / "simulation.h5").exists():
        ax.set_visible(False)
        continue
    t, y, _, re = series(f"{pre}_open")
    ax.semilogy(*running_rms(t, y[:, col], period), color="0.4", lw=1.5, label="uncontrolled")
    for c, k in enumerate(DRAWN):
        if table[key].get(k):
            tk, yk, _, _ = series(f"{pre}_{k}")
            lab = k + (" (diverged)" if table[key][k].get("diverged") else "")
            color = "k" if k.endswith("_interp") else f"C{c}"  # C7 is grey, like the uncontrolled line
            ax.semilogy(*running_rms(tk, yk[:, col], period), lw=1, color=color, label=lab,
                        ls="--" if k in ("scheduled_bumpless", "scheduled_down_min_norm") else "-")
    ax.set_xlabel("t")
    ax.set_ylabel("rms shear, far probe (one period)")
    ax.grid(True, which="both", alpha=0.3)
    if re is not None:
        ax2 = ax.twinx()
        ax2.plot(t, re, "k--", lw=1)
        ax2.set_ylabel("Re(t) (dashed)")
    ax.set_title(f"Re drifting 8000 -> 12000 -> 8000 over t = 0..{span} (768 x 49)")
handles, labels = axes[0].get_legend_handles_labels()
fig.tight_layout(rect=(0, 0.08, 1, 1))
fig.legend(handles, labels, loc="lower center", ncol=5, fontsize=8)
fig.savefig(OUT / "operating_range_drift.png", dpi=120)
