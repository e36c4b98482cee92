#!/usr/bin/env bash
# tradeoff_nonlinear — points of a trade-off study (examples/study_tradeoff*.toml) in the nonlinear
# flow: the main job's shortened setting (768 x 49, t = 0..600, single inlet mode alpha_r = 1, the
# design's sensors and the probes 10 pi and 20 pi past sensor 4, as bench_operating_range.sh), each
# point's full-order controller (points/<name>/controller.mat) against one uncontrolled run. Prints,
# per point, the measured reduction of the forced amplitude (summary.json
# reduction_against_reference) at sensor 4 and at the two probes, beside the design's linear
# prediction at the far probe at the same omega.
# Usage: bench/tradeoff_nonlinear.sh HINFLOW STUDY_DIR OUT [POINT ...]   (default points: all;
#        about 30 s per run on one core; finished runs are kept)
#        HINFLOW_BENCH_INPUT=packet: the five-mode wave packet of examples/cfd_packet.toml instead
#        (runs in OUT/packet): the forced rms at the three points, and at the far probe the
#        measured reduction at each of the packet's omegas beside the design's prediction there.
#        HINFLOW_BENCH_INPUT=pair:OMEGA: no inlet mode, the main job's upstream disturbing pair
#        (pairA: panels pi/2 long, pi apart, x0 = 20 + pi/2, amplitude 1e-4) at OMEGA (runs in
#        OUT/pair_OMEGA).
#        HINFLOW_BENCH_SETTING=paper: the paper's setting instead (1536 x 65, dt = 0.025,
#        t = 0..2000: the examples' grid and time; runs in OUT/paper and the inputs' folders under
#        it; 3.5-3.9 min a run, two side by side).
#        HINFLOW_BENCH_CONTROLLER=FILE: each point's FILE instead of controller.mat (for example
#        controller_32.mat, the 32-state reduction; runs named POINT_FILE); the prediction is then
#        that controller's (design.json "reduction", the entry of that file).
#        HINFLOW_BENCH_JOBS=N: N runs side by side, one thread each (default 2).
set -euo pipefail
HF=$1; STUDY=$2; OUT=$3; shift 3
SRC=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$OUT"
export HINFLOW_QUIET=1 OMP_NUM_THREADS=1
common=(--set "cfd.output.field_times=[]" --set cfd.threads=1
        --set "cfd.sensors.x=[66.4956, 79.0620, 85.3452, 91.6284, 97.9115, 129.3274, 160.7434]"
        --set "cfd.control.sensor_order=[0, 1, 2, 3, 4]")
if [ "${HINFLOW_BENCH_SETTING:-shortened}" = paper ]; then
  OUT="$OUT/paper"; mkdir -p "$OUT"
  common+=(--set "cfd.output.wall_times=[2000.0]")
else
  common+=(--set cfd.grid.nx=768 --set cfd.grid.ny=49 --set cfd.t_end=600.0 --set "cfd.output.wall_times=[600.0]"
           --set cfd.output.checkpoint_every=0.0)
fi
controller=${HINFLOW_BENCH_CONTROLLER:-controller.mat}
suffix=$([ "$controller" = controller.mat ] && echo "" || echo "_$(basename "$controller" .mat)")
points=("$@")
[ ${#points[@]} -gt 0 ] || mapfile -t points < <(ls "$STUDY/points")
if [ "${HINFLOW_BENCH_INPUT:-mode}" = packet ]; then
  OUT="$OUT/packet"; mkdir -p "$OUT"
  open_cfg=("$SRC/examples/cfd_packet.toml"); ctl_cfg=("$SRC/examples/cfd_packet.toml" --set 'cfd.control.type="statespace"')
elif [[ "${HINFLOW_BENCH_INPUT:-mode}" == pair:* ]]; then
  w=${HINFLOW_BENCH_INPUT#pair:}
  OUT="$OUT/pair_$w"; mkdir -p "$OUT"
  pair=(--set "cfd.inflow.amplitude=[0.0]" --set cfd.disturbance_pair.enabled=true --set cfd.disturbance_pair.omega=$w
        --set cfd.disturbance_pair.panel_length=1.5707963267948966 --set cfd.disturbance_pair.spacing=3.141592653589793
        --set cfd.disturbance_pair.x0=21.570796326794897 --set cfd.disturbance_pair.amplitude=1e-4)
  open_cfg=("$SRC/examples/cfd_single_mode.toml" "${pair[@]}"); ctl_cfg=("$SRC/examples/cfd_controller.toml" "${pair[@]}")
else
  open_cfg=("$SRC/examples/cfd_single_mode.toml"); ctl_cfg=("$SRC/examples/cfd_controller.toml")
fi
[ -f "$OUT/open/summary.json" ] || "$HF" -q simulate "${open_cfg[@]}" --out "$OUT/open" "${common[@]}" > "$OUT/open.log" 2>&1
# the controlled runs, HINFLOW_BENCH_JOBS at a time; a run that fails stops the bench with its log
jobs=${HINFLOW_BENCH_JOBS:-2}; pids=(); names=()
reap() {
  local i
  for i in "${!pids[@]}"; do
    wait "${pids[$i]}" || { echo "tradeoff_nonlinear: ${names[$i]} failed:" >&2; cat "$OUT/${names[$i]}.log" >&2; exit 1; }
  done
  pids=(); names=()
}
for p in "${points[@]}"; do
  run=$p$suffix
  [ -f "$OUT/$run/summary.json" ] && continue
  "$HF" -q simulate "${ctl_cfg[@]}" --out "$OUT/$run" "${common[@]}" \
    --set "cfd.control.file=\"$STUDY/points/$p/$controller\"" --set "cfd.output.reference=\"$OUT/open\"" > "$OUT/$run.log" 2>&1 &
  pids+=($!); names+=("$run")
  [ ${#pids[@]} -lt "$jobs" ] || reap
done
reap
/usr/bin/python3 - "$STUDY" "$OUT" "${HINFLOW_BENCH_INPUT:-mode}" "$suffix" "${points[@]}" <<'PY'
import json, sys
import numpy as np
study, out, kind, suffix, points = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5:]


def far_probe(p):
    """The design's linear prediction at the far probe for the controller that ran."""
    d = json.load(open(f"{study}/points/{p}/design.json"))
    probes = d["closed_loop_analysis"]["probes"]
    if suffix:
        probes = next(e for e in d["reduction"] if e.get("file") == suffix[1:] + ".mat")["probes"]
    return probes["points"][-1]


if kind == "packet":
    print("| point | parameters | sensor 4 | probe + 10pi | probe + 20pi | probe + 20pi per omega: measured (predicted) |")
    print("|---|---|---|---|---|---|")
    for p in points:
        m = json.load(open(f"{out}/{p}{suffix}/summary.json"))["reduction_against_reference"]["measured"]
        far = far_probe(p)
        par = json.load(open(f"{study}/points/{p}/point.json"))["parameters"]
        f = m["forced_rms"]
        per = ", ".join(f"{w:.3f}: {r:.3g} ({float(np.interp(w, far['omega'], far['reduction'])):.3g})"
                        for w, r in zip(m["omega"], m["per_omega"][6]))
        print(f"| {p} | {', '.join(f'{k.split(chr(46))[-1]}={v}' for k, v in par.items())} | {f[4]:.3g} | {f[5]:.3g} | {f[6]:.3g} | {per} |")
    sys.exit(0)
# the design's prediction is for a wave from far upstream: set beside the inlet mode only, not the pair
pair = kind.startswith("pair:")
print("| point | parameters | sensor 4 | probe + 10pi | probe + 20pi" + (" |" if pair else " (predicted) |"))
print("|---|---|---|---|---|")
for p in points:
    m = json.load(open(f"{out}/{p}{suffix}/summary.json"))["reduction_against_reference"]["measured"]
    w = json.load(open(f"{out}/{p}{suffix}/summary.json"))["forcing_omega"][0]
    far = far_probe(p)
    pred = float(np.interp(w, far["omega"], far["reduction"]))
    par = json.load(open(f"{study}/points/{p}/point.json"))["parameters"]
    f = m["forced_rms"]
    last = f"{f[6]:.3g}" if pair else f"{f[6]:.3g} ({pred:.3g})"
    print(f"| {p} | {', '.join(f'{k.split(chr(46))[-1]}={v}' for k, v in par.items())} | {f[4]:.3g} | {f[5]:.3g} | {last} |")
PY
