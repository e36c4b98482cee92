#!/usr/bin/env bash
# bench_grid_convergence — the controlled nonlinear loop on three grids, against the design's
# prediction at the same points and frequency.
#
# The paper design (examples/paper.toml; or DESIGN_DIR from an earlier run) in the loop of
# examples/cfd_controller.toml (single inlet mode, alpha_r = 1) with the design's sensors and two
# probes that are not fed back (10 pi and 20 pi past sensor 4), t = 0..600, on 768 x 49 (the main
# job's shortened setting), 1536 x 65 (the paper's) and 2048 x 81; each against the uncontrolled
# run on the same grid (cfd.output.reference). Prints, per point, the design's linear reduction
# at the inlet mode's omega, the measured one on each grid and its ratio to the finest grid's, and
# each run's wall time.
# Usage: bench/bench_grid_convergence.sh HINFLOW OUT [DESIGN_DIR [--set KEY=VALUE ...]]   (about 10 min
#        on 2 cores; the --set options go to every run, e.g. --set cfd.actuators.edge_width=0.4)
set -euo pipefail
HF=$1
OUT=$2
SRC=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$OUT"
D=${3:-$OUT/design}
shift $(( $# < 3 ? $# : 3 ))
extra_sets=("$@")
[ -f "$D/controller.mat" ] || "$HF" -q design "$SRC/examples/paper.toml" --no-figures --out "$D" \
  --set design.paper_weights_check=false --set 'design.reduction.orders=[]' --set design.reduction.smallest_order=false
common=(--set cfd.t_end=600.0 --set "cfd.output.wall_times=[600.0]" --set "cfd.output.field_times=[]"
        --set cfd.output.checkpoint_every=0.0 --set cfd.threads=1
        --set "cfd.sensors.x=[66.4956, 79.0620, 85.3452, 91.6284, 97.9115, 129.3274, 160.7434]" "${extra_sets[@]}")
# run KIND NX NY: the uncontrolled (open) or controlled (hinf) run on that grid, unless it exists
run() {
  local kind=$1 nx=$2 ny=$3 dir="$OUT/$1_$2x$3"
  [ -f "$dir/summary.json" ] && return 0
  local extra=()
  [ "$kind" = hinf ] && extra=(--set "cfd.control.file=\"$D/controller.mat\"" --set "cfd.output.reference=\"$OUT/open_${nx}x${ny}\"")
  OMP_NUM_THREADS=1 "$HF" -q simulate "$SRC/examples/$([ "$kind" = hinf ] && echo cfd_controller || echo cfd_single_mode).toml" \
    --out "$dir" "${common[@]}" --set cfd.grid.nx=$nx --set cfd.grid.ny=$ny "${extra[@]}" > "$dir.log" 2>&1
}
# two one-thread runs at a time; each controlled run after its reference
run open 768 49 & run open 2048 81 & wait
run hinf 768 49 & run open 1536 65 & wait
run hinf 1536 65 & run hinf 2048 81 & wait
/usr/bin/python3 - "$OUT" "$D" <<'PY'
import json, sys
import numpy as np
out, d = sys.argv[1], sys.argv[2]
grids = ["768x49", "1536x65", "2048x81"]
design = json.load(open(f"{d}/design.json"))
points = design["closed_loop_analysis"]["probes"]["points"]
runs = {g: json.load(open(f"{out}/hinf_{g}/summary.json")) for g in grids}
opens = {g: json.load(open(f"{out}/open_{g}/summary.json")) for g in grids}
omega = runs[grids[0]]["forcing_omega"][0]
print(f"reduction uncontrolled / controlled at omega = {omega:.5f} (amplitude over t in [450, 600])")
print(f"{'point':22s} {'x':>8s} {'linear':>8s} " + " ".join(f"{g:>9s} {'/finest':>7s}" for g in grids))
for i, p in enumerate(points):
    lin = np.interp(omega, p["omega"], p["reduction"])
    meas = [runs[g]["reduction_against_reference"]["measured"]["per_omega"][i][0] for g in grids]
    x = runs[grids[0]]["reduction_against_reference"]["measured"]["x"][i]
    print(f"{p['name']:22s} {x:8.2f} {lin:8.2f} " + " ".join(f"{m:9.2f} {m / meas[-1]:7.3f}" for m in meas))
for g in grids:
    print(f"{g}: uncontrolled {opens[g]['wall_seconds']:.0f} s ({opens[g]['ms_per_step']:.2f} ms/step), "
          f"controlled {runs[g]['wall_seconds']:.0f} s ({runs[g]['ms_per_step']:.2f} ms/step), one thread")
PY
