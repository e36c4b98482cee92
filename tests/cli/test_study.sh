#!/usr/bin/env bash
# `hinflow study` end to end on examples/study_quick.toml (2 x 2 points at a reduced resolution,
# nonlinear check on): bad input (one message naming the culprit, exit 2, no work), 1 rank
# against 2 MPI ranks (tables equal), each row against the point's own design.json and the two
# nonlinear runs' summary.json, the CSV against the HDF5 table, restart (finished points
# skipped, the same table), SIGKILL (no half-written visible output, the rerun continues),
# SIGTERM / SIGINT (exit 143 / 130, table written), failing points (recorded, the others kept).
# $1 = hinflow executable, $2 = source directory.
#
# Why the 1- and 2-rank tables are compared exactly (==, NaN = NaN): each point is computed from
# its configuration and its warm-start source only, and both are independent of the dealing
# (whole warm-start chains go to one rank); the parallel loops inside a point (frequencies in
# freqresp, Fourier modes in cfd) have no cross-thread reductions and the study runs BLAS on one
# thread (OpenBLAS's result depends on its thread count: 1e-14 relative in the sensor rms of an
# uncontrolled nonlinear run at Re 8000, 1 against 2 BLAS threads), so the thread count per rank
# (2 with one rank, 1 with two) does not change a bit. Only the columns that say where and how
# long a point ran (design_seconds, check_seconds, seconds, rank) may differ. No wall-clock time
# is asserted.
set -euo pipefail
HF="$1"; SRC="$2"
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
export HINFLOW_QUIET=1
EX="$SRC/examples/study_quick.toml"
. "$SRC/tests/cli/common.sh"
require_mpirun
PY=/usr/bin/python3
fail() { echo "test_study: $*"; exit 1; }
expect_error() { expect_one_line_error "$@"; }

# ---- bad input: one clear message each, nonzero exit, nothing written --------------------------
expect_error "unknown key 'study.chek' (did you mean 'study.check'?)" "$HF" study "$EX" --out "$T/bad" --set study.chek=1
printf '[study]\n[study.grid]\n"channel.re" = [1e4]\n[design]\npairz = 3\n' > "$T/unknown_base.toml"
expect_error "unknown key 'design.pairz' (did you mean 'design.pairs'?)" "$HF" study "$T/unknown_base.toml" --out "$T/bad"
printf '[study]\n[study.grid]\n"design.pairz" = [3, 4]\n' > "$T/grid_key.toml"
expect_error "study.grid: 'design.pairz' is not a configuration key of this study (did you mean 'design.pairs'?)" \
  "$HF" study "$T/grid_key.toml" --out "$T/bad"
# [study] through the configuration schema: the shared "did you mean", a wrong type naming file and key
expect_error "$EX: unknown key 'study.chain_lenght' (did you mean 'study.chain_length'?)" \
  "$HF" study "$EX" --out "$T/bad" --set study.chain_lenght=2
printf '[study]\nwarm_start = 3\n[study.grid]\n"channel.re" = [1e4]\n' > "$T/wrong_type.toml"
expect_error "$T/wrong_type.toml: study.warm_start: expected a boolean (true/false), got an integer" \
  "$HF" study "$T/wrong_type.toml" --out "$T/bad"
printf '[study]\n[study.grid]\n"channel.re" = []\n' > "$T/empty_list.toml"
expect_error "study.grid.channel.re: empty list of values" "$HF" study "$T/empty_list.toml" --out "$T/bad"
printf '[study]\nwarm_start = true\n' > "$T/empty_grid.toml"
expect_error "the grid is empty" "$HF" study "$T/empty_grid.toml" --out "$T/bad"
[ ! -e "$T/bad" ] || fail "bad input created the output folder"
: > "$T/afile"
expect_error "the output folder '$T/afile/sub' cannot be written" "$HF" study "$EX" --out "$T/afile/sub"
# the same under mpirun: every rank stops, one message (rank 0), exit 2, no hang
set +e; "${MPIRUN[@]}" "$HF" study "$T/grid_key.toml" --out "$T/bad" > "$T/out" 2> "$T/err"; rc=$?; set -e
[ "$rc" != 0 ] || fail "mpirun with bad input exited 0"
[ "$(grep -c "is not a configuration key" "$T/err")" = 1 ] || fail "mpirun: expected one message: $(cat "$T/err")"

# ---- 1 rank, then 2 ranks ------------------------------------------------------------------------
"$HF" study "$EX" --out "$T/one" --json > "$T/one.json"
"${MPIRUN[@]}" "$HF" study "$EX" --out "$T/two" --json --no-figures > "$T/two.json"

$PY - "$T" "$SRC" <<'PY'
import csv, json, math, sys, tomllib
import h5py, numpy as np
T, SRC = sys.argv[1], sys.argv[2]
RUN_DEPENDENT = {"design_seconds", "check_seconds", "seconds", "rank"}

def table(d):
    t = h5py.File(f"{d}/study.h5", "r")["table"]
    cols = json.loads(t.attrs["columns"])
    return cols, {c: t[c][()] for c in cols}

def text(a):
    return [v.decode() if isinstance(v, bytes) else v for v in a]

c1, one = table(f"{T}/one")
c2, two = table(f"{T}/two")
assert c1 == c2, (c1, c2)
for c in c1:
    if c in RUN_DEPENDENT:
        continue
    a, b = one[c], two[c]
    if a.dtype.kind == "f":
        assert np.array_equal(a, b, equal_nan=True), (c, a, b)
    else:
        assert text(a) == text(b), (c, a, b)
assert sorted(set(two["rank"].astype(int))) == [0, 1], two["rank"]  # both ranks worked
s1, s2 = json.load(open(f"{T}/one.json")), json.load(open(f"{T}/two.json"))
assert s1["ranks"] == 1 and s2["ranks"] == 2 and s1["points"] == 4 and s1["computed"] == 4 and s2["computed"] == 4
status = text(one["status"])
assert "failed" not in status and "pending" not in status, status
# warm starts along the last axis (pairs), from the chain's previous point; never across chains
assert list(one["warm_started"]) == [0, 1, 0, 1], one["warm_started"]
assert text(one["warm_start_from"]) == ["", "p000", "", "p002"], text(one["warm_start_from"])

# each row against the point's own files (written by the design and the nonlinear solver)
names = text(one["name"])
for i, name in enumerate(names):
    d = json.load(open(f"{T}/one/points/{name}/design.json"))
    assert one["gamma"][i] == d["synthesis"]["gamma"], (name, one["gamma"][i], d["synthesis"]["gamma"])
    assert one["reduction_022"][i] == d["closed_loop_analysis"]["reduction_factor_at_0.22"]
    assert one["controller_order"][i] == d["synthesis"]["controller_order"]
    assert one["plant_order"][i] == d["plant"]["order"]
    assert (status[i] == "ok") == (d["synthesis"]["gamma"] < 1 and d["synthesis"]["closed_loop_stable"])
    cfg = tomllib.loads(d["configuration"])  # the point's configuration holds its grid values
    assert cfg["channel"]["re"] == one["channel.re"][i] and cfg["design"]["pairs"] == one["design.pairs"][i]
    p = json.load(open(f"{T}/one/points/{name}/point.json"))
    u = json.load(open(f"{T}/one/uncontrolled/{p['check']['uncontrolled']}/summary.json"))
    c = json.load(open(f"{T}/one/points/{name}/check/summary.json"))
    k = int(np.argmax(u["sensor_x"]))
    assert u["sensor_x"][k] == one["check_sensor_x"][i] == max(c["sensor_x"])
    want = u["sensor_rms_last_quarter"][k] / c["sensor_rms_last_quarter"][k]
    assert one["reduction_nonlinear"][i] == want, (name, one["reduction_nonlinear"][i], want)
    assert want > 2, (name, "the controller should reduce the downstream shear in the nonlinear loop", want)
# one uncontrolled run per Reynolds number, shared by both pair counts
assert len(set(json.load(open(f"{T}/one/points/{n}/point.json"))["check"]["uncontrolled"] for n in names)) == 2

# the CSV holds the same table
rows = list(csv.reader(l for l in open(f"{T}/one/study.csv") if not l.startswith("#")))
assert rows[0] == c1 and len(rows) == 5
for j, c in enumerate(c1):
    for i in range(4):
        v = rows[i + 1][j]
        if one[c].dtype.kind == "f":
            assert (math.isnan(one[c][i]) and v == "") or float(v) == one[c][i], (c, i, v, one[c][i])
        else:
            assert v == text(one[c])[i], (c, i, v)
head = "".join(l for l in open(f"{T}/one/study.csv") if l.startswith("#"))
rev = h5py.File(f"{T}/one/study.h5", "r").attrs["git_revision"]
rev = rev.decode() if isinstance(rev, bytes) else rev
assert f"# git_revision: {rev}" in head and "#   [study.grid]" in head
# figures from the table, with provenance in the PNG metadata
for f in ("study_gamma.png", "study_reduction.png", "study_band.png"):
    raw = open(f"{T}/one/{f}", "rb").read()
    assert raw[:8] == b"\x89PNG\r\n\x1a\n" and rev.encode() in raw, f
print("test_study: 1 rank == 2 ranks; rows == design.json and the nonlinear runs; csv == h5")
PY

# ---- restart: everything finished is skipped, the same table (every column) -----------------------
"$HF" study "$EX" --out "$T/one" --json --no-figures > "$T/again.json"
$PY - "$T" <<'PY'
import json, sys
import h5py, numpy as np
T = sys.argv[1]
s = json.load(open(f"{T}/again.json"))
assert s["computed"] == 0 and s["skipped"] == 4, s
a = json.load(open(f"{T}/one.json"))["rows"]
assert s["rows"] == a, "a rerun must rebuild the same table from the stored points"
PY

# ---- SIGKILL, then SIGTERM, then SIGINT, then to the end: the same table as the 1-rank run --------
wait_for() {  # wait_for FILE PID: until FILE exists (or the process ended)
  for _ in $(seq 1 3000); do
    [ -e "$1" ] && return 0
    kill -0 "$2" 2> /dev/null || return 0
    sleep 0.2
  done
  fail "timeout waiting for $1"
}
K="$T/k"
"$HF" study "$EX" --out "$K" --no-figures & pid=$!
wait_for "$K/study.h5" $pid  # the table is first written after the first point
kill -KILL $pid; wait $pid 2> /dev/null || true
$PY - "$K" <<'PY'
import json, os, sys
import h5py
K = sys.argv[1]
seen = 0
for root, dirs, files in os.walk(K):
    dirs[:] = [d for d in dirs if not d.startswith(".")]  # hidden: temporaries of the killed run
    for f in files:
        if f.startswith("."):
            continue
        p = os.path.join(root, f)
        if f.endswith(".json"):
            json.load(open(p))
        elif f.endswith(".h5"):
            h5py.File(p, "r").close()
        seen += 1
t = h5py.File(f"{K}/study.h5", "r")["table"]  # the table written after the first point
st = [s.decode() if isinstance(s, bytes) else s for s in t["status"][()]]
assert st[0] != "pending" and "pending" in st, st
print(f"test_study: after SIGKILL {seen} visible files, all complete; table: {st}")
PY
"$HF" study "$EX" --out "$K" --no-figures & pid=$!
wait_for "$K/points/p001/point.json" $pid
kill -TERM $pid
set +e; wait $pid; rc=$?; set -e
[ "$rc" = 143 ] || fail "SIGTERM: exit $rc, expected 143"
$PY - "$K" <<'PY'
import sys, h5py
t = h5py.File(f"{sys.argv[1]}/study.h5", "r")["table"]
st = [s.decode() if isinstance(s, bytes) else s for s in t["status"][()]]
assert st[0] != "pending" and st[1] != "pending", st
PY
"$HF" study "$EX" --out "$K" --no-figures & pid=$!
sleep 1
kill -INT $pid
set +e; wait $pid; rc=$?; set -e
[ "$rc" = 130 ] || fail "SIGINT: exit $rc, expected 130"
"$HF" study "$EX" --out "$K" --no-figures --json > "$T/k.json"
$PY - "$T" <<'PY'
import json, os, sys
T = sys.argv[1]
RUN_DEPENDENT = {"design_seconds", "check_seconds", "seconds", "rank"}
k = json.load(open(f"{T}/k.json"))
assert k["counts"]["pending"] == 0 and k["skipped"] >= 2, k["counts"]
ref = json.load(open(f"{T}/one.json"))["rows"]
for a, b in zip(k["rows"], ref):
    for c in a:
        if c not in RUN_DEPENDENT:
            assert a[c] == b[c], (a["name"], c, a[c], b[c])
left = [e for d in ("points", "uncontrolled") for e in os.listdir(f"{T}/k/{d}") if e.startswith(".")]
assert not left, left
print("test_study: kill / TERM / INT / rerun gives the 1-rank table; no temporaries left")
PY

# ---- failing points: an invalid configuration and a design that throws; the others kept --------
"$HF" study "$EX" --out "$T/f" --json --no-figures --set study.check.enabled=false \
  --set 'study.grid.channel.re=[10000.0, -1.0]' \
  --set 'study.grid.design.pairs=[4]' \
  --set 'study.grid.layout=[{"design.first_sensor" = "2.3pi"}, {"design.first_sensor" = "2.33pi"}]' > "$T/f.json"
$PY - "$T" <<'PY'
import json, math, sys
T = sys.argv[1]
s = json.load(open(f"{T}/f.json"))
r = {row["name"]: row for row in s["rows"]}
assert r["p000"]["status"] in ("ok", "no_guarantee") and math.isfinite(r["p000"]["gamma"]), r["p000"]
assert r["p001"]["status"] == "failed" and "not on the output grid" in r["p001"]["error"], r["p001"]
for n in ("p002", "p003"):
    assert r[n]["status"] == "failed" and "channel.re" in r[n]["error"], r[n]
    assert json.load(open(f"{T}/f/points/{n}/point.json"))["error"] == r[n]["error"]
assert s["counts"]["failed"] == 3 and s["counts"]["pending"] == 0, s["counts"]
assert all(row["check_status"] == "off" for row in s["rows"]), "--set study.check.enabled=false takes effect"
print("test_study: failing points recorded:", r["p001"]["error"], "|", r["p002"]["error"])
PY
echo "test_study: all passed"
