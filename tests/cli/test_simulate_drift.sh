#!/usr/bin/env bash
# `hinflow simulate` with a drifting Reynolds number and a scheduled controller:
#   1. bad input exits with status 2 and names the key: drift times and re of different lengths,
#      drift times not increasing, a drift Re <= 0, schedule files and re of different lengths,
#      schedule re not increasing or <= 0, no member files, an unknown transfer, a measured Re
#      (cfd.re, the drift, with the measurement error) outside the members' design Re, warm
#      transfer or interpolation with an unstable member, an unknown method, a blend outside (0, 1]; with
#      cfd.control.schedule.outside = "nearest" that run goes on with the nearest member and a
#      warning on stderr and in summary.json;
#   2. a short drifting run 8000 -> 12000 with two scheduled members at 8000 and 12000 (tiny grid) writes the Re
#      history (/series/re, /series/active_member) and the summary's reynolds / schedule blocks:
#      the operators were updated, Re reached the end of the ramp within the update tolerance, the
#      scheduler switched once, from member 0 to member 1, and member 1 is active in the last quarter;
#   3. the default transfer (auto) is warm_bumpless for stable members and bumpless with an unstable one.
# $1 = hinflow executable, $2 = source directory.
set -euo pipefail
HF="$1"; SRC="$2"
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
export HINFLOW_QUIET=1 OMP_NUM_THREADS=1
CFG="$SRC/examples/cfd_short.toml"
SMALL=(--set cfd.grid.nx=96 --set cfd.grid.ny=21 --set cfd.inflow.os_n=60 --set cfd.threads=1
       --set cfd.output.wall_times=[4.0] --set cfd.output.field_times=[] --set cfd.t_end=4.0 --set cfd.output.series_every=1)

/usr/bin/python3 - "$T" <<'PY'
import sys, numpy as np, scipy.io as sio
A = np.array([[-0.5, 0.0], [0.1, -0.8]]); B = np.array([[2e-5, -1e-4], [-4e-6, 1.5e-4]])
for i, C in enumerate([np.array([[0.3, -0.1], [0.05, 0.2]]), np.array([[-0.2, 0.25], [0.15, -0.1]])]):
    sio.savemat(f"{sys.argv[1]}/K{i}.mat", dict(A=A, B=B, C=C, D=np.zeros((2, 2))))
# an unstable member (pole at +0.05): warm transfer cannot run it open loop
sio.savemat(f"{sys.argv[1]}/Ku.mat", dict(A=np.array([[0.05, 0.0], [0.1, -0.8]]), B=B, C=np.array([[-0.2, 0.25], [0.15, -0.1]]),
                                      D=np.zeros((2, 2))))
PY
SCHED=(--set 'cfd.actuators.x0=[10.0,16.3]' --set 'cfd.sensors.x=[7.2,19.8]' --set cfd.control.type=scheduled
       --set "cfd.control.schedule.files=[\"$T/K0.mat\",\"$T/K1.mat\"]")
DRIFT=(--set 'cfd.reynolds_drift.times=[0.0,4.0]' --set 'cfd.reynolds_drift.re=[8000.0,12000.0]')

# 1: bad input, each must exit 2 and name its key
bad() {  # bad KEY ARGS...: the run must fail with status 2 and a message naming KEY
  local key="$1"; shift
  set +e; "$HF" simulate "$CFG" --out "$T/bad" "${SMALL[@]}" "$@" > /dev/null 2> "$T/err"; local rc=$?; set -e
  [ "$rc" = 2 ] && grep -q "$key" "$T/err" || { echo "expected exit 2 naming $key, got rc=$rc:"; cat "$T/err"; exit 1; }
}
bad cfd.reynolds_drift.re --set 'cfd.reynolds_drift.times=[0.0,4.0]' --set 'cfd.reynolds_drift.re=[8000.0]'
bad cfd.reynolds_drift.times --set 'cfd.reynolds_drift.times=[0.0,4.0,4.0]' --set 'cfd.reynolds_drift.re=[8000.0,9000.0,9000.0]'
bad cfd.reynolds_drift.re --set 'cfd.reynolds_drift.times=[0.0,4.0]' --set 'cfd.reynolds_drift.re=[8000.0,0.0]'
bad cfd.reynolds_drift.re --set 'cfd.reynolds_drift.times=[0.0,4.0]' --set 'cfd.reynolds_drift.re=[-1.0,9000.0]'
bad cfd.control.schedule.re "${SCHED[@]}" --set 'cfd.control.schedule.re=[9000.0]'
bad cfd.control.schedule.re "${SCHED[@]}" --set 'cfd.control.schedule.re=[11000.0,9000.0]'
bad cfd.control.schedule.re "${SCHED[@]}" --set 'cfd.control.schedule.re=[0.0,9000.0]'
bad cfd.control.schedule.files --set 'cfd.actuators.x0=[10.0,16.3]' --set 'cfd.sensors.x=[7.2,19.8]' \
    --set cfd.control.type=scheduled --set 'cfd.control.schedule.re=[9000.0]'
bad cfd.control.schedule.transfer "${SCHED[@]}" --set 'cfd.control.schedule.re=[9000.0,11000.0]' --set cfd.control.schedule.transfer=hot
# a measured Re outside the members' range [9000, 11000]: refused naming the key that sets it
bad "cfd.re: the measured Re 7000 lies outside the schedule's range \[9000, 11000\]" "${SCHED[@]}" \
    --set 'cfd.control.schedule.re=[9000.0,11000.0]' --set cfd.re=7000.0
bad "cfd.reynolds_drift.re: the measured Re spans \[8000, 12000\], partly outside" "${SCHED[@]}" "${DRIFT[@]}" \
    --set 'cfd.control.schedule.re=[9000.0,11000.0]'
bad "cfd.re: the measured Re 11110 lies outside" "${SCHED[@]}" --set 'cfd.control.schedule.re=[9000.0,11000.0]' \
    --set cfd.re=11000.0 --set cfd.control.schedule.measurement_error=0.01
bad cfd.control.schedule.outside "${SCHED[@]}" --set 'cfd.control.schedule.re=[9000.0,11000.0]' --set cfd.control.schedule.outside=clip
# warm transfer with an unstable member: refused, naming the key and the member's file
bad "cfd.control.schedule.transfer: \"warm\" runs the inactive members open loop and needs stable members; $T/Ku.mat" \
    --set 'cfd.actuators.x0=[10.0,16.3]' --set 'cfd.sensors.x=[7.2,19.8]' --set cfd.control.type=scheduled \
    --set "cfd.control.schedule.files=[\"$T/K0.mat\",\"$T/Ku.mat\"]" --set 'cfd.control.schedule.re=[9000.0,11000.0]' \
    --set cfd.re=9000.0 --set cfd.control.schedule.transfer=warm
# interpolation with an unstable member, an unknown method: refused, naming the key (and the file)
bad "cfd.control.schedule.method: \"interpolate\" runs every member on the measured signal and needs stable members; $T/Ku.mat" \
    --set 'cfd.actuators.x0=[10.0,16.3]' --set 'cfd.sensors.x=[7.2,19.8]' --set cfd.control.type=scheduled \
    --set "cfd.control.schedule.files=[\"$T/K0.mat\",\"$T/Ku.mat\"]" --set 'cfd.control.schedule.re=[9000.0,11000.0]' \
    --set cfd.re=9000.0 --set cfd.control.schedule.method=interpolate
bad cfd.control.schedule.method "${SCHED[@]}" --set 'cfd.control.schedule.re=[9000.0,11000.0]' --set cfd.control.schedule.method=blend
bad cfd.control.schedule.blend "${SCHED[@]}" --set 'cfd.control.schedule.re=[9000.0,11000.0]' --set cfd.control.schedule.blend=0.0
bad cfd.control.schedule.blend "${SCHED[@]}" --set 'cfd.control.schedule.re=[9000.0,11000.0]' --set cfd.control.schedule.blend=1.5
echo "bad input: exit 2 naming the key (18 cases)"
# ... or, with outside = "nearest", the nearest member runs, with a warning on stderr and in summary.json
"$HF" simulate "$CFG" --out "$T/near" "${SMALL[@]}" "${SCHED[@]}" --set 'cfd.control.schedule.re=[9000.0,11000.0]' \
  --set cfd.re=7000.0 --set cfd.control.schedule.outside=nearest > /dev/null 2> "$T/near.err"
grep -q "^hinflow: simulate: warning: the measured Re 7000 lies outside the schedule's range \[9000, 11000\].*nearest member" "$T/near.err" \
  || { echo "no warning for a Re outside the schedule:"; cat "$T/near.err"; exit 1; }
/usr/bin/python3 -c "
import json, sys; s = json.load(open('$T/near/summary.json'))
assert s['status'] == 'ok' and len(s['warnings']) == 1 and 'outside' in s['warnings'][0], s['warnings']
assert s['schedule']['active_per_quarter'][3]['active'] == 0, s['schedule']"
echo "outside the range with outside = nearest: member 0 runs, the warning on stderr and in summary.json"

# 2: a drifting scheduled run
"$HF" simulate "$CFG" --out "$T/run" "${SMALL[@]}" "${SCHED[@]}" "${DRIFT[@]}" --set 'cfd.control.schedule.re=[8000.0,12000.0]' > /dev/null
/usr/bin/python3 - "$T/run" <<'PY'
import sys, json, h5py, numpy as np
d = sys.argv[1]
s = json.load(open(d + "/summary.json"))
f = h5py.File(d + "/simulation.h5", "r")
re, mem, t = f["series/re"][()], f["series/active_member"][()], f["series/t"][()]
r, sc = s["reynolds"], s["schedule"]
assert s["status"] == "ok", s["status"]
assert re[0] == 8000.0 and abs(re[-1] - 12000.0) <= 0.005 * 12000.0, (re[0], re[-1])
assert np.all(np.diff(re) >= 0), "Re history of a rising ramp must not fall"
assert r["operator_updates"] > 10 and r["min"] == 8000.0, r
assert sc["switch_to"] == [1] and len(sc["switch_times"]) == 1, sc
k = int(np.argmax(mem > 0))
assert mem[0] == 0 and mem[-1] == 1 and re[k] > 10000.0 * 1.01 and re[k - 1] <= 10000.0 * 1.01, (k, re[k - 1], re[k])
assert sc["active_per_quarter"][0]["active"] == 0 and sc["active_per_quarter"][3]["active"] == 1, sc["active_per_quarter"]
print(f"drifting scheduled run: {r['operator_updates']} operator updates ({r['update_ms_mean']:.2f} ms each), "
      f"Re {re[0]:.0f} -> {re[-1]:.0f}, switch to member 1 at t = {sc['switch_times'][0]:.2f} (Re = {re[k]:.1f})")
PY
# the default transfer (auto): warm_bumpless for stable members (above), bumpless with an unstable one
"$HF" simulate "$CFG" --out "$T/auto" "${SMALL[@]}" --set 'cfd.actuators.x0=[10.0,16.3]' --set 'cfd.sensors.x=[7.2,19.8]' \
  --set cfd.control.type=scheduled --set "cfd.control.schedule.files=[\"$T/K0.mat\",\"$T/Ku.mat\"]" \
  --set 'cfd.control.schedule.re=[9000.0,11000.0]' --set cfd.re=9000.0 > /dev/null
/usr/bin/python3 -c "
import json; a = json.load(open('$T/auto/summary.json'))['schedule']['transfer']; b = json.load(open('$T/run/summary.json'))['schedule']['transfer']
assert (a, b) == ('bumpless', 'warm_bumpless'), (a, b)"
echo "transfer auto: warm_bumpless with stable members, bumpless with an unstable one"
echo "test_simulate_drift: all passed"
