#!/usr/bin/env bash
# `hinflow simulate` with the FXLMS controller (cfd.control.type = "fxlms", control/fxlms.hpp):
#   1. a run on a tiny grid with a synthetic plant.mat (two pumps, three routed sensors: the
#      reference and two errors) finishes; summary.json "fxlms" holds the resolved choices (the
#      given taps and step size, Ts = sample_every dt) and weights that adapted; the reference and
#      error sensors are marked fed back; the pumps moved;
#   2. the rules: without taps and step_size the run resolves them (taps_rule, step_rule true) and
#      the step is step_fraction of the bound it reports;
#   3. restart: a run stopped at t = 20 (its final checkpoint) and continued with --restart to
#      t = 40 equals the straight run to t = 40 BIT-FOR-BIT (sensor series, pump inputs, the
#      controller's weights and delay lines in the checkpoint);
#   4. a step past the stability bound: a warning, exit 4, the divergence message names the step and
#      its bound, the last checkpoint kept;
#   5. bad input: a missing plant file, taps = 0, an error sensor beyond cfd.sensors.x, an error
#      sensor not routed, a routing that does not match the plant's nmeas, a plant without nmeas:
#      exit 2, the key named; a checkpoint whose controller does not match the configuration (other
#      taps, or none configured): exit 2, the dataset named.
# $1 = hinflow executable, $2 = source directory.
set -euo pipefail
HF="$1"; SRC="$2"
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
export HINFLOW_QUIET=1 OMP_NUM_THREADS=1
CFG="$SRC/examples/cfd_short.toml"

# Synthetic generalised plant: inputs [w; u1; u2], outputs [z; y_ref; y1; y2] (nmeas = 3, ncon = 2).
# Each pump 100 / (s + 1) (eqs. (18)-(19)), then a lag 1 / (s / 2 + 1) to each sensor with a gain
# that falls with distance; the reference row sees the pumps weakly (its neutralisation path).
/usr/bin/python3 - "$T" <<'PY'
import sys, numpy as np, scipy.io as sio
T = sys.argv[1]
n = 4  # states: pump 1, lag 1, pump 2, lag 2
A = np.diag([-1.0, -2.0, -1.0, -2.0]); A[1, 0] = 2.0; A[3, 2] = 2.0
B = np.zeros((n, 3)); B[0, 1] = 100.0; B[2, 2] = 100.0; B[:, 0] = 0.1
C = np.zeros((4, n))
C[0, :] = 1e-3                             # z
C[1, [1, 3]] = [0.02, 0.01]                # y_ref: upstream, weak
C[2, [1, 3]] = [1.0, 0.5]                  # y1 (DC gain 100 per unit u, about the panels' shear response)
C[3, [1, 3]] = [0.5, 1.0]                  # y2
D = np.zeros((4, 3))
sio.savemat(f"{T}/plant.mat", dict(A=A, B=B, C=C, D=D, nmeas=3.0, ncon=2.0))
sio.savemat(f"{T}/no_nmeas.mat", dict(A=A, B=B, C=C, D=D))
PY
BASE=(--set cfd.dt=0.05 --set cfd.grid.nx=96 --set cfd.grid.ny=21 --set cfd.inflow.os_n=60 --set cfd.threads=1
      --set "cfd.output.wall_times=[]" --set "cfd.output.field_times=[]" --set cfd.output.series_every=1
      --set 'cfd.actuators.x0=[20.0,26.3]' --set 'cfd.sensors.x=[12.0,30.0,36.0,44.0]'
      --set 'cfd.control.type="fxlms"' --set 'cfd.control.sensor_order=[0,1,2]' --set 'cfd.control.actuator_order=[0,1]'
      --set "cfd.control.fxlms.plant=\"$T/plant.mat\"")
GIVEN=(--set cfd.control.fxlms.taps=40 --set cfd.control.fxlms.step_size=1e-4 --set cfd.control.fxlms.sample_every=4)

"$HF" simulate "$CFG" --out "$T/straight" "${BASE[@]}" "${GIVEN[@]}" --set cfd.t_end=40.0 > /dev/null
"$HF" simulate "$CFG" --out "$T/first" "${BASE[@]}" "${GIVEN[@]}" --set cfd.t_end=20.0 > /dev/null
"$HF" simulate "$CFG" --out "$T/second" "${BASE[@]}" "${GIVEN[@]}" --set cfd.t_end=40.0 \
  --restart "$T/first/checkpoint.h5" > /dev/null
"$HF" simulate "$CFG" --out "$T/rules" "${BASE[@]}" --set cfd.t_end=10.0 > /dev/null
/usr/bin/python3 - "$T" <<'PY'
import sys, json, h5py, numpy as np
T = sys.argv[1]
s = json.load(open(f"{T}/straight/summary.json"))
f = s["fxlms"]
assert s["status"] == "ok", s["status"]
assert f["taps"] == 40 and not f["taps_rule"] and f["step_size"] == 1e-4 and not f["step_rule"], f
assert abs(f["ts"] - 4 * 0.05) < 1e-15 and f["sample_every"] == 4, f
assert f["reference_sensor"] == 0 and f["error_sensors"] == [1, 2], f  # default: the routed sensors but the reference
assert f["neutralise_feedback"] and f["model_states"] == 4, f
assert f["final_weight_norm"] > 0, f
assert s["sensor_fed_back"] == [True, True, True, False], s["sensor_fed_back"]
u = h5py.File(f"{T}/straight/simulation.h5", "r")["series/u"][()]
assert np.abs(u).max() > 0, "the pumps never moved"
print(f"given: taps {f['taps']}, step {f['step_size']}, final weight norm {f['final_weight_norm']:.3e}, "
      f"max |u| {np.abs(u).max():.3e}")
r = json.load(open(f"{T}/rules/summary.json"))["fxlms"]
assert r["taps_rule"] and r["step_rule"] and r["taps"] >= 1, r
assert abs(r["step_size"] - 0.15 * r["step_bound"]) < 1e-12 * r["step_bound"], r
assert 0 < r["group_velocity"] < 1, r
print(f"rules: taps {r['taps']} (primary delay {r['primary_delay']:.2f}, settling {r['secondary_settling_samples']} "
      f"samples), step {r['step_size']:.4g} of bound {r['step_bound']:.4g}, c_g {r['group_velocity']:.4f}")
# restart: bit for bit
a, b = h5py.File(f"{T}/straight/simulation.h5", "r"), h5py.File(f"{T}/second/simulation.h5", "r")
for k in ["series/t", "series/sensor_shear", "series/q", "series/u"]:
    x, y = a[k][()], b[k][()]
    assert x.shape == y.shape and np.array_equal(x, y), (k, x.shape, y.shape)
a, b = h5py.File(f"{T}/straight/checkpoint.h5", "r"), h5py.File(f"{T}/second/checkpoint.h5", "r")
for k in ["psih", "g", "fxlms/w", "fxlms/r", "fxlms/x", "fxlms/z", "fxlms/zf", "fxlms/u_prev", "fxlms/power",
          "fxlms/samples", "fxlms/pumps/state", "fxlms/pumps/u"]:
    assert np.array_equal(a[k][()], b[k][()]), k
print("restart at t = 20: bit-identical to the straight run")
PY

# a step past the stability bound: a warning, then the run stops with exit 4, a message naming the
# step and its bound, and the last checkpoint kept
set +e
"$HF" simulate "$CFG" --out "$T/past" "${BASE[@]}" --set cfd.t_end=40.0 --set cfd.output.checkpoint_every=2.0 \
  --set cfd.control.fxlms.step_size=10.0 > /dev/null 2> "$T/past.err"; rc=$?
set -e
[ "$rc" = 4 ] || { echo "a step past the bound: rc=$rc, expected 4"; cat "$T/past.err"; exit 1; }
grep -q "^hinflow: simulate: warning: cfd.control.fxlms.step_size = 10 is .* times its stability bound .*expected to diverge" "$T/past.err" \
  && grep -q "^hinflow: simulate: diverged at t = .*the FXLMS step cfd.control.fxlms.step_size = 10 is .* times its stability bound .* (past it: lower the step); last checkpoint kept in $T/past/checkpoint.h5" "$T/past.err" \
  && [ -s "$T/past/checkpoint.h5" ] || { echo "a step past the bound: wrong messages or no checkpoint"; cat "$T/past.err"; exit 1; }
/usr/bin/python3 -c "
import json; s = json.load(open('$T/past/summary.json'))
assert s['status'] == 'diverged' and 'stability bound' in s['warnings'][0] and 'step_size' in s['message'], s"
echo "a step past the FXLMS bound: warning, exit 4, message naming cfd.control.fxlms.step_size, checkpoint kept"

bad() {  # bad NAME KEY ARGS...: exit 2 and the key named
  local name=$1 key=$2; shift 2
  set +e
  "$HF" simulate "$CFG" --out "$T/$name" "${BASE[@]}" --set cfd.t_end=1.0 "$@" 2> "$T/$name.err" > /dev/null; local rc=$?
  set -e
  [ "$rc" = 2 ] && grep -qF "$key" "$T/$name.err" || { echo "$name: rc=$rc, expected 2 naming $key"; cat "$T/$name.err"; exit 1; }
  head -1 "$T/$name.err"
}
bad missing cfd.control.fxlms.plant --set "cfd.control.fxlms.plant=\"$T/nothing.mat\""
bad taps cfd.control.fxlms.taps --set cfd.control.fxlms.taps=0
bad range cfd.control.fxlms.error_sensors --set 'cfd.control.fxlms.error_sensors=[9]'
bad unrouted cfd.control.fxlms.error_sensors --set 'cfd.control.fxlms.error_sensors=[3]'
bad routing cfd.control.sensor_order --set 'cfd.control.sensor_order=[0,1]'
bad nmeas cfd.control.fxlms.plant --set "cfd.control.fxlms.plant=\"$T/no_nmeas.mat\""
bad step cfd.control.fxlms.step_size --set cfd.control.fxlms.step_size=-1.0
# a checkpoint whose controller does not match: other taps, or no FXLMS controller in this run
bad restart_taps "/fxlms/w is 2 x 40" "${GIVEN[@]}" --set cfd.control.fxlms.taps=41 --set cfd.t_end=40.0 \
  --restart "$T/first/checkpoint.h5"
bad restart_none "holds an FXLMS controller state" --set 'cfd.control.type="none"' --set cfd.t_end=40.0 \
  --restart "$T/first/checkpoint.h5"
echo "simulate fxlms: OK"
