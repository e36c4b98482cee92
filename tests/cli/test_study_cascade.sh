#!/usr/bin/env bash
# `hinflow study` with study.cascade over 2 MPI ranks: a spacing study of cascaded blocks at a
# reduced setting (study_quick.toml's design; a 50 pi channel at 512 x 33, t = 0..900, the probe
# 40 pi past block 1's pair 1): one block, two blocks 12 pi and 16 pi apart. Checks
#   - bad input: cascade.controllers set by hand, a cascade key in the grid without
#     study.cascade.enabled (one message naming the key, exit 2); an overlapping block
#     (the point recorded failed, naming the block; the others computed);
#   - every cascade column of the table equals the point's own cascade/cascade.json, and the
#     measured columns the point's check/summary.json against the shared uncontrolled run;
#   - the nonlinear reduction of the inlet mode's amplitude at the probe against the linear
#     prediction at the same x and omega (measured ratios 1.18, 1.01, 0.82 at this setting:
#     the grid is coarse and the run short), and two blocks against one in the flow.
# $1 = hinflow executable, $2 = source directory.
set -euo pipefail
HF="$1"; SRC="$2"
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
export HINFLOW_QUIET=1
. "$SRC/tests/cli/common.sh"
require_mpirun
PY=/usr/bin/python3
fail() { echo "test_study_cascade: $*"; exit 1; }
expect_error() { expect_one_line_error "$@"; }

# the study file: study_quick.toml's design and check settings, the cascade grid in front
{
  cat <<'TOML'
[study]
warm_start = false

[study.grid]
spacing = [ { "cascade.shifts" = ["0"] }, { "cascade.shifts" = ["0", "12pi"] }, { "cascade.shifts" = ["0", "16pi"] },
            { "cascade.shifts" = ["0", "4pi"] } ]

[study.check]
enabled = true
pair_x0 = "4.5pi"

[study.cascade]
enabled = true

[cascade]
x_end = "40pi"

TOML
  sed -n '/^\[channel\]/,$p' "$SRC/examples/study_quick.toml" |
    sed -e 's/^length = 50.26548245743669.*/length = "50pi"/' -e 's/^nx = 120/nx = 512/' -e 's/^ny = 25/ny = 33/' \
        -e 's/^t_end = 100.0/t_end = 900.0/'
} > "$T/study.toml"
grep -q '^length = "50pi"' "$T/study.toml" && grep -q '^nx = 512' "$T/study.toml" || fail "study_quick.toml changed: update the sed"

# ---- bad input -------------------------------------------------------------------------------
expect_error "cascade.controllers is set by the study from each point's design (study.cascade); remove it" \
  "$HF" study "$T/study.toml" --out "$T/bad" --set 'cascade.controllers=["x.mat"]'
expect_error "study.grid: 'cascade.shifts' is not a configuration key of this study (cascade keys need study.cascade.enabled = true)" \
  "$HF" study "$T/study.toml" --out "$T/bad" --set study.cascade.enabled=false
[ ! -e "$T/bad" ] || fail "bad input created the output folder"

# ---- the study over 2 ranks ------------------------------------------------------------------
"${MPIRUN[@]}" "$HF" study "$T/study.toml" --out "$T/res" > "$T/log" 2>&1 || { cat "$T/log"; fail "the study failed"; }
[ -s "$T/res/study_cascade.png" ] || fail "no study_cascade.png"
$PY - "$T/res" <<'PY'
import csv, json, math, sys
out = sys.argv[1]
rows = [r for r in csv.DictReader(l for l in open(f"{out}/study.csv") if not l.startswith("#"))]
assert [r["status"] for r in rows] == ["ok", "ok", "ok", "failed"], [r["status"] for r in rows]
assert "block 2" in rows[3]["error"] and "overlap" in rows[3]["error"], rows[3]["error"]
one = None
for r in rows[:3]:
    name = r["name"]
    c = json.load(open(f"{out}/points/{name}/cascade/cascade.json"))
    p = json.load(open(f"{out}/points/{name}/point.json"))
    n = int(float(r["cascade_blocks"]))
    assert n == len(c["blocks"]), (name, n)
    for col, v in (("cascade_reduction_022", c["total"]["at_0.22"]), ("cascade_reduction_worst", c["total"]["worst_in_band"]),
                   ("cascade_band_rms", c["total"]["band_rms"]), ("cascade_x_end", c["x_end"])):
        assert math.isclose(float(r[col]), v, rel_tol=1e-12), (name, col, r[col], v)
    assert math.isclose(float(r["cascade_x_end"]), 40 * math.pi, rel_tol=1e-9), r["cascade_x_end"]
    # the measured columns from the two runs' summary.json at the probe (x = 4.5 pi + 40 pi)
    s = json.load(open(f"{out}/points/{name}/check/summary.json"))
    u = json.load(open(f"{out}/uncontrolled/{p['check']['uncontrolled']}/result.json"))
    xp = 44.5 * math.pi
    k = min(range(len(s["sensor_x"])), key=lambda i: abs(s["sensor_x"][i] - xp))
    ku = min(range(len(u["sensor_x"])), key=lambda i: abs(u["sensor_x"][i] - xp))
    assert abs(s["sensor_x"][k] - xp) < 1e-9 and abs(u["sensor_x"][ku] - xp) < 1e-9
    meas = u["sensor_amplitude_last_quarter"][ku][0] / s["sensor_amplitude_last_quarter"][k][0]
    assert math.isclose(float(r["reduction_nonlinear_forced"]), meas, rel_tol=1e-9), (name, r["reduction_nonlinear_forced"], meas)
    pred = float(r["reduction_predicted_forced"])
    print(f"{name}: {n} block(s), spacing {float(r['cascade_spacing']) / math.pi if n > 1 else float('nan'):.3g} pi: "
          f"linear at 0.22 {float(r['cascade_reduction_022']):.4g}, at omega {float(r['check_forcing_omega']):.4f} "
          f"predicted {pred:.4g}, measured {meas:.4g} (ratio {meas / pred:.3f})")
    # measured / predicted 1.18, 1.01, 0.82 at this setting
    assert 0.67 < meas / pred < 1.5, (name, meas, pred)
    if n == 1:
        one = meas
    else:  # measured 13.7x and 40.6x one block's
        assert meas > 10 * one, (name, meas, one)
print("cascade spacing study: table, files and the nonlinear-against-linear agreement checked")
PY
echo "test_study_cascade: ok"
