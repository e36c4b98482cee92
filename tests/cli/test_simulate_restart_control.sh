#!/usr/bin/env bash
# SIGTERM and --restart of `hinflow simulate` with a controller in the loop:
#   1. a state-space controller file (2 states, 2 routed sensors, 2 actuators; sensor_order and
#      actuator_order permuted, D != 0) driving two panel pairs through their pumps;
#   2. the proportional law (33) (k = -0.005, zero net flux) on a window of the wall.
# Each runs straight, and again stopped by SIGTERM (exit 143) and continued with --restart from the
# checkpoint it wrote. The continued run must equal the straight run BIT-FOR-BIT: the time series of
# the sensor shear, of the panel amplitudes q and pump inputs u of every actuator (1) and of max |v_w|
# (2), the wall profiles, the final controller state (/loop/state, /loop/y_prev: controller and pumps)
# and the final solver state, wall value g included. A restart that lost the controller or pump state
# differs already in the first step after it (the checkpoint's /loop/state scaled by 0.9: the sensor
# series differ by 1.3e-4). The law (33) has no state of its own: its wall value is solved anew each
# step from the flow, so it is the flow state (/psih, /zetah_prev, /nh_prev) that has to survive.
# Tiny grid (96 x 21), 40 000 steps of ~0.06 ms; $1 = hinflow executable, $2 = source directory.
set -euo pipefail
HF="$1"; SRC="$2"
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
export HINFLOW_QUIET=1 OMP_NUM_THREADS=1
CFG="$SRC/examples/cfd_short.toml"
BASE=(--set cfd.grid.nx=96 --set cfd.grid.ny=21 --set cfd.t_end=2000.0 --set cfd.output.checkpoint_every=20.0
      --set cfd.output.wall_times=[30.0,2000.0] --set cfd.output.field_times=[30.0] --set cfd.inflow.os_n=60
      --set cfd.threads=1 --set cfd.output.series_every=1)

/usr/bin/python3 - "$T/K.mat" <<'PY'
import sys, numpy as np, scipy.io as sio
A = np.array([[-0.5, 0.0], [0.1, -0.8]])
B = np.array([[2e-5, -1e-4], [-4e-6, 1.5e-4]])
C = np.array([[0.3, -0.1], [0.05, 0.2]])
D = np.array([[1e-6, -5e-6], [2e-7, 8e-6]])
sio.savemat(sys.argv[1], dict(A=A, B=B, C=C, D=D))
PY
SS=(--set 'cfd.actuators.x0=[10.0,16.3]' --set cfd.control.type=statespace --set "cfd.control.file=$T/K.mat"
    --set 'cfd.control.sensor_order=[1,0]' --set 'cfd.control.actuator_order=[1,0]')
PR=(--set cfd.control.type=proportional --set cfd.control.k=-0.005 --set cfd.control.x_start=20.0
    --set cfd.control.x_end=30.0 --set cfd.control.zero_mass_flux=true)

source "$(dirname "$0")/common.sh"  # wait_for_checkpoint

for law in statespace proportional; do
  if [ $law = statespace ]; then EXTRA=("${SS[@]}"); else EXTRA=("${PR[@]}"); fi
  "$HF" simulate "$CFG" --out "$T/straight_$law" "${BASE[@]}" "${EXTRA[@]}" > /dev/null
  d="$T/term_$law"
  "$HF" simulate "$CFG" --out "$d" "${BASE[@]}" "${EXTRA[@]}" > /dev/null 2> "$d.err" &
  pid=$!
  wait_for_checkpoint "$d" $pid
  sleep 0.3
  kill -s TERM $pid
  set +e; wait $pid; rc=$?; set -e
  [ "$rc" = 143 ] || { echo "$law: SIGTERM gave exit status $rc, expected 143"; cat "$d.err"; exit 1; }
  "$HF" simulate "$CFG" --out "$T/restart_$law" "${BASE[@]}" "${EXTRA[@]}" --restart "$d/checkpoint.h5" > /dev/null
  /usr/bin/python3 - "$law" "$T/straight_$law" "$T/restart_$law" "$d" <<'PY'
import sys, json, h5py, numpy as np
law, a, b, stopped = sys.argv[1:]
t_stop = json.load(open(stopped + "/summary.json"))["t_reached"]
assert 30 < t_stop < 2000, t_stop          # stopped in the middle of the run
assert json.load(open(a + "/summary.json"))["status"] == "ok"
assert json.load(open(b + "/summary.json"))["status"] == "ok"
series = ["series/t", "series/sensor_shear", "series/max_abs_wall_velocity", "series/max_abs_wall_shear",
          "wall/t", "wall/shear", "wall/v"]
state = ["psih", "zetah_prev", "nh_prev", "g", "t", "step", "loop/state", "loop/y_prev", "loop/have_prev"]
if law == "statespace":
    series += ["series/q", "series/u"]
x, y = h5py.File(a + "/simulation.h5", "r"), h5py.File(b + "/simulation.h5", "r")
for k in series:
    u, v = x[k][()], y[k][()]
    assert u.shape == v.shape, (law, k, u.shape, v.shape)
    assert np.array_equal(u, v), (law, k, np.abs(u - v).max())
x, y = h5py.File(a + "/checkpoint.h5", "r"), h5py.File(b + "/checkpoint.h5", "r")
for k in state:
    u, v = x[k][()], y[k][()]
    assert np.shape(u) == np.shape(v) and np.array_equal(u, v), (law, k)
s = h5py.File(a + "/simulation.h5", "r")
if law == "statespace":
    q, st = s["series/q"][()], x["loop/state"][()]
    assert q.shape[1] == 2 and np.abs(q[-2000:]).max() > 1e-6, np.abs(q).max()   # the pumps act until the end
    assert st.size == 4 and np.abs(st).max() > 0, st          # 2 controller + 2 pump states, active
    print(f"statespace: stopped at t = {t_stop:.2f}; restart bit-identical (q, u, sensor shear, controller state; "
          f"max |q| over the last 100 time units {np.abs(q[-2000:]).max():.3e})")
else:
    vmax = s["series/max_abs_wall_velocity"][()]
    assert vmax[-2000:].max() > 1e-8, vmax[-2000:].max()     # the law acts until the end
    print(f"proportional: stopped at t = {t_stop:.2f}; restart bit-identical (sensor shear, max |v_w|, wall v, g; "
          f"max |v_w| over the last 100 time units {vmax[-2000:].max():.3e})")
PY
done
echo "test_simulate_restart_control: all passed"
