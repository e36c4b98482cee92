"""How far the incoming controller's own free response grows after a switch, per transfer rule.

Usage: bumpless_free_response.py DIR [DIR ...]

Each DIR holds a controller.h5 (A, B, C, D) — the members of a family, e.g. a study's
OUT/points/p000 .. p004, or CONTROLLER.h5 files directly. For each controller and for the two
state transfers of cfd.control.schedule.transfer that make u continuous (C x = r), it prints
the worst growth of the free response over directions r,
    max over t in [0, 200] of  sigma_max(C e^{A t} X)   (X: the map r -> x),
the time of that maximum, and the free-response energy sigma_max(X^T W X) (W: the observability
Gramian). min_norm: X = C^+; bumpless: the least-energy state, computed here a second way, by the
closed form X = W^{-1} C^T (C W^{-1} C^T)^{-1} with W^{-1} on W's eigenvalues above 1e-12 of the
largest (cfd/actuation.hpp computes it by the null-space method). Only stable controllers (the
discounted Gramian of an unstable one is not computed here).
"""
import pathlib
import sys

import h5py
import numpy as np
import scipy.linalg as sl


def peak(A, C, X, dt=0.5, t_end=200.0):
    E = sl.expm(A * dt)
    M, best, at = X.copy(), 0.0, 0.0
    for k in range(int(t_end / dt) + 1):
        g = np.linalg.norm(C @ M, 2)
        if g > best:
            best, at = g, k * dt
        M = E @ M
    return best, at


print(f"{'controller':<48} {'n':>4}  {'min_norm: peak (t)':>22} {'energy':>9}  {'bumpless: peak (t)':>22} {'energy':>9}")
for arg in sys.argv[1:]:
    p = pathlib.Path(arg)
    f = h5py.File(p / "controller.h5" if p.is_dir() else p, "r")
    A, C = f["A"][()], f["C"][()]
    if np.linalg.eigvals(A).real.max() >= 0:
        print(f"{arg:<48} unstable controller: skipped")
        continue
    W = sl.solve_continuous_lyapunov(A.T, -C.T @ C)
    w, V = np.linalg.eigh(0.5 * (W + W.T))
    w = np.maximum(w, 1e-12 * w.max())
    Wi = V @ np.diag(1 / w) @ V.T
    rows = {"min_norm": np.linalg.pinv(C), "bumpless": Wi @ C.T @ np.linalg.inv(C @ Wi @ C.T)}
    out = []
    for X in rows.values():
        g, t = peak(A, C, X)
        out.append(f"{g:>12.3g} ({t:5.1f}) {np.linalg.norm(X.T @ W @ X, 2):>9.3g}")
    print(f"{arg:<48} {A.shape[0]:>4}  {out[0]:>22}  {out[1]:>22}")
