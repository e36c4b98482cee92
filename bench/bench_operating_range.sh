#!/usr/bin/env bash
# bench_operating_range — the operating range Re = 8000..12000: the nominal controller, the
# controllers scheduled on the measured Re, one robust controller over the range and the adaptive
# FXLMS filter, side by side in the nonlinear loop.
#
#   1. the nominal design (examples/paper.toml, Re = 1e4) and the family of
#      examples/study_schedule.toml (members at 8000, 9000, ..., 12000, each guaranteed over its
#      sub-interval by Theorem 1);
#      the family of examples/study_schedule_fine.toml (nine members 500 apart, each covering
#      250 either side; run as scheduled_fine, each member's 32-state reduction where it keeps
#      gamma < 1, else the smallest order that does);
#      the dense family designed with the downstream objective (scheduled_fine_down, its members
#      chosen as scheduled_fine's);
#      the dense downstream family with the far rows weighted over a wider band
#      (scheduled_fine_wide: design.objective_weight = 1.5, design.weights.bandwidth = 1.75, the
#      point (1.5, 1.75) of examples/study_tradeoff_paper_setting.toml, the one design of the weight
#      study that met the three linear targets at 1e4;
#      each member at full order: no 32-state reduction keeps gamma < 1);
#      and the five-member family designed with the downstream objective (design.objective =
#      "downstream", rule (e): the shear 10 pi and 20 pi past the last sensor penalised too), each
#      member at full order (its 32-state reduction does not keep gamma < 1 for every member);
#   2. the robust controller: `hinflow tune` of the nominal 32-state controller over the members'
#      plants at 8000, 10000 and 12000 (the multi-model descent), with its gamma on each plant;
#   3. at Re = 8000, 9000, 10000, 11000, 12000 (main job's shortened setting: 768 x 49,
#      t = 0..600, single inlet mode alpha_r = 1): uncontrolled, nominal (controller_32),
#      scheduled (the five members' controller_32, the scheduler given the solver's Re),
#      scheduled_down (the downstream family's controller.mat, likewise), robust,
#      FXLMS (secondary path from the nominal plant.mat);
#      the same at every Re with the wave packet of Figs. 14-16 (five modes, alpha_r = 0.8..1.2);
#   4. Re drifting 8000 -> 12000 -> 8000 over t = 0..600 (examples/cfd_drift.toml's drift) for
#      each controller and uncontrolled, the scheduled ones with each state transfer at a switch
#      (cfd.control.schedule.transfer): the default (auto: the members are stable, so warm_bumpless:
#      all run in parallel, corrected to a continuous u at the switch), bumpless, warm, and the
#      minimum-norm state (min_norm, the old bumpless rule, for comparison), and
#      the same drift over t = 0..2000 (slow against the flow's transit time), there also the
#      member of Re = 1e4 alone (no switching), to tell the switching from the members; the two
#      dense families also interpolated (cfd.control.schedule.method = "interpolate", kinds *_interp),
#      the downstream one also with blend zones of a quarter and a half of each interval (*_blend25,
#      *_blend50: each member alone, and certified, outside them), the other with a half;
#   5. between the dense families' members (Re = 8250, 9250, 10250, 11250, 11750, where switching
#      runs one neighbour and interpolation the mean of both), switching against interpolation, and
#      the interpolated controller's gamma on the neighbours' plants (schedule_interpolation_gamma.py).
# Prints the table (rms shear at sensor 4 and at the far probe 20 pi past it, uncontrolled /
# controlled, over the last quarter; for the drift per quarter of the run; the peak wall
# velocity of each run) and writes OUT/operating_range.json and OUT/operating_range.png.
# Usage: bench/bench_operating_range.sh HINFLOW OUT   (about 160 min on 2 cores, 50 min more with
#        HINFLOW_BENCH_PAPER=1; finished steps are skipped when run again: the study restarts, runs
#        with a summary.json are kept)
set -euo pipefail
HF=$1
OUT=$2
SRC=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$OUT"
export HINFLOW_QUIET=1
# ---- 1. designs ----
# the nominal design analysed on the 17-point grid 8000, 8250, ..., 12000 (Theorem 1 on the data at
# each Re with its model set, the reduction there), as the family's members are
fine="[8000.0, 8250.0, 8500.0, 8750.0, 9000.0, 9250.0, 9500.0, 9750.0, 10250.0, 10500.0, 10750.0, 11000.0, 11250.0, 11500.0, 11750.0, 12000.0]"
[ -f "$OUT/nominal/controller_32.mat" ] || "$HF" -q design "$SRC/examples/paper.toml" --out "$OUT/nominal" \
  --set "design.robustness.analyse_re=$fine" > "$OUT/nominal.log" 2>&1
# (a finished family is kept: the study would redo every point after a change of the schema's defaults)
[ -f "$OUT/schedule/study.csv" ] || "$HF" -q study "$SRC/examples/study_schedule.toml" --out "$OUT/schedule" > "$OUT/schedule.log" 2>&1
[ -f "$OUT/schedule_fine/study.csv" ] || "$HF" -q study "$SRC/examples/study_schedule_fine.toml" --out "$OUT/schedule_fine" \
  > "$OUT/schedule_fine.log" 2>&1
[ -f "$OUT/schedule_fine_down/study.csv" ] || "$HF" -q study "$SRC/examples/study_schedule_fine.toml" \
  --out "$OUT/schedule_fine_down" --set 'design.objective="downstream"' --set study.check.controller_order=0 \
  > "$OUT/schedule_fine_down.log" 2>&1
[ -f "$OUT/schedule_fine_wide/study.csv" ] || "$HF" -q study "$SRC/examples/study_schedule_fine.toml" \
  --out "$OUT/schedule_fine_wide" --set 'design.objective="downstream"' --set study.check.controller_order=0 \
  --set design.objective_weight=1.5 --set design.weights.bandwidth=1.75 --set 'design.reduction.orders=[32]' \
  --set 'design.reduction.methods=["performance"]' --set design.reduction.smallest_order=false \
  > "$OUT/schedule_fine_wide.log" 2>&1
[ -f "$OUT/schedule_down/study.csv" ] || "$HF" -q study "$SRC/examples/study_schedule.toml" --out "$OUT/schedule_down" \
  --set 'design.objective="downstream"' --set study.check.controller_order=0 > "$OUT/schedule_down.log" 2>&1
# members FAMILY COUNT: the members' folders of a family in the order of their Re, into RES and DIRS
members() {
  local m
  mapfile -t m < <(/usr/bin/python3 - "$OUT/$1" <<'PY'
import json, pathlib, sys
pts = sorted(pathlib.Path(sys.argv[1], "points").glob("p*/point.json"))
rows = sorted((json.load(open(p))["parameters"]["channel.re"], p.parent) for p in pts)
for re, d in rows:
    print(f"{re:.1f} {d}")
PY
)
  RES=(); DIRS=()
  for e in "${m[@]}"; do RES+=("${e%% *}"); DIRS+=("${e#* }"); done
  [ ${#RES[@]} = "$2" ] || { echo "bench_operating_range: $1: expected $2 members, found ${#RES[@]}" >&2; exit 1; }
}
members schedule_fine 9
# each member's 32-state performance reduction where it keeps gamma < 1, else the smallest order
# that does, else the full-order controller (design.json "reduction")
guaranteed() {
  /usr/bin/python3 - "$1" <<'PY'
import json, sys
red = json.load(open(sys.argv[1] + "/design.json"))["reduction"]
ok = lambda e: isinstance(e.get("gamma"), float) and e["gamma"] < 1 and e.get("file")
k32 = [e for e in red if e["order"] == 32 and e["method"] == "performance" and ok(e)]
small = [e for e in red if e["method"] == "performance_smallest" and ok(e)]
print(sys.argv[1] + "/" + ((k32 or small)[0]["file"] if k32 or small else "controller.mat"))
PY
}
files_fine=""; res_fine=""
for i in "${!DIRS[@]}"; do files_fine+="\"$(guaranteed "${DIRS[$i]}")\", "; res_fine+="${RES[$i]}, "; done
members schedule_fine_down 9
files_fine_down=""
for i in "${!DIRS[@]}"; do files_fine_down+="\"$(guaranteed "${DIRS[$i]}")\", "; done
members schedule_fine_wide 9
files_fine_wide=""
for i in "${!DIRS[@]}"; do files_fine_wide+="\"${DIRS[$i]}/controller.mat\", "; done
members schedule_down 5
files_down=""
for i in 0 1 2 3 4; do files_down+="\"${DIRS[$i]}/controller.mat\", "; done
members schedule 5
# ---- 2. one robust controller over the range ----
[ -f "$OUT/robust_32.mat" ] || "$HF" tune --plant "${DIRS[0]}/plant.mat" --plant "${DIRS[2]}/plant.mat" \
  --plant "${DIRS[4]}/plant.mat" --start "$OUT/nominal/controller_32.mat" --out "$OUT/robust_32.mat" \
  --rounds 3 --iterations 40 --json > "$OUT/robust_32.json" 2> "$OUT/robust_32.log"
# ---- 3./4. nonlinear runs ----
common=(--set cfd.grid.nx=768 --set cfd.grid.ny=49 --set cfd.t_end=600.0 --set "cfd.output.wall_times=[600.0]"
        --set "cfd.output.field_times=[]" --set cfd.output.checkpoint_every=0.0 --set cfd.threads=1
        --set "cfd.sensors.x=[66.4956, 79.0620, 85.3452, 91.6284, 97.9115, 129.3274, 160.7434]"
        --set "cfd.control.sensor_order=[0, 1, 2, 3, 4]")
files=""; res=""
for i in 0 1 2 3 4; do files+="\"${DIRS[$i]}/controller_32.mat\", "; res+="${RES[$i]}, "; done
drift=(--set "cfd.reynolds_drift.times=[0.0, 300.0, 600.0]" --set "cfd.reynolds_drift.re=[8000.0, 12000.0, 8000.0]")
# the same drift over t = 0..2000 (the paper's run length), slow against the flow's transit time
slow=(--set cfd.t_end=2000.0 --set "cfd.output.wall_times=[2000.0]" --set "cfd.reynolds_drift.times=[0.0, 1000.0, 2000.0]"
      --set "cfd.reynolds_drift.re=[8000.0, 12000.0, 8000.0]")
# args_of KIND: the configuration file and keys of each controller, into the array A
args_of() {
  case $1 in
    open) A=("$SRC/examples/cfd_single_mode.toml") ;;
    nominal) A=("$SRC/examples/cfd_controller.toml" --set "cfd.control.file=\"$OUT/nominal/controller_32.mat\"") ;;
    robust) A=("$SRC/examples/cfd_controller.toml" --set "cfd.control.file=\"$OUT/robust_32.mat\"") ;;
    scheduled) A=("$SRC/examples/cfd_controller.toml" --set 'cfd.control.type="scheduled"' --set 'cfd.control.file=""'
                  --set "cfd.control.schedule.files=[${files%, }]" --set "cfd.control.schedule.re=[${res%, }]") ;;
    member) A=("$SRC/examples/cfd_controller.toml" --set "cfd.control.file=\"${DIRS[2]}/controller_32.mat\"") ;;
    scheduled_down) A=("$SRC/examples/cfd_controller.toml" --set 'cfd.control.type="scheduled"' --set 'cfd.control.file=""'
                       --set "cfd.control.schedule.files=[${files_down%, }]" --set "cfd.control.schedule.re=[${res%, }]") ;;
    scheduled_fine) A=("$SRC/examples/cfd_controller.toml" --set 'cfd.control.type="scheduled"' --set 'cfd.control.file=""'
                    --set "cfd.control.schedule.files=[${files_fine%, }]" --set "cfd.control.schedule.re=[${res_fine%, }]") ;;
    scheduled_fine_down) A=("$SRC/examples/cfd_controller.toml" --set 'cfd.control.type="scheduled"' --set 'cfd.control.file=""'
                         --set "cfd.control.schedule.files=[${files_fine_down%, }]" --set "cfd.control.schedule.re=[${res_fine%, }]") ;;
    scheduled_fine_wide) A=("$SRC/examples/cfd_controller.toml" --set 'cfd.control.type="scheduled"' --set 'cfd.control.file=""'
                         --set "cfd.control.schedule.files=[${files_fine_wide%, }]" --set "cfd.control.schedule.re=[${res_fine%, }]") ;;
    scheduled_fine_bumpless) args_of scheduled_fine; A+=(--set 'cfd.control.schedule.transfer="bumpless"') ;;
    scheduled_fine_interp) args_of scheduled_fine; A+=(--set 'cfd.control.schedule.method="interpolate"') ;;
    scheduled_fine_down_interp) args_of scheduled_fine_down; A+=(--set 'cfd.control.schedule.method="interpolate"') ;;
    scheduled_fine_down_blend25) args_of scheduled_fine_down_interp; A+=(--set cfd.control.schedule.blend=0.25) ;;
    scheduled_fine_down_blend50) args_of scheduled_fine_down_interp; A+=(--set cfd.control.schedule.blend=0.5) ;;
    scheduled_fine_blend50) args_of scheduled_fine_interp; A+=(--set cfd.control.schedule.blend=0.5) ;;
    scheduled_warm) args_of scheduled; A+=(--set 'cfd.control.schedule.transfer="warm"') ;;
    scheduled_down_warm) args_of scheduled_down; A+=(--set 'cfd.control.schedule.transfer="warm"') ;;
    scheduled_min_norm) args_of scheduled; A+=(--set 'cfd.control.schedule.transfer="min_norm"') ;;
    scheduled_down_min_norm) args_of scheduled_down; A+=(--set 'cfd.control.schedule.transfer="min_norm"') ;;
    scheduled_bumpless) args_of scheduled; A+=(--set 'cfd.control.schedule.transfer="bumpless"') ;;
    scheduled_down_bumpless) args_of scheduled_down; A+=(--set 'cfd.control.schedule.transfer="bumpless"') ;;
    fxlms) A=("$SRC/examples/cfd_fxlms.toml" --set "cfd.control.fxlms.plant=\"$OUT/nominal/plant.mat\"") ;;
  esac
}
# run NAME KIND ARGS...: one run unless it finished before, on the grid and times of `grid`
grid=("${common[@]}")
run() {
  local name=$1 kind=$2 dir="$OUT/runs/$1" A rc=0; shift 2
  [ -f "$dir/summary.json" ] && return 0
  mkdir -p "$OUT/runs"
  args_of "$kind"
  OMP_NUM_THREADS=1 "$HF" -q simulate "${A[@]}" --out "$dir" "${grid[@]}" "$@" > "$dir.log" 2>&1 || rc=$?
  [ $rc = 0 ] || echo "bench_operating_range: $name exited with status $rc (see $dir.log)" >&2
}
kinds=(nominal scheduled scheduled_fine scheduled_down scheduled_fine_down scheduled_fine_wide robust fxlms)
for re in 8000 9000 10000 11000 12000; do
  run "re${re}_open" open --set cfd.re=$re.0
  pids=()
  for k in "${kinds[@]}"; do
    run "re${re}_$k" "$k" --set cfd.re=$re.0 --set "cfd.output.reference=\"$OUT/runs/re${re}_open\"" & pids+=($!)
    [ ${#pids[@]} = 2 ] && { wait "${pids[@]}"; pids=(); }
  done
  [ ${#pids[@]} = 0 ] || wait "${pids[@]}"
done
# the wave packet of Figs. 14-16 (five modes, alpha_r = 0.8 .. 1.2, 3e-5 each) at every Re
packet=(--set "cfd.inflow.alpha_r=[0.8, 0.9, 1.0, 1.1, 1.2]" --set "cfd.inflow.amplitude=[3.0e-5]"
        --set "cfd.inflow.phase=[0.0, 0.0, 0.0, 0.0, 0.0]")
for re in 8000 9000 10000 11000 12000; do
  run "pk${re}_open" open --set cfd.re=$re.0 "${packet[@]}"
  pids=()
  for k in "${kinds[@]}"; do
    run "pk${re}_$k" "$k" --set cfd.re=$re.0 "${packet[@]}" --set "cfd.output.reference=\"$OUT/runs/pk${re}_open\"" & pids+=($!)
    [ ${#pids[@]} = 2 ] && { wait "${pids[@]}"; pids=(); }
  done
  [ ${#pids[@]} = 0 ] || wait "${pids[@]}"
done
run drift_open open "${drift[@]}"
pids=()
for k in "${kinds[@]}" scheduled_warm scheduled_down_warm scheduled_bumpless scheduled_fine_bumpless scheduled_down_bumpless scheduled_min_norm scheduled_down_min_norm \
         scheduled_fine_interp scheduled_fine_down_interp scheduled_fine_down_blend25 scheduled_fine_down_blend50 scheduled_fine_blend50; do
  run "drift_$k" "$k" "${drift[@]}" & pids+=($!)
  [ ${#pids[@]} = 2 ] && { wait "${pids[@]}"; pids=(); }
done
[ ${#pids[@]} = 0 ] || wait "${pids[@]}"
run slow_open open "${slow[@]}"
pids=()
for k in "${kinds[@]}" scheduled_warm scheduled_down_warm scheduled_bumpless scheduled_fine_bumpless scheduled_down_bumpless scheduled_min_norm scheduled_down_min_norm member \
         scheduled_fine_interp scheduled_fine_down_interp scheduled_fine_down_blend25 scheduled_fine_down_blend50 scheduled_fine_blend50; do
  run "slow_$k" "$k" "${slow[@]}" & pids+=($!)
  [ ${#pids[@]} = 2 ] && { wait "${pids[@]}"; pids=(); }
done
[ ${#pids[@]} = 0 ] || wait "${pids[@]}"
# between the dense families' members (each Re a switching point, 250 from both neighbours):
# switching (the member of the lower Re runs there) against interpolation (the two neighbours' mean)
for re in 8250 9250 10250 11250 11750; do
  run "mid${re}_open" open --set cfd.re=$re.0
  pids=()
  for k in nominal scheduled_fine scheduled_fine_interp scheduled_fine_down scheduled_fine_down_interp scheduled_fine_wide; do
    run "mid${re}_$k" "$k" --set cfd.re=$re.0 --set "cfd.output.reference=\"$OUT/runs/mid${re}_open\"" & pids+=($!)
    [ ${#pids[@]} = 2 ] && { wait "${pids[@]}"; pids=(); }
  done
  [ ${#pids[@]} = 0 ] || wait "${pids[@]}"
done
# 6. (HINFLOW_BENCH_PAPER=1, about 50 min more) the paper's setting, 1536 x 65, dt = 0.025,
# t = 0..2000, at the ends of the range, where the nominal controller is weakest, and at 1e4:
# uncontrolled, nominal and the dense downstream families (at a member's Re the switched and the
# interpolated family are that member), single mode and wave packet
if [ "${HINFLOW_BENCH_PAPER:-0}" = 1 ]; then
  paper=(--set cfd.t_end=2000.0 --set "cfd.output.wall_times=[2000.0]" --set "cfd.output.field_times=[]"
         --set cfd.output.checkpoint_every=500.0 --set cfd.threads=1
         --set "cfd.sensors.x=[66.4956, 79.0620, 85.3452, 91.6284, 97.9115, 129.3274, 160.7434]"
         --set "cfd.control.sensor_order=[0, 1, 2, 3, 4]")
  grid=("${paper[@]}")  # the file's defaults: the paper's grid and time step
  pids=()
  for re in 8000 10000 12000; do
    run "paper${re}_open" open --set cfd.re=$re.0 & pids+=($!)
    [ ${#pids[@]} = 2 ] && { wait "${pids[@]}"; pids=(); }
  done
  [ ${#pids[@]} = 0 ] || wait "${pids[@]}"
  pids=()
  for re in 8000 10000 12000; do
    for k in nominal scheduled_fine_down scheduled_fine_wide; do
      run "paper${re}_$k" "$k" --set cfd.re=$re.0 --set "cfd.output.reference=\"$OUT/runs/paper${re}_open\"" & pids+=($!)
      [ ${#pids[@]} = 2 ] && { wait "${pids[@]}"; pids=(); }
    done
  done
  [ ${#pids[@]} = 0 ] || wait "${pids[@]}"
  # the wave packet there, for the nominal controller and the family that holds 30x for it on the
  # shortened setting at every Re (scheduled_fine_wide)
  pids=()
  for re in 8000 10000 12000; do
    run "paperpk${re}_open" open --set cfd.re=$re.0 "${packet[@]}" & pids+=($!)
    [ ${#pids[@]} = 2 ] && { wait "${pids[@]}"; pids=(); }
  done
  [ ${#pids[@]} = 0 ] || wait "${pids[@]}"
  pids=()
  for re in 8000 10000 12000; do
    for k in nominal scheduled_fine_wide; do
      run "paperpk${re}_$k" "$k" --set cfd.re=$re.0 "${packet[@]}" --set "cfd.output.reference=\"$OUT/runs/paperpk${re}_open\"" & pids+=($!)
      [ ${#pids[@]} = 2 ] && { wait "${pids[@]}"; pids=(); }
    done
  done
  [ ${#pids[@]} = 0 ] || wait "${pids[@]}"
fi
# the interpolated dense families' frozen-Re guarantee between the members (gamma of the
# neighbours' weighted sum on each neighbour's generalised plant)
[ -f "$OUT/interpolation_gamma.json" ] || /usr/bin/python3 "$SRC/bench/schedule_interpolation_gamma.py" "$HF" \
  "$OUT/interpolation_gamma.json" fine:"$files_fine" fine_down:"$files_fine_down"
/usr/bin/python3 "$SRC/bench/operating_range_table.py" "$OUT"
# why min_norm diverges with the downstream family: the members' free response after a switch
/usr/bin/python3 "$SRC/bench/bumpless_free_response.py" "$OUT"/schedule_down/points/p00{0,1,2,3,4} \
  "$OUT"/schedule/points/p00{0,1,2,3,4}/controller_32.h5 \
  $(for d in "$OUT"/schedule_fine/points/p*; do f=$(guaranteed "$d"); echo "${f%.mat}.h5"; done)
