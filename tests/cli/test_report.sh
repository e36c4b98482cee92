#!/usr/bin/env bash
# `hinflow report` on nonlinear runs: for cfd_<case>_uncontrolled and cfd_<case>_<controller>
# it writes the closed- against open-loop table into summary.md, with the reduction factor at
# the most downstream common sensor equal to the ratio of the two runs' summary.json rms values
# (recomputed here), and draws both runs' figures; a folder without results exits 2 naming it.
# $1 = hinflow executable, $2 = source directory.
set -euo pipefail
HF="$1"; SRC="$2"
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
export HINFLOW_QUIET=1 OMP_NUM_THREADS=${OMP_NUM_THREADS:-2}
CFG="$SRC/examples/cfd_short.toml"
SMALL=(--set cfd.grid.nx=120 --set cfd.grid.ny=25 --set cfd.t_end=60.0 --set "cfd.output.wall_times=[60.0]"
       --set "cfd.output.field_times=[]")
mkdir -p "$T/res"
"$HF" simulate "$CFG" --out "$T/res/cfd_case_uncontrolled" "${SMALL[@]}"
"$HF" simulate "$CFG" --out "$T/res/cfd_case_prop" "${SMALL[@]}" --set 'cfd.control.type="proportional"' \
  --set cfd.control.k=-0.005 --set cfd.control.x_start=20.0 --set cfd.control.x_end=30.0 --set cfd.control.zero_mass_flux=true
"$HF" report "$T/res" > "$T/out"
for f in cfd_case_uncontrolled/wall_shear.png cfd_case_prop/wall_shear.png cfd_case_prop/sensors.png summary.md; do
  test -s "$T/res/$f" || { echo "missing $f"; exit 1; }
done
/usr/bin/python3 - "$T/res" <<'PY'
import json, re, sys
d = sys.argv[1]
u = json.load(open(d + "/cfd_case_uncontrolled/summary.json"))
c = json.load(open(d + "/cfd_case_prop/summary.json"))
k = max(range(len(u["sensor_x"])), key=lambda i: u["sensor_x"][i])
want = u["sensor_rms_last_quarter"][k] / c["sensor_rms_last_quarter"][k]
md = open(d + "/summary.md").read()
m = re.search(r"\| `cfd_case_prop` vs `cfd_case_uncontrolled` \| ([0-9.]+) \(x = ", md)
assert m, "no closed-loop row in summary.md"
got = float(m.group(1))
assert abs(got - want) <= 5e-3 * want, (got, want)  # 3 significant digits
assert want > 1.5, ("the proportional law should reduce the downstream shear", want)
assert "configuration\": \"[cfd]" not in md, "summary.md repeats the configuration string"
print(f"report: reduction {got} (recomputed {want:.3f})")
# downstream.json: the same pair, every sensor, reference / run of the summaries (rms and per omega);
# no linear prediction for a proportional law
pm = json.load(open(d + "/downstream.json"))
assert [r["run"] for r in pm["runs"]] == ["cfd_case_prop"], pm["runs"]
r = pm["runs"][0]
assert r["reference"] == "cfd_case_uncontrolled" and r["prediction"].startswith("none"), r["prediction"]
assert r["omega"] == u["forcing_omega"] and len(r["probes"]) == len(u["sensor_x"])
for i, p in enumerate(r["probes"]):
    assert p["x"] == u["sensor_x"][i] and "predicted" not in p
    assert abs(p["measured_rms"] / (u["sensor_rms_last_quarter"][i] / c["sensor_rms_last_quarter"][i]) - 1) < 1e-12
    a_u, a_c = u["sensor_amplitude_last_quarter"][i][0], c["sensor_amplitude_last_quarter"][i][0]
    assert abs(p["measured"][0] / (a_u / a_c) - 1) < 1e-12
assert "Prediction against measurement" in md
print("report: downstream.json pairs the runs and holds the measured reductions")
PY
set +e
mkdir -p "$T/empty"; "$HF" report "$T/empty" 2> "$T/err"; rc=$?
set -e
[ "$rc" = 2 ] && grep -q "empty" "$T/err" || { echo "empty folder: rc=$rc"; cat "$T/err"; exit 1; }
echo "test_report: all passed"
