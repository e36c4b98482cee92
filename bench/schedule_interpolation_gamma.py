"""The frozen-Re guarantee of an interpolated schedule between its members.

Usage: schedule_interpolation_gamma.py HINFLOW OUT.json NAME:FILES [NAME:FILES ...]

FILES is the list of a family's member controllers in the order of their design Re, as
bench_operating_range.sh passes it to cfd.control.schedule.files ('"a.mat", "b.mat", '); each
file's folder holds the member's generalised plant (plant.mat) and point.json (its channel.re).

With cfd.control.schedule.method = "interpolate" the loop runs, between members i and i + 1,
K(l) = (1 - l) K_i + l K_{i+1} (the parallel connection, cfd/loop.hpp), l = (Re - Re_i) / (Re_{i+1}
- Re_i). Member i's model set covers Re_i .. (Re_i + Re_{i+1}) / 2 (its sub-interval, Theorem 1), so
K(l) keeps the H-infinity guarantee there when gamma(P_i, K(l)) < 1 for l in [0, 1/2], and on the
other half when gamma(P_{i+1}, K(l)) < 1 for l in [1/2, 1]. This prints, for every neighbouring
pair, gamma at l = 0, 0.25 and 0.5 on P_i and at l = 0.5, 0.75 and 1 on P_{i+1} (the closed loop
formed here, its norm by `HINFLOW hinfnorm`); l = 0 and 1 are the members themselves, whose gamma
their design.json also reports (printed beside: the check of the closed loop formed here). A grid
of l, not a proof over the continuum. Beside them, each member on its neighbour's plant ("cross"):
a member whose guarantee does not reach the neighbour's model set.
"""
import json
import pathlib
import subprocess
import sys
import tempfile

import numpy as np
import scipy.io as sio
from scipy.linalg import block_diag

HF, OUT = sys.argv[1], pathlib.Path(sys.argv[2])


def member(path):
    m = sio.loadmat(path)
    return {k: np.atleast_2d(m[k]).astype(float) for k in "ABCD"}


def blend(k0, k1, lam):
    return {"A": block_diag(k0["A"], k1["A"]), "B": np.vstack([k0["B"], k1["B"]]),
            "C": np.hstack([(1 - lam) * k0["C"], lam * k1["C"]]), "D": (1 - lam) * k0["D"] + lam * k1["D"]}


def closed_loop(plant, k):
    """The lower LFT of the generalised plant (its last nmeas outputs, last ncon inputs) with k."""
    m = sio.loadmat(plant)
    A, B, C, D = (np.atleast_2d(m[x]).astype(float) for x in "ABCD")
    ny, nu = int(m["nmeas"].item()), int(m["ncon"].item())
    B1, B2, C1, C2 = B[:, :-nu], B[:, -nu:], C[:-ny], C[-ny:]
    D11, D12, D21, D22 = D[:-ny, :-nu], D[:-ny, -nu:], D[-ny:, :-nu], D[-ny:, -nu:]
    Ak, Bk, Ck, Dk = k["A"], k["B"], k["C"], k["D"]
    M = np.linalg.inv(np.eye(nu) - Dk @ D22)  # u = M (Ck xk + Dk C2 x + Dk D21 w)
    Ux, Uk, Uw = M @ Dk @ C2, M @ Ck, M @ Dk @ D21
    Yx, Yk, Yw = C2 + D22 @ Ux, D22 @ Uk, D21 + D22 @ Uw
    Acl = np.block([[A + B2 @ Ux, B2 @ Uk], [Bk @ Yx, Ak + Bk @ Yk]])
    Bcl = np.vstack([B1 + B2 @ Uw, Bk @ Yw])
    Ccl = np.hstack([C1 + D12 @ Ux, D12 @ Uk])
    return {"A": Acl, "B": Bcl, "C": Ccl, "D": D11 + D12 @ Uw}


def gamma(plant, k, tmp):
    """The verified H-infinity norm of the closed loop (`HINFLOW hinfnorm`); inf when unstable."""
    cl = closed_loop(plant, k)
    sio.savemat(tmp / "CL.mat", cl)
    r = subprocess.run([HF, "-q", "hinfnorm", "--model", str(tmp / "CL.mat"), "--json"], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"schedule_interpolation_gamma: hinflow hinfnorm failed: {r.stderr.strip()}")
    j = json.loads(r.stdout)
    return float(j["hinf_norm"]) if j["stable"] else float("inf")


def own_gamma(path):
    """The member's gamma as its design.json reports it for the file the schedule runs."""
    p = pathlib.Path(path)
    d = json.load(open(p.parent / "design.json"))
    if p.name == "controller.mat":
        return float(d["synthesis"]["closed_loop_norm"])
    for e in d["reduction"]:
        if e.get("file") == p.name and isinstance(e.get("gamma"), float):
            return e["gamma"]
    return float("nan")


table = {}
with tempfile.TemporaryDirectory() as t:
    tmp = pathlib.Path(t)
    for arg in sys.argv[3:]:
        name, files = arg.split(":", 1)
        files = [f.strip().strip('"') for f in files.split(",") if f.strip()]
        re = [json.load(open(pathlib.Path(f).parent / "point.json"))["parameters"]["channel.re"] for f in files]
        ks = [member(f) for f in files]
        rows = []
        for i in range(len(files) - 1):
            p0, p1 = pathlib.Path(files[i]).parent / "plant.mat", pathlib.Path(files[i + 1]).parent / "plant.mat"
            row = {"re": [re[i], re[i + 1]], "orders": [ks[i]["A"].shape[0], ks[i + 1]["A"].shape[0]],
                   "gamma_members": [own_gamma(files[i]), own_gamma(files[i + 1])],
                   "lower": {str(l): gamma(p0, blend(ks[i], ks[i + 1], l), tmp) for l in (0.0, 0.25, 0.5)},
                   "upper": {str(l): gamma(p1, blend(ks[i], ks[i + 1], l), tmp) for l in (0.5, 0.75, 1.0)},
                   # each member on the other's plant (outside its own sub-interval, for comparison)
                   "cross": [gamma(p0, ks[i + 1], tmp), gamma(p1, ks[i], tmp)]}
            worst = max(list(row["lower"].values()) + list(row["upper"].values()))
            row["certified"] = bool(worst < 1)
            rows.append(row)
            lo, up = row["lower"], row["upper"]
            print(f"{name}: members {re[i]:.0f} / {re[i + 1]:.0f} (design.json gamma {row['gamma_members'][0]:.4f} / "
                  f"{row['gamma_members'][1]:.4f}): on P_{re[i]:.0f} at l = 0, 0.25, 0.5: {lo['0.0']:.4f}, "
                  f"{lo['0.25']:.3f}, {lo['0.5']:.3f}; on P_{re[i + 1]:.0f} at l = 0.5, 0.75, 1: {up['0.5']:.3f}, "
                  f"{up['0.75']:.3f}, {up['1.0']:.4f}  {'certified' if row['certified'] else 'NOT certified'}; K_{re[i + 1]:.0f} on "
                  f"P_{re[i]:.0f} {row['cross'][0]:.3f}, K_{re[i]:.0f} on P_{re[i + 1]:.0f} {row['cross'][1]:.3f}", flush=True)
        table[name] = rows
        print(f"{name}: {sum(r['certified'] for r in rows)} of {len(rows)} intervals between members keep gamma < 1 "
              "on the grid of l")
tmp_out = OUT.with_name("." + OUT.name + ".tmp")
json.dump(table, open(tmp_out, "w"), indent=2)
tmp_out.rename(OUT)
