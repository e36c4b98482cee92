#!/usr/bin/env bash
# CLI test of `hinflow design` on the paper configuration:
#   - the exported plant.mat and controller.mat, loaded in a second tool (Octave with the control
#     package), closed with lft(P, K, ncon, nmeas) and normed there, give design.json's gamma to 1e-6,
#     and so does the 32-state reduced controller (controller_32.mat) its gamma_32;
#   - the units of the exports, numerically: the plant's u -> y2 block (plant.mat,
#     measurements in physical du/dy, pump inputs u) evaluated at omega = 0.1 ... 0.35 equals the
#     `hinflow freqresp` responses G_uz(j omega, x_i - x0_j) (pump included) at the sensor-pair offsets
#     of eq. (21), to the row fits' accuracy (measured 0.5-0.7 % in the growth band); a unit error
#     (design units: 1/Re; the pump dropped: |100/(1 + j omega)|) or transposed blocks fail it by O(1);
#   - every .h5 model equals its .mat twin entry for entry (two readers: h5py, scipy.io);
#   - a design without the robust-stability guarantee exits 5 with one message that says why;
#   - a design that keeps the guarantee but amplifies the shear downstream of the last sensor fails with exit 5, naming
#     where and the cause (design.analysis.amplification = "warn" only warns: tests/cli/test_study.sh);
#   - bad input: one clear message naming the culprit, exit 2.
# $1 = path of the hinflow executable, $2 = source dir.
set -euo pipefail
HINFLOW="$1"
SRC="$2"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fast=(--set design.paper_weights_check=false --set 'design.reduction.orders=[32]' --set design.reduction.smallest_order=false)

"$HINFLOW" -q design "$SRC/examples/paper.toml" --out "$tmp/d" --no-figures "${fast[@]}" > "$tmp/out.txt" 2> "$tmp/err.txt"
grep -q "robust stability guaranteed" "$tmp/out.txt"
# the paper design reduces the shear downstream everywhere in the growth band: no warning
if grep -q "warning" "$tmp/err.txt"; then cat "$tmp/err.txt"; exit 1; fi
/usr/bin/python3 -c "import json; w = json.load(open('$tmp/d/design.json'))['warnings']; assert w == [], w"

# 6 pairs with 4 sensors: the guarantee holds but the last two pairs reach past the last sensor
# and the downstream shear is amplified (0.084x at last sensor + 10 pi, examples/study_configurations.toml):
# the design fails (design.analysis.amplification = "fail", the default) with exit 5 and one message
# naming where and the cause (after any warning), every output written, design.json saying so
rc=0
"$HINFLOW" -q design "$SRC/examples/paper.toml" --out "$tmp/d6" --no-figures "${fast[@]}" --set design.pairs=6 \
  > "$tmp/out6.txt" 2> "$tmp/err6.txt" || rc=$?
cat "$tmp/err6.txt"
[ "$rc" = 5 ] || { echo "6 pairs: exit $rc, expected 5"; exit 1; }
# the failure last, after the warning about the fed-back sensors (sensor 1 at 0.82 in the band)
tail -1 "$tmp/err6.txt" | grep -q "hinflow: design: the design fails downstream (design.analysis.amplification = \"fail\"): the controller amplifies the shear downstream of the last sensor"
grep -q "last sensor + 20 pi (x - x0 = 28.3 pi)" "$tmp/err6.txt"
grep -q "2 of the 6 pairs reach past the last sensor" "$tmp/err6.txt"
test -f "$tmp/d6/controller.mat" && test -f "$tmp/d6/closedloop.h5"
/usr/bin/python3 - "$tmp/d6/design.json" "$tmp/err6.txt" <<'PYEOF'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["robust_stability_guaranteed"] and not d["reduced_downstream"] and not d["succeeded"], d["status"]
assert d["warnings"] and d["warnings"][0] in d["status"], (d["warnings"], d["status"])
assert open(sys.argv[2]).read().count("hinflow: design: warning:") == len(d["warnings"]) - 1
# the far probes' worst reduction in the growth band, as the message says (below 1)
far = [p for p in d["closed_loop_analysis"]["probes"]["points"] if not p["fed_back"]]
assert all(p["reduction_min_in_growth_band"] < 1 for p in far), far
print("6 pairs: far probes' worst reduction in the band", [round(p["reduction_min_in_growth_band"], 4) for p in far])
PYEOF
# design.analysis.amplification = "warn": the same design succeeds (exit 0), the message a warning
"$HINFLOW" -q design "$SRC/examples/paper.toml" --out "$tmp/d6w" --no-figures "${fast[@]}" --set design.pairs=6 \
  --set 'design.analysis.amplification="warn"' > "$tmp/out6w.txt" 2> "$tmp/err6w.txt"
grep -q "robust stability guaranteed" "$tmp/out6w.txt"
[ "$(wc -l < "$tmp/err6w.txt")" = "$(grep -c "hinflow: design: warning: the controller amplifies" "$tmp/err6w.txt")" ]
head -1 "$tmp/err6w.txt" | grep -q "hinflow: design: warning: the controller amplifies the shear downstream of the last sensor"
/usr/bin/python3 -c "import json; d = json.load(open('$tmp/d6w/design.json')); assert d['succeeded'] and d['status'] == 'ok' and not d['reduced_downstream'], d['status']"
"$HINFLOW" -q freqresp "$SRC/examples/paper.toml" --omega 0.1,0.17,0.22,0.27,0.35 --out "$tmp/fr.h5" > /dev/null
/usr/bin/python3 - "$tmp/d" "$tmp/fr.h5" <<'PYEOF'
import sys, json, h5py, numpy as np, scipy.io as sio
d, fr = sys.argv[1], sys.argv[2]
p = sio.loadmat(d + "/plant.mat")
A, B, C, D = p["A"], p["B"], p["C"], p["D"]
nmeas, ncon = int(p["nmeas"][0, 0]), int(p["ncon"][0, 0])
k, m = nmeas - 1, ncon                     # y = [y1 (upstream); y2 (sensors 1..k)], u last
f = h5py.File(fr, "r")
om, x, G = f["omega"][()], f["x"][()], f["G_uz"][()]
cfg = json.load(open(d + "/design.json"))["configuration"]
assert "first_sensor = '2.3pi'" in cfg and "sensor_spacing = '2pi'" in cfg and "pair_spacing = '2pi'" in cfg, cfg
worst_band = worst_out = 0.0
for q, w in enumerate(om):
    P = C @ np.linalg.solve(1j * w * np.eye(A.shape[0]) - A, B) + D
    Pyu = P[-k:, -m:]
    Gd = np.empty((k, m), complex)
    for i in range(k):
        for j in range(m):
            xi = 2.3 * np.pi + 2 * np.pi * (i - j)   # sensor i from pair j, eq. (21)
            n = int(np.argmin(abs(x - xi)))
            assert abs(x[n] - xi) < 1e-9, (xi, x[n])
            Gd[i, j] = G[q, n]
    e = np.linalg.norm(Pyu - Gd) / np.linalg.norm(Gd)
    print(f"omega {w}: plant.mat u -> y2 against freqresp G_uz: rel. difference {e:.2e} (|G| up to {abs(Gd).max():.3g})")
    if 0.17 <= w <= 0.27:
        worst_band = max(worst_band, e)
    else:
        worst_out = max(worst_out, e)
assert worst_band < 0.03, worst_band   # measured 7.1e-3 (omega = 0.17)
assert worst_out < 0.1, worst_out      # measured 2.5e-2 (omega = 0.1)
for name in ("plant", "controller", "controller_32"):
    h, mt = h5py.File(f"{d}/{name}.h5", "r"), sio.loadmat(f"{d}/{name}.mat")
    for v in "ABCD":
        a, b = h[v][()], mt[v]
        assert a.shape == b.shape and np.array_equal(a, b), (name, v, a.shape, b.shape)
    for a in ("configuration", "hinflow_version", "git_revision"):
        assert a in h.attrs, a
print("plant, controller, controller_32: .h5 equal to .mat entry for entry")
PYEOF

# Octave: load, close the loop, H-infinity norm (SLICOT AB13DD inside octave-control's norm)
cat > "$tmp/check.m" <<EOF2
pkg load control
p = load('$tmp/d/plant.mat'); k = load('$tmp/d/controller.mat');
P = ss(p.A, p.B, p.C, p.D); K = ss(k.A, k.B, k.C, k.D);
CL = lft(P, K, p.ncon, p.nmeas);
assert(isstable(CL));
% tolerance 1e-10: at its default (1e-2) norm() may stop on a lower one of two near-equal peaks
% (0.4 % low on the 32-state controller of design.gamma_target = 0.6)
g = norm(CL, inf, 1e-10);
k32 = load('$tmp/d/controller_32.mat');
CL32 = lft(P, ss(k32.A, k32.B, k32.C, k32.D), p.ncon, p.nmeas);
assert(isstable(CL32));
printf('%.12g %.12g\n', g, norm(CL32, inf, 1e-10));
EOF2
og=$(octave --no-gui --quiet --eval "run('$tmp/check.m')" 2>/dev/null | tail -n 1)
/usr/bin/python3 - "$og" "$tmp/d/design.json" <<'PYEOF'
import json, sys
og, og32 = (float(v) for v in sys.argv[1].split())
d = json.load(open(sys.argv[2]))
g = d["synthesis"]["gamma"]
g32 = [r["gamma"] for r in d["reduction"] if r["order"] == 32 and r["method"] == "performance"][0]
print(f"Octave lft(plant, controller): {og:.10f}, design.json gamma {g:.10f}, rel. difference {abs(og/g-1):.2e}")
print(f"Octave lft(plant, controller_32): {og32:.10f}, design.json gamma_32 {g32:.10f}, rel. difference {abs(og32/g32-1):.2e}")
assert abs(og / g - 1) < 1e-6, (og, g)
assert abs(og32 / g32 - 1) < 1e-6, (og32, g32)
PYEOF

# no guarantee: a performance weighting far too large, given by hand -> exit 5, one message
set +e
"$HINFLOW" -q design "$SRC/examples/paper.toml" --out "$tmp/ng" --no-figures "${fast[@]}" --set design.rho=1.0 --set design.weights.control_penalty=1e-4 \
  --set 'design.reduction.orders=[]' > "$tmp/ng.txt" 2> "$tmp/ng.err"
rc=$?
set -e
[ $rc -eq 5 ] || { echo "expected exit 5 without a guarantee, got $rc"; cat "$tmp/ng.err"; exit 1; }
grep -q "no robust-stability guarantee" "$tmp/ng.err" && grep -q "design.rho" "$tmp/ng.err" || { cat "$tmp/ng.err"; exit 1; }
[ "$(wc -l < "$tmp/ng.err")" -eq 1 ] || { echo "expected one line:"; cat "$tmp/ng.err"; exit 1; }
/usr/bin/python3 -c "import json; d=json.load(open('$tmp/ng/design.json')); assert d['robust_stability_guaranteed'] is False"

# faults: SIGTERM stops the design at its next safe point with exit 143 and one message; SIGINT
# with 130; neither leaves a visible file behind (outputs are written complete, under hidden
# temporary names renamed into place, only at the end); the first run above wrote everything.
for sig in TERM INT; do
  "$HINFLOW" -q design "$SRC/examples/paper.toml" --out "$tmp/sig$sig" --no-figures "${fast[@]}" > /dev/null 2> "$tmp/sig.err" &
  pid=$!
  sleep 4
  kill -$sig $pid
  set +e; wait $pid; rc=$?; set -e
  want=$([ $sig = TERM ] && echo 143 || echo 130)
  [ $rc -eq $want ] || { echo "SIG$sig: expected exit $want, got $rc"; cat "$tmp/sig.err"; exit 1; }
  grep -q "stopped" "$tmp/sig.err" || { echo "SIG$sig: no stop message"; cat "$tmp/sig.err"; exit 1; }
  left=$(find "$tmp/sig$sig" -type f ! -name '.*' 2>/dev/null | wc -l)
  [ "$left" -eq 0 ] || { echo "SIG$sig: $left visible files left"; ls -la "$tmp/sig$sig"; exit 1; }
done

expect_error() {  # expect_error "<message part>" args...
  local want="$1"; shift
  set +e
  "$HINFLOW" -q design "$@" --out "$tmp/bad" > "$tmp/o.txt" 2> "$tmp/e.txt"
  local rc=$?
  set -e
  [ $rc -eq 2 ] || { echo "expected exit 2, got $rc for: $*"; cat "$tmp/e.txt"; exit 1; }
  grep -q -- "$want" "$tmp/e.txt" || { echo "expected '$want' in:"; cat "$tmp/e.txt"; exit 1; }
  [ "$(wc -l < "$tmp/e.txt")" -eq 1 ] || { echo "expected one line:"; cat "$tmp/e.txt"; exit 1; }
}
expect_error "design.weights.control_penalty" --set design.pairs=3 --set 'design.weights.control_penalty=[1e-4, 1e-4]'
expect_error "design.row_orders" --set design.sensors=3 --set 'design.row_orders=[8, 10]'
expect_error "design.gamma_target" --set design.gamma_target=1.5
expect_error "design.analysis.amplification" --set 'design.analysis.amplification="ignore"'
expect_error "design.weigths" --set design.weigths.q2=1.0
expect_error "no_such.toml" "$tmp/no_such.toml"
echo "ok"
