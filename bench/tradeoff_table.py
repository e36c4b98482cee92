"""The table of examples/study_tradeoff.toml, from the stored study.

Usage: tradeoff_table.py OUT [HINFLOW]

OUT is the study's --out folder. Every number comes from OUT/study.h5 (/table) and from each
point's OUT/points/<name>/design.json (closed_loop_analysis.probes, the most downstream probe:
20 pi past the last sensor): the worst reduction over the growth band, the band-integrated one (a
flat-spectrum input), the reduction at omega = 0.22 and at the omega of the inlet TS mode
(alpha_r = 1, from `HINFLOW os --alpha-r 1 --json` at the study's Re; interpolated linearly in
omega between the analysis frequencies), gamma and rho*, and the 32-state reduction's gamma, for
each point's gamma target, objective, far-row weight and design.weights.bandwidth.
Prints a markdown table (with the Re, the pair count and the TS omega of each row when the study
varies the configuration, as examples/study_tradeoff_neighbours.toml does) and, for each target of the downstream objective on the paper
configuration (>= 100x at the TS omega, >= 30x band-integrated, >= 10x worst in the band, gamma <
1), the points that meet it. Writes OUT/tradeoff.json.
"""
import json
import pathlib
import subprocess
import sys
import tomllib

import h5py
import numpy as np

OUT = pathlib.Path(sys.argv[1])
HINFLOW = sys.argv[2] if len(sys.argv) > 2 else "build/hinflow"


def text(col):
    return [v.decode() if isinstance(v, bytes) else str(v) for v in col]


t = h5py.File(OUT / "study.h5", "r")["table"]
names, status = text(t["name"][()]), text(t["status"][()])
rows = []
for i, name in enumerate(names):
    j = json.load(open(OUT / "points" / name / "design.json"))
    cfg = tomllib.loads(j["configuration"])  # the point's resolved configuration
    re_ = cfg["channel"]["re"]
    os_ = json.loads(subprocess.run([HINFLOW, "-q", "os", "--re", str(re_), "--alpha-r", "1", "--json"],
                                    check=True, capture_output=True, text=True).stdout)
    w_ts = os_["omega"][0]
    far = j["closed_loop_analysis"]["probes"]["points"][-1]
    w, r = np.array(far["omega"]), np.array(far["reduction"])
    red = j["reduction"] if isinstance(j.get("reduction"), list) else []
    k32 = [e.get("gamma") if e.get("gamma") is not None else "fails" for e in red
           if e.get("order") == 32 and e.get("method") == "performance"]
    rows.append({
        "name": name,
        "re": float(re_),
        "pairs": int(cfg["design"]["pairs"]),
        "gamma_target": float(cfg["design"]["gamma_target"]),
        "objective": cfg["design"]["objective"],
        "objective_weight": float(cfg["design"]["objective_weight"]),
        "bandwidth": float(cfg["design"]["weights"]["bandwidth"]),
        "status": status[i],
        "gamma": float(t["gamma"][i]),
        "rho": float(t["rho"][i]),
        "omega_ts": w_ts,
        "reduction_ts": float(np.interp(w_ts, w, r)),
        "reduction_022": float(t["reduction_022"][i]),
        "worst_in_band": far["reduction_min_in_growth_band"],
        "omega_of_worst": far["omega_of_min"],
        "band_rms": far["reduction_band_rms_flat_spectrum"],
        "gamma_32": k32[0] if k32 else None,
    })

varies = len({(r["re"], r["pairs"]) for r in rows}) > 1  # a study over configurations: name each row's
lead = "| Re | pairs | TS ω " if varies else ""
print(lead + "| γ target | objective | weight | bandwidth | γ | ρ* | at TS ω | at 0.22 | worst in band (ω) | band rms | γ of K32 |")
print(("|---|---|---" if varies else "") + "|---|---|---|---|---|---|---|---|---|---|---|")
for r in rows:
    g32 = "%.4f" % r["gamma_32"] if isinstance(r["gamma_32"], float) else (r["gamma_32"] or "-")
    row_lead = f"| {r['re']:g} | {r['pairs']} | {r['omega_ts']:.4f} " if varies else ""
    print(row_lead + f"| {r['gamma_target']:g} | {r['objective']} | {r['objective_weight'] if r['objective'] == 'downstream' else '-'} "
          f"| {r['bandwidth']:g} | {r['gamma']:.4f} | {r['rho']:.3g} | {r['reduction_ts']:.3g} "
          f"| {r['reduction_022']:.3g} | {r['worst_in_band']:.3g} ({r['omega_of_worst']:.3f}) | {r['band_rms']:.3g} | {g32} |")
targets = [("reduction at the TS omega >= 100", lambda r: r["reduction_ts"] >= 100),
           ("band rms >= 30", lambda r: r["band_rms"] >= 30),
           ("worst in band >= 10", lambda r: r["worst_in_band"] >= 10)]
ok = [r for r in rows if r["status"] == "ok"]
for label, f in targets:
    print(f"{label}: {', '.join(r['name'] for r in ok if f(r)) or 'none'}")
print("all three: " + (", ".join(r["name"] for r in ok if all(f(r) for _, f in targets)) or "none"))
if not varies:
    print(f"omega of the TS mode (alpha_r = 1): {rows[0]['omega_ts']:.4f}")
tmp = OUT / "tradeoff.json.tmp"
tmp.write_text(json.dumps(rows, indent=1))
tmp.rename(OUT / "tradeoff.json")
