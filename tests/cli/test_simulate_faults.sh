#!/usr/bin/env bash
# Faults of `hinflow simulate`, with real signals:
#   1. SIGTERM and SIGINT during a run: the run stops between two time steps, writes its checkpoint
#      and every output so far (summary.json status "interrupted"), exits 143 / 130 with a message
#      naming the checkpoint; --restart from that checkpoint to the end equals a straight run
#      BIT-FOR-BIT (time series, wall profiles, field snapshot, final solver state);
#   2. SIGKILL during a run: every visible file in the output folder is complete (HDF5 files open,
#      summary.json, if any, parses; the writers use hidden temporaries renamed when complete), and
#      --restart from the last checkpoint, in the same folder, again equals the straight run
#      bit-for-bit; hidden temporaries of a killed run are removed when the folder is used again;
#   3. an output folder that cannot be created or written is reported with one message naming it
#      and exit status 2, before the solver is set up (nothing else is written).
# $1 = hinflow executable, $2 = source directory.
set -euo pipefail
HF="$1"; SRC="$2"
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
export HINFLOW_QUIET=1 OMP_NUM_THREADS=1
CFG="$SRC/examples/cfd_short.toml"
# 80 000 steps on a tiny grid (~8 s), a checkpoint every 400 steps, a field snapshot at t = 30 (before the
# signals arrive: the restarted run gets it from the checkpoint)
RUN=(--set cfd.grid.nx=96 --set cfd.grid.ny=21 --set cfd.t_end=4000.0 --set cfd.output.checkpoint_every=20.0
     --set cfd.output.wall_times=[30.0,4000.0] --set cfd.output.field_times=[30.0] --set cfd.inflow.os_n=60
     --set cfd.threads=1)

"$HF" simulate "$CFG" --out "$T/straight" "${RUN[@]}" > /dev/null

compare() {  # compare() DIR: DIR equals the straight run bit-for-bit
  /usr/bin/python3 - "$T/straight" "$1" <<'PY'
import sys, h5py, numpy as np
a, b = sys.argv[1], sys.argv[2]
for f, keys in [("simulation.h5", ["series/t", "series/sensor_shear", "series/max_abs_wall_shear", "wall/t", "wall/shear", "wall/v"]),
                ("checkpoint.h5", ["psih", "zetah_prev", "nh_prev", "g", "t"]),
                ("fields.h5", ["snap0000/psi_pert", "snap0000/u_pert", "snap0000/v"])]:
    x, y = h5py.File(a + "/" + f, "r"), h5py.File(b + "/" + f, "r")
    for k in keys:
        u, v = x[k][()], y[k][()]
        assert u.shape == v.shape, (f, k, u.shape, v.shape)
        assert np.array_equal(u, v), (f, k, np.abs(u - v).max())
print("bit-identical to the straight run:", b)
PY
}

source "$(dirname "$0")/common.sh"  # wait_for_checkpoint

# 1. SIGTERM and SIGINT
for sig in TERM INT; do
  want=$([ $sig = TERM ] && echo 143 || echo 130)
  d="$T/sig$sig"
  "$HF" simulate "$CFG" --out "$d" "${RUN[@]}" > /dev/null 2> "$d.err" &
  pid=$!
  wait_for_checkpoint "$d" $pid
  sleep 0.3
  kill -s $sig $pid
  set +e; wait $pid; rc=$?; set -e
  [ "$rc" = "$want" ] || { echo "SIG$sig: exit status $rc, expected $want"; cat "$d.err"; exit 1; }
  grep -q "interrupted by signal" "$d.err" && grep -q "checkpoint.h5" "$d.err" || { cat "$d.err"; exit 1; }
  /usr/bin/python3 - "$d" <<'PY'
import sys, json, h5py
d = sys.argv[1]
j = json.load(open(d + "/summary.json"))
assert j["status"] == "interrupted", j["status"]
assert 30 < j["t_reached"] < 4000, j["t_reached"]
s = h5py.File(d + "/simulation.h5", "r")
st = s.attrs["status"]
assert (st.decode() if isinstance(st, bytes) else st) == "interrupted", st
assert abs(s["series/t"][-1] - j["t_reached"]) <= 0.05 * 10, (s["series/t"][-1], j["t_reached"])
c = h5py.File(d + "/checkpoint.h5", "r")
assert abs(c["t"][()] - j["t_reached"]) < 1e-9, (c["t"][()], j["t_reached"])
print("stopped cleanly at t =", j["t_reached"])
PY
  "$HF" simulate "$CFG" --out "$T/rest$sig" "${RUN[@]}" --restart "$d/checkpoint.h5" > /dev/null
  compare "$T/rest$sig"
done

# 2. SIGKILL, then --restart in the same folder
d="$T/killed"
"$HF" simulate "$CFG" --out "$d" "${RUN[@]}" > /dev/null 2>&1 &
pid=$!
wait_for_checkpoint "$d" $pid
sleep 0.4
kill -s KILL $pid
set +e; wait $pid; rc=$?; set -e
[ "$rc" = 137 ] || { echo "SIGKILL: exit status $rc"; exit 1; }
/usr/bin/python3 - "$d" <<'PY'
import sys, os, json, h5py
d = sys.argv[1]
visible = sorted(f for f in os.listdir(d) if not f.startswith("."))
assert "checkpoint.h5" in visible, visible
for f in visible:
    if f.endswith(".h5"):
        h5py.File(d + "/" + f, "r").close()      # complete: opens
    elif f.endswith(".json"):
        json.load(open(d + "/" + f))
print("after SIGKILL, complete visible files:", visible, "hidden:", sorted(f for f in os.listdir(d) if f.startswith(".")))
PY
# a temporary of a process that is gone (as a kill during a write leaves it) must be cleaned up
sleep 0 & dead=$!; wait $dead
echo partial > "$d/.simulation.h5.tmp.$dead"
"$HF" simulate "$CFG" --out "$d" "${RUN[@]}" --restart "$d/checkpoint.h5" > /dev/null
compare "$d"
left=$(ls -A "$d" | grep '^\.' || true)
[ -z "$left" ] || { echo "temporaries left behind: $left"; exit 1; }

# 3. output folder that cannot be created / written, reported before the work starts
touch "$T/a_file"
for out in "$T/a_file" "$T/a_file/sub"; do
  set +e; "$HF" simulate "$CFG" --out "$out" "${RUN[@]}" 2> "$T/err"; rc=$?; set -e
  [ "$rc" = 2 ] || { echo "--out $out: exit status $rc"; cat "$T/err"; exit 1; }
  grep -q -- "--out $out: cannot create the output folder" "$T/err" || { cat "$T/err"; exit 1; }
  [ "$(wc -l < "$T/err")" = 1 ] || { echo "more than one message"; cat "$T/err"; exit 1; }
done
cat "$T/err"
echo "test_simulate_faults: all passed"
