#!/usr/bin/env bash
# End-to-end tests of `hinflow simulate`:
#   1. the short example runs and writes simulation.h5, fields.h5/.xmf, checkpoint.h5, summary.json
#      with provenance;
#   2. checkpoint/restart: 0..T/2 then --restart to T equals a straight 0..T run BIT-FOR-BIT
#      (time series, wall profiles, final checkpoint state);
#   3. bad input: an unknown key and a bad value exit with status 2 and name the key;
#   4. divergence at a real threshold: the proportional law (33) as printed (its sign, net mass
#      flux, sharp window, here x in [28.3, 40.8]) has a physical instability above k* (between
#      0.001 and 0.0025 on this grid; ~0.0012 on the paper's 8 pi window, the same in the DNS on
#      three grids and in the linear channel model: bench/bench_proportional, README). k = 0.005 > k*
#      diverges (measured t = 43.2): exit 4, time and place reported, last checkpoint kept; k = 0.001 < k*
#      runs to the end (t = 200).
# $1 = hinflow executable, $2 = source directory.
set -euo pipefail
HF="$1"; SRC="$2"
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
export HINFLOW_QUIET=1 OMP_NUM_THREADS=${OMP_NUM_THREADS:-2}
CFG="$SRC/examples/cfd_short.toml"
SMALL=(--set cfd.grid.nx=120 --set cfd.grid.ny=25 --set cfd.output.wall_times=[10.0,20.0] --set cfd.output.field_times=[20.0])

# 1 + 2: straight run to t = 20, and 0..10 + restart 10..20
"$HF" simulate "$CFG" --out "$T/full" "${SMALL[@]}" --set cfd.t_end=20.0
for f in simulation.h5 fields.h5 fields.xmf checkpoint.h5 summary.json; do
  test -s "$T/full/$f" || { echo "missing $f"; exit 1; }
done
"$HF" simulate "$CFG" --out "$T/half" "${SMALL[@]}" --set cfd.t_end=10.0
"$HF" simulate "$CFG" --out "$T/rest" "${SMALL[@]}" --set cfd.t_end=20.0 --restart "$T/half/checkpoint.h5"
/usr/bin/python3 - "$T" <<'PY'
import sys, h5py, numpy as np
T = sys.argv[1]
a, b = h5py.File(T + "/full/simulation.h5", "r"), h5py.File(T + "/rest/simulation.h5", "r")
for k in ["series/t", "series/sensor_shear", "wall/t", "wall/shear", "wall/v"]:
    x, y = a[k][()], b[k][()]
    assert x.shape == y.shape, (k, x.shape, y.shape)
    assert np.array_equal(x, y), (k, np.abs(x - y).max())
for k in ["configuration", "git_revision", "hinflow_version"]:
    assert k in a.attrs, k
ca, cb = h5py.File(T + "/full/checkpoint.h5", "r"), h5py.File(T + "/rest/checkpoint.h5", "r")
for k in ["psih", "zetah_prev", "nh_prev", "g"]:
    assert np.array_equal(ca[k][()], cb[k][()]), k
print("restart bit-identical:", a["series/t"].shape[0], "samples")
PY

# 3: bad input
set +e
"$HF" simulate "$CFG" --out "$T/bad" --set cfd.grid.nxx=10 2> "$T/err1"; rc1=$?
"$HF" simulate "$CFG" --out "$T/bad" --set cfd.dt=-1 2> "$T/err2"; rc2=$?
set -e
[ "$rc1" = 2 ] && grep -q "nxx" "$T/err1" || { echo "unknown key: rc=$rc1"; cat "$T/err1"; exit 1; }
[ "$rc2" = 2 ] && grep -q "cfd.dt" "$T/err2" || { echo "bad value: rc=$rc2"; cat "$T/err2"; exit 1; }

# 4: divergence above the threshold of the printed law, none below it
PROP=(--set cfd.t_end=200.0 --set 'cfd.control.type="proportional"' --set cfd.control.x_start=28.3
      --set cfd.control.x_end=40.8 --set cfd.control.taper=0.0 --set cfd.control.zero_mass_flux=false
      --set cfd.output.checkpoint_every=2.0)
set +e
"$HF" simulate "$CFG" --out "$T/div" "${SMALL[@]}" "${PROP[@]}" --set cfd.control.k=0.005 2> "$T/err3"; rc3=$?
"$HF" simulate "$CFG" --out "$T/stab" "${SMALL[@]}" "${PROP[@]}" --set cfd.control.k=0.001 2> "$T/err4"; rc4=$?
set -e
[ "$rc4" = 0 ] || { echo "k = 0.001 (below the threshold) should run to the end: rc=$rc4"; cat "$T/err4"; exit 1; }
[ "$rc3" = 4 ] || { echo "k = 0.005 (above the threshold): rc=$rc3, expected 4"; cat "$T/err3"; exit 1; }
grep -q "diverged at t = " "$T/err3" || { cat "$T/err3"; exit 1; }
test -s "$T/div/checkpoint.h5" || { echo "no checkpoint kept"; exit 1; }
/usr/bin/python3 - "$T" <<'PY'
import sys, json
T = sys.argv[1]
d, s = json.load(open(T + "/div/summary.json")), json.load(open(T + "/stab/summary.json"))
assert d["status"] == "diverged" and 20 < d["t_fail"] < 200, (d["status"], d.get("t_fail"))
assert s["status"] == "ok" and abs(s["t_reached"] - 200) < 1e-6, (s["status"], s["t_reached"])
print("k = 0.005 diverged at t = %.1f (x = %.1f); k = 0.001 ran to t = %.0f" % (d["t_fail"], d["x_fail"], s["t_reached"]))
PY
cat "$T/err3"
echo "test_simulate: all passed"
