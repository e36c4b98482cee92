#!/usr/bin/env bash
# `hinflow simulate`: sensors and probes, the amplitude at each forcing frequency, and the
# measured reduction against a reference run (cfd.output.reference; cfd/probes.hpp).
#   1. summary.json's forcing_omega is the inlet mode's omega, and its amplitudes equal a second
#      least-squares fit (numpy) of the stored series over the last quarter;
#   2. a controlled run (the proportional law, working sign) with the uncontrolled run as its
#      reference reports reference / run at every sensor, rms and per omega, equal to the ratios of
#      the two summaries; a probe past the controlled window is recorded like any sensor;
#   3. a reference that does not exist, or one forced at another frequency: exit 2, the key named.
# $1 = hinflow executable, $2 = source directory.
set -euo pipefail
HF="$1"; SRC="$2"
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
export HINFLOW_QUIET=1 OMP_NUM_THREADS=${OMP_NUM_THREADS:-2}
CFG="$SRC/examples/cfd_short.toml"
RUN=(--set cfd.grid.nx=120 --set cfd.grid.ny=25 --set cfd.t_end=40.0 --set "cfd.output.wall_times=[40.0]"
     --set "cfd.output.field_times=[]" --set "cfd.sensors.x=[7.2, 19.8, 26.1, 32.4, 38.7, 45.0]")
PROP=(--set 'cfd.control.type="proportional"' --set cfd.control.k=-0.005 --set cfd.control.x_start=20.0
      --set cfd.control.x_end=28.0 --set cfd.control.zero_mass_flux=true)

"$HF" simulate "$CFG" --out "$T/open" "${RUN[@]}"
"$HF" simulate "$CFG" --out "$T/closed" "${RUN[@]}" "${PROP[@]}" --set "cfd.output.reference=\"$T/open\""
/usr/bin/python3 - "$T" <<'PY'
import json, sys
import h5py, numpy as np
T = sys.argv[1]
o, c = (json.load(open(f"{T}/{n}/summary.json")) for n in ("open", "closed"))
assert len(o["forcing_omega"]) == 1 and 0.2 < o["forcing_omega"][0] < 0.3, o["forcing_omega"]
assert o["forcing_omega"] == c["forcing_omega"]
for n, s in (("open", o), ("closed", c)):
    f = h5py.File(f"{T}/{n}/simulation.h5", "r")
    t, y = f["series/t"][()], f["series/sensor_shear"][()]
    frm = len(t) - max(1, len(t) // 4)
    w = s["forcing_omega"][0]
    B = np.column_stack([np.ones(len(t) - frm), np.cos(w * t[frm:]), np.sin(w * t[frm:])])
    coef = np.linalg.lstsq(B, y[frm:], rcond=None)[0]
    amp = np.hypot(coef[1], coef[2])
    got = np.array(s["sensor_amplitude_last_quarter"])[:, 0]
    assert y.shape[1] == 6 and got.shape == (6,), (y.shape, got.shape)
    err = np.max(np.abs(got / amp - 1))
    print(f"{n}: amplitudes {np.array2string(got, precision=3)} against numpy, max rel. difference {err:.1e}")
    assert err < 1e-14, err  # measured 8e-16: the same fit by another code
m = c["reduction_against_reference"]["measured"]
assert m["x"] == o["sensor_x"], m["x"]
assert m["fed_back"] == [False] * 6  # the proportional law reads the wall shear, not the sensors
for i in range(6):
    assert abs(m["rms"][i] / (o["sensor_rms_last_quarter"][i] / c["sensor_rms_last_quarter"][i]) - 1) < 1e-12
    a_o, a_c = o["sensor_amplitude_last_quarter"][i][0], c["sensor_amplitude_last_quarter"][i][0]
    assert abs(m["per_omega"][i][0] / (a_o / a_c) - 1) < 1e-12
print("reduction against the reference, rms per sensor:", ", ".join(f"{v:.3g}" for v in m["rms"]))
# upstream of the window (x = 7.2) the law changes nothing; inside it (x = 26.1) it halves the wave
assert abs(m["rms"][0] - 1) < 0.01 and m["rms"][2] > 2, m["rms"]  # measured 1.00 upstream, 2.38 at x = 26.1
PY

set +e
"$HF" simulate "$CFG" --out "$T/bad1" "${RUN[@]}" --set "cfd.output.reference=\"$T/nothing\"" 2> "$T/err1"; rc1=$?
"$HF" simulate "$CFG" --out "$T/bad2" "${RUN[@]}" --set "cfd.inflow.alpha_r=[0.9]" \
  --set "cfd.output.reference=\"$T/open\"" 2> "$T/err2"; rc2=$?
set -e
[ "$rc1" = 2 ] && grep -q "cfd.output.reference" "$T/err1" || { echo "missing reference: rc=$rc1"; cat "$T/err1"; exit 1; }
[ "$rc2" = 2 ] && grep -q "cfd.output.reference" "$T/err2" && grep -q "other frequencies" "$T/err2" ||
  { echo "another disturbance: rc=$rc2"; cat "$T/err2"; exit 1; }
head -1 "$T/err1"; head -1 "$T/err2"
echo "simulate probes: OK"
