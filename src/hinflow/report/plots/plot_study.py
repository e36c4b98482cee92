#!/usr/bin/python3
"""Figures of a design study, from `hinflow study` output (study.h5 /table).

usage: plot_study.py STUDY.h5 OUTDIR
Writes study_gamma.png (gamma against the grid parameters: one panel per grid key, one line per
combination of the other keys; gamma = 1 marked; the closed-loop gamma of the reduced controllers
of the primary method (design.reduction.methods[0], entries without ":method") beside it: triangles,
one dashed line per order, and the smallest order with gamma < 1 as a labelled star; the other
methods' reductions are left out) and study_reduction.png (the design's downstream
reduction at omega = 0.22 and, where the nonlinear check ran, the nonlinear reduction) and, for a
study with study.cascade, study_cascade.png (the cascade's reduction at cascade.x_end against the
blocks' spacing, linear and nonlinear).
A linked grid axis (several keys set together) is one category per setting, its points and
groups named by what each setting changes from the most common value of each of its keys.
Filled markers: status ok (gamma < 1, robust stability guaranteed); open: no_guarantee or
amplifies (guaranteed, but the shear grows downstream of the last sensor); failed and pending
points are listed in the title. Everything plotted is read from the file; each PNG carries
the version, git revision and the study's configuration in its metadata.
"""
import json
import os
from collections import Counter
import re
import sys
import textwrap

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import LogFormatterSciNotation  # noqa: E402
import numpy as np  # noqa: E402


def text(a):
    return [v.decode() if isinstance(v, bytes) else str(v) for v in a]


def axis_values(col):
    """Numbers for a grid column: numbers as they are, strings like '2pi', '2.3*pi', 'pi/50' evaluated."""
    if col.dtype.kind in "fiu":
        return col.astype(float), None
    labels = text(col)
    vals = []
    for s in labels:
        m = re.fullmatch(r"\s*([-+0-9.eE]*)\s*\*?\s*pi\s*(?:/\s*([0-9.eE+-]+))?\s*", s)
        try:
            if m:
                a = float(m.group(1)) if m.group(1) not in ("", "+", "-") else (-1.0 if m.group(1) == "-" else 1.0)
                vals.append(a * np.pi / (float(m.group(2)) if m.group(2) else 1.0))
            else:
                vals.append(float(s))
        except ValueError:  # categorical: one position per distinct value, in the order they appear
            cats = list(dict.fromkeys(labels))
            return np.array([float(cats.index(v)) for v in labels]), cats
    return np.array(vals), None


def save(fig, path, meta):
    fig.tight_layout()
    tmp = os.path.join(os.path.dirname(path) or ".", "." + os.path.basename(path) + ".tmp")
    fig.savefig(tmp, dpi=130, format="png", metadata=meta)
    os.replace(tmp, path)
    plt.close(fig)


# one marker per reduced order, in decreasing order
REDUCED_MARKERS = "v^<>dph"


def reduced_entries(orders_text, gammas_text):
    """(order, method, gamma) of one point from its text columns ("32 32:hankel 32:performance_smallest");
    method "" for the primary method."""
    out = []
    for o, g in zip(orders_text.split(), gammas_text.split()):
        order, _, method = o.partition(":")
        try:
            out.append((int(order), method, float(g)))
        except ValueError:  # "error"
            continue
    return out


def reduced_series(ax, t, x, idx, color, group_label, labelled=True):
    """The reduced controllers' gamma of one group; labelled=False: no legend entries (the caller
    adds one generic entry per marker where there are many groups)."""
    orders, gammas = text(t["reduced_orders"][()]), text(t["reduced_gamma"][()])
    fixed = {}
    smallest = False
    for i in idx:
        for order, method, g in reduced_entries(orders[i], gammas[i]):
            if method == "":
                fixed.setdefault(order, []).append((x[i], g))
            elif method.endswith("_smallest") and np.isfinite(g):
                smallest = True
                ax.plot(x[i], g, "*", color=color, ms=9)
                ax.annotate(f"{order}", (x[i], g), textcoords="offset points", xytext=(5, -10), fontsize=7, color=color)
    prefix = f"{group_label}: " if group_label else ""
    for k, (order, pts) in enumerate(sorted(fixed.items(), reverse=True)):
        xs = np.array([p[0] for p in pts])
        gs = np.array([p[1] for p in pts])
        ok = np.isfinite(gs)
        missing = len(gs) - int(ok.sum())
        label = prefix + f"{order} states" + (f" ({missing} unstable, not shown)" if missing else "")
        ax.plot(xs[ok], gs[ok], REDUCED_MARKERS[k % len(REDUCED_MARKERS)] + "--", color=color, mfc="none", lw=0.8,
                label=label if labelled else None)
    if smallest and labelled:
        ax.plot([], [], "*", color=color, ms=9, label=prefix + "smallest order with gamma < 1")
    return sorted(fixed, reverse=True), smallest


def value_text(t, k):
    col = t[k][()]
    return text(col) if col.dtype.kind not in "fiu" else [f"{v:g}" for v in col]


def setting_names(t, ks, rows):
    """Each row's setting of the grid axis whose changing keys are ks, named by key=value. A linked
    axis (several keys) names each setting by what it changes from the most common value of each
    key over the axis's settings (a configuration axis of one change each: "pairs=6"), so that its
    names stay short; a setting with every key at its most common value is "the common values"."""
    vals = {k: value_text(t, k) for k in ks}
    if len(ks) == 1:
        return [f"{ks[0].split('.')[-1]}={vals[ks[0]][i]}" for i in range(rows)]
    settings = list(dict.fromkeys(tuple(vals[k][i] for k in ks) for i in range(rows)))
    common = {k: Counter(s[j] for s in settings).most_common(1)[0][0] for j, k in enumerate(ks)}
    names = []
    for i in range(rows):
        diff = [f"{k.split('.')[-1]}={vals[k][i]}" for k in ks if vals[k][i] != common[k]]
        names.append(", ".join(diff) if diff else "the common values")
    return names


def panels(t, keys, varying, quantity, ylabel, title, path, meta, logy=False, extra=None):
    """One panel per grid axis, x = keys[a]; varying[a]: the keys of axis a that change over the
    table (a linked axis sets several: its points and groups are named by all of them)."""
    n = len(keys)
    status = text(t["status"][()])
    y = t[quantity][()]
    names = [setting_names(t, ks, len(status)) for ks in varying]
    # per panel a: the rows grouped by the settings of the other axes (one line each)
    all_groups = []
    for a in range(n):
        groups = {}
        for i in range(len(status)):
            groups.setdefault(tuple(names[b][i] for b in range(n) if b != a), []).append(i)
        all_groups.append(groups)
    # a panel with more than 4 groups has its legend beside it: room for it
    wide = sum(len(g) > 4 for g in all_groups)
    fig, axs = plt.subplots(1, n, figsize=(5.2 * n + 3.2 * wide, 4.2), squeeze=False)
    for a, (ax, key) in enumerate(zip(axs[0], keys)):
        if len(varying[a]) > 1:  # a linked axis: one category per setting, named by all its keys
            cats = list(dict.fromkeys(names[a]))
            x, labels = np.array([float(cats.index(v)) for v in names[a]]), cats
        else:
            x, labels = axis_values(t[key][()])
        groups = all_groups[a]
        def order(item):  # numerically where the values are numbers
            return tuple((0, float(v.split("=")[-1]), "") if re.fullmatch(r"[-+0-9.eE]+", v.split("=")[-1]) else (1, 0.0, v)
                         for v in item[0])
        reduced_orders, any_smallest = set(), False
        for g, idx in sorted(groups.items(), key=order):
            idx = sorted(idx, key=lambda i: x[i])
            lab = "; ".join(v for v in g if v) or None
            line, = ax.plot(x[idx], y[idx], "-", lw=1, label=lab)
            for i in idx:
                if status[i] in ("ok", "no_guarantee", "amplifies") and np.isfinite(y[i]):
                    ax.plot(x[i], y[i], "o", color=line.get_color(), mfc=line.get_color() if status[i] == "ok" else "none")
            if quantity == "gamma" and "reduced_orders" in t and "reduced_gamma" in t:
                o, sm = reduced_series(ax, t, x, idx, line.get_color(), lab, labelled=len(groups) <= 4)
                reduced_orders.update(o)
                any_smallest = any_smallest or sm
            if extra is not None:
                ye = t[extra][()]
                if np.isfinite(ye[idx]).any():
                    ax.plot(x[idx], ye[idx], "s--", color=line.get_color(), mfc="none", lw=1)
        if quantity == "gamma":
            ax.axhline(1.0, color="k", lw=0.8, ls=":")
        if logy:
            ax.set_yscale("log")
            # label the 2x and 5x ticks too where the axis spans less than about two decades
            ax.yaxis.set_minor_formatter(LogFormatterSciNotation(labelOnlyBase=False, minor_thresholds=(2, 0.5)))
        if labels is not None:
            ax.set_xticks(np.arange(len(labels)))
            ax.set_xticklabels(labels, rotation=0 if len(varying[a]) > 1 and len(labels) <= 3 else 30, ha="center" if len(varying[a]) > 1 and len(labels) <= 3 else "right", fontsize=7)
        ax.set_xlabel(textwrap.fill("each setting by what it changes: " + ", ".join(k.split(".")[-1] for k in varying[a]), 60)
                      if len(varying[a]) > 1 else key)
        ax.set_ylabel(ylabel)
        ax.grid(True, which="both", alpha=0.3)
        if len(groups) > 4:  # one generic entry per reduced-controller marker, in grey
            for k, o in enumerate(sorted(reduced_orders, reverse=True)):
                ax.plot([], [], REDUCED_MARKERS[k % len(REDUCED_MARKERS)] + "--", color="0.4", mfc="none", lw=0.8, label=f"{o} states")
            if any_smallest:
                ax.plot([], [], "*", color="0.4", ms=9, label="smallest order with gamma < 1")
        handles = ax.get_legend_handles_labels()[0]
        if len(groups) > 4:  # many groups: beside the panel, so that no data is covered
            ax.legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        elif len(groups) > 1 or handles:
            ax.legend(fontsize=7)
    bad = [f"{n} {s}" for n, s in zip(text(t["name"][()]), status) if s in ("failed", "pending")]
    wrap = int(70 * n)  # characters that fit the figure's width at this font size
    fig.suptitle(textwrap.fill(title, wrap) + (f"\nnot shown: {', '.join(bad)}" if bad else ""), fontsize=9)
    save(fig, path, meta)


def cascade_figure(t, path, meta):
    """study.cascade: the total reduction at cascade.x_end against the blocks' spacing, one colour per
    number of blocks (one block: a horizontal line); linear at 0.22 and worst over the growth band,
    the linear prediction at the inlet modes' omega (the check's) and the nonlinear measurement there."""
    nb = t["cascade_blocks"][()]
    ok = np.isfinite(nb)
    if not ok.any():
        return
    sp = t["cascade_spacing"][()] / np.pi
    fig, ax = plt.subplots(figsize=(9.6, 4.8))
    omega = t["check_forcing_omega"][()]
    w = omega[np.isfinite(omega)]
    wtxt = f"{w[0]:.4f}" if w.size else "the inlet modes' omega"
    series = (("cascade_reduction_022", "-", "o", "linear, omega = 0.22"),
              ("cascade_reduction_worst", ":", "v", "linear, worst over the growth band"),
              ("reduction_predicted_forced", "-.", "none", f"linear at omega = {wtxt}"),
              ("reduction_nonlinear_forced", "none", "s", f"nonlinear at omega = {wtxt}"))
    xs = sp[ok & np.isfinite(sp)]
    span = (xs.min() - 5, xs.max() + 5) if xs.size else (0, 1)
    for c, n in enumerate(sorted(set(int(v) for v in nb[ok]))):
        idx = [i for i in np.argsort(sp) if nb[i] == n]
        color = f"C{c}"
        for col, ls, mk, lab in series:
            y = t[col][()][idx]
            if not np.isfinite(y).any():
                continue
            label = f"{n} block{'s' if n > 1 else ''}: {lab}"
            if n == 1:  # no spacing: a level across the plot
                ax.hlines(y[0], *span, colors=color, linestyles=ls if ls != "none" else "--", lw=1, label=label)
            else:
                ax.plot(sp[idx], y, ls=ls, marker=mk, color=color, mfc="none" if mk == "s" else color, lw=1, label=label)
    ax.set_yscale("log")
    ax.set_xlabel(r"spacing of the blocks / $\pi$")
    ax.set_ylabel("reduction |Z_uncontrolled| / |Z_controlled|")
    xe = t["cascade_x_end"][()]
    xe = xe[np.isfinite(xe)]
    ax.set_title("Cascaded blocks: total reduction at x_end"
                 + (f" = {xe[0] / np.pi:.4g} pi past block 1's pair 1" if xe.size else ""), fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    save(fig, path, meta)


def main(path, out):
    f = h5py.File(path, "r")
    t = f["table"]
    # one key per grid axis (a linked axis sets several keys: take its first numeric one that
    # changes over the table, else the first that changes, else its first)
    keys, varying = [], []
    for ax in json.loads(t.attrs["axes"]):
        changes = [k for k in ax if len(set(value_text(t, k))) > 1]
        numeric = [k for k in changes if axis_values(t[k][()])[1] is None]
        keys.append(numeric[0] if numeric else (changes or ax)[0])
        varying.append(changes or [keys[-1]])
    rev = f.attrs.get("git_revision", b"?")
    rev = rev.decode() if isinstance(rev, bytes) else rev
    ver = f.attrs.get("hinflow_version", b"?")
    ver = ver.decode() if isinstance(ver, bytes) else ver
    cfg = f.attrs.get("configuration", b"")
    cfg = cfg.decode() if isinstance(cfg, bytes) else cfg
    check_order = 0
    m = re.search(r"^\s*controller_order\s*=\s*(\d+)", cfg, re.M)  # [study.check] of the resolved configuration
    if m:
        check_order = int(m.group(1))
    meta = {"Software": f"hinflow {ver} (git {rev})", "Description": cfg, "Source": os.path.abspath(path)}
    panels(t, keys, varying, "gamma", r"$\gamma$ (verified)",
           f"Design study: gamma against the parameters (circles: full order, filled: ok, open: no guarantee or "
           f"amplifying downstream; "
           f"triangles and stars: reduced controllers; hinflow git {rev})",
           os.path.join(out, "study_gamma.png"), meta)
    panels(t, keys, varying, "reduction_022", "reduction factor",
           "Downstream shear reduction: linear analysis of the full-order design at omega = 0.22 (circles; open: no "
           "guarantee or amplifying downstream), nonlinear check (squares, dashed"
           + (f", the {check_order}-state controller)" if check_order else ")"),
           os.path.join(out, "study_reduction.png"), meta, logy=True, extra="reduction_nonlinear")
    if "far_reduction_band_min" in t and np.isfinite(t["far_reduction_band_min"][()]).any():
        panels(t, keys, varying, "far_reduction_band_min", "reduction factor",
               "Over the growth band, at the most downstream probe of the design's analysis (linear, full order): "
               "the worst reduction in the band (circles; open: no guarantee or amplifying downstream) and the band-integrated one, a flat-spectrum input "
               f"(squares, dashed); hinflow git {rev}",
               os.path.join(out, "study_band.png"), meta, logy=True, extra="far_reduction_band_rms")
    if "cascade_blocks" in t:
        cascade_figure(t, os.path.join(out, "study_cascade.png"), meta)


if __name__ == "__main__":
    main(*sys.argv[1:3])
