#!/usr/bin/env bash
# `hinflow simulate` with cascaded control blocks ([cfd.blocks]): bad blocks are refused with one
# message naming the block and exit 2, before anything is written (the --out folder is not created);
# a good two-block run lists its blocks in summary.json and records every block's sensors.
# $1 = hinflow executable, $2 = source directory.
set -euo pipefail
HF="$1"; SRC="$2"
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
export HINFLOW_QUIET=1 OMP_NUM_THREADS=${OMP_NUM_THREADS:-2}
CFG="$SRC/examples/cfd_controller.toml"
# controllers as .h5 (datasets A, B, C, D): one with the block's 5 inputs and 4 outputs, one with 3 x 2
/usr/bin/python3 - "$T" <<'PY'
import sys, h5py, numpy as np
for name, (no, ni) in {"K.h5": (4, 5), "K_wrong.h5": (2, 3)}.items():
    with h5py.File(f"{sys.argv[1]}/{name}", "w") as f:
        f["A"] = -np.eye(2); f["B"] = 1e-4 * np.ones((2, ni)); f["C"] = 0.1 * np.ones((no, 2)); f["D"] = np.zeros((no, ni))
PY
SMALL=(--set cfd.grid.nx=192 --set cfd.grid.ny=17 --set cfd.t_end=0.5 --set cfd.inflow.os_n=60
       --set cfd.output.wall_times=[0.5] --set cfd.output.field_times=[] --set "cfd.control.file=\"$T/K.h5\"")
expect_refused() {  # expect_refused TEXT ARGS...: exit 2, TEXT in the message, no output folder
  local text=$1; shift
  local rc=0
  "$HF" simulate "$CFG" --out "$T/bad" "${SMALL[@]}" "$@" > "$T/out" 2> "$T/err" || rc=$?
  [ "$rc" = 2 ] || { echo "FAIL: exit $rc (expected 2) for $*"; cat "$T/err"; exit 1; }
  grep -qF "$text" "$T/err" || { echo "FAIL: message lacks '$text':"; cat "$T/err"; exit 1; }
  [ "$(wc -l < "$T/err")" = 1 ] || { echo "FAIL: more than one line:"; cat "$T/err"; exit 1; }
  [ ! -e "$T/bad" ] || { echo "FAIL: $T/bad was written for $*"; exit 1; }
}
expect_refused "cfd.blocks.shifts: block 2 (shift 20 = 6.366 pi) overlaps block 1" --set 'cfd.blocks.shifts=[20.0]'
expect_refused "past the outflow cfd.length" --set 'cfd.blocks.shifts=[92.0]'
expect_refused "cfd.blocks.files: block 2: the controller in $T/K_wrong.h5 has 3 inputs and 2 outputs" \
  --set 'cfd.blocks.shifts=[62.83185307179586]' --set "cfd.blocks.files=[\"$T/K_wrong.h5\"]"
expect_refused "cfd.blocks.files: block 2: controller file '$T/missing.h5' not found" \
  --set 'cfd.blocks.shifts=[62.83185307179586]' --set "cfd.blocks.files=[\"$T/missing.h5\"]"
expect_refused "did you mean 'cfd.blocks.shifts'" --set 'cfd.blocks.shift=[62.83185307179586]'
# a good run: two blocks 20 pi apart
"$HF" simulate "$CFG" --out "$T/two" "${SMALL[@]}" --set 'cfd.blocks.shifts=[62.83185307179586]'
/usr/bin/python3 - "$T/two/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
b = s["blocks"]
assert len(b) == 2 and b[1]["shift"] == 62.83185307179586, b
assert len(s["sensor_x"]) == 10 and abs(s["sensor_x"][5] - (66.4956 + 62.83185307179586)) < 1e-9, s["sensor_x"]
assert b[1]["sensors"] == [5, 6, 7, 8, 9] and b[1]["actuators"] == [4, 5, 6, 7], b
assert all(s["sensor_fed_back"]), s["sensor_fed_back"]
print("two blocks: sensors", s["sensor_x"])
PY
echo "test_simulate_blocks: ok"
