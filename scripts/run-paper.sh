#!/usr/bin/env bash
# The main job: installs what is missing, builds hinflow in Release and reproduces the
# paper on its built-in configuration (examples/paper.toml), writing everything to
# results/ (or $1). Each step is a plain hinflow command; see README.md.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$here/results}
build=${HINFLOW_BUILD_DIR:-$here/build}
bash "$here/scripts/install-deps.sh"
cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release -DHINFLOW_BUILD_TESTS=OFF -DHINFLOW_BUILD_BENCH=OFF >/dev/null
cmake --build "$build" -j"$(nproc)" --target hinflow hinflow_python  # the CLI and import hinflow (PYTHONPATH=$build/python)
hf="$build/hinflow"
# A rerun starts from an empty folder, so that no file of an earlier run (another version, another
# design's controllers) is read or tabled as this one's; the previous results are kept beside it.
if [ -d "$out" ] && [ -n "$(ls -A "$out")" ]; then
  rm -rf "$out.previous"
  mv "$out" "$out.previous"
  echo "hinflow: the previous results are in $out.previous"
fi
mkdir -p "$out"
cfg="$here/examples/paper.toml"
"$hf" --version
echo "== 1. stability: Orr–Sommerfeld validation"
"$hf" os --re 10000 --alpha 1 --json > "$out/os_temporal_alpha1.json"
"$hf" os --re 10000 --omega 0.22 --json > "$out/os_w022.json"
"$hf" os --re 10000 --neutral --json > "$out/os_neutral.json"
echo "== 2. channel: frequency responses G_uz(jw, x - x0) (Figs. 3–5)"
"$hf" freqresp "$cfg" --out "$out/freqresp.h5" --json > "$out/freqresp.json"
"$hf" freqresp "$cfg" --omega 0.22 --out "$out/freqresp_w022.h5"
if "$hf" --help | grep -q ' design'; then
  echo "== 3. control: robust H-infinity design (Figs. 6–11)"
  # with the finished controller analysed at other Reynolds numbers (design.json "reynolds_robustness")
  "$hf" design "$cfg" --out "$out/design" --set 'design.robustness.analyse_re=[8000.0, 9000.0, 11000.0, 12000.0]'
  # the same configuration with the downstream objective (the shear 10 pi and 20 pi past the last sensor
  # penalised too, rule (e)), side by side with the paper's sensor objective in the shortened runs below
  echo "== 3b. control: the downstream objective (design.objective = \"downstream\")"
  "$hf" design "$cfg" --out "$out/design_downstream" --no-figures --set 'design.objective="downstream"' \
    --set design.paper_weights_check=false --set 'design.reduction.orders=[32]' --set 'design.reduction.methods=["performance"]' \
    --set design.reduction.smallest_order=false
  if "$hf" --help | grep -q ' cascade'; then
    echo "== 3c. control: three blocks of the design cascaded 40 pi apart (linear analysis of the coupled loops)"
    "$hf" cascade "$cfg" --out "$out/cascade" --set 'cascade.shifts=["0", "40pi", "80pi"]' \
      --set "cascade.controllers=[\"$out/design/controller.mat\"]"
  fi
fi
if "$hf" --help | grep -q ' simulate' && [ -f "$here/examples/cfd_short.toml" ]; then
  echo "== 4. cfd: short nonlinear simulation"
  "$hf" simulate "$here/examples/cfd_short.toml" --out "$out/cfd_short"
  if [ -f "$out/design/controller.mat" ]; then
    # Two simulations at a time, one OpenMP thread each: on this 2-core machine two 1-thread runs side
    # by side give about the throughput of one 2-thread run after the other (0.9x since the step's
    # blocks are dealt statically; bench/bench_cfd prints both), and pair the runs to be compared.
    # cfd_start NAME EXPECTED_STATUS CONFIG ARGS... starts a run in the background; cfd_wait checks
    # each run's exit status against the expected one (4 = diverged, for a gain above the threshold).
    cfd_pids=(); cfd_names=(); cfd_want=()
    cfd_start() {
      local name=$1 want=$2 cfg=$3; shift 3
      OMP_NUM_THREADS=1 "$hf" -q simulate "$cfg" --out "$out/$name" --set cfd.threads=1 "$@" > "$out/$name.log" 2>&1 &
      cfd_pids+=($!); cfd_names+=("$name"); cfd_want+=("$want")
    }
    cfd_wait() {
      local i rc bad=0
      for i in "${!cfd_pids[@]}"; do
        rc=0; wait "${cfd_pids[$i]}" || rc=$?
        if [ "$rc" != "${cfd_want[$i]}" ]; then
          echo "hinflow: ${cfd_names[$i]} exited with status $rc (expected ${cfd_want[$i]}):" >&2; cat "$out/${cfd_names[$i]}.log" >&2; bad=1
        else
          echo "   ${cfd_names[$i]}: $(tail -1 "$out/${cfd_names[$i]}.log")"
        fi
      done
      cfd_pids=(); cfd_names=(); cfd_want=()
      [ $bad = 0 ]
    }
    K=(--set "cfd.control.file=\"$out/design/controller.mat\"")
    Kd=(--set "cfd.control.file=\"$out/design_downstream/controller.mat\"")
    # The design's sensors [sensor 5, sensors 1..4] and two probes that are not fed back, 10 pi and 20 pi past
    # sensor 4 (design.analysis.probes, the points design.json predicts): the measured reduction there is
    # tabled beside the prediction by the report (downstream.json). The controller reads the first five.
    P=(--set "cfd.sensors.x=[66.4956, 79.0620, 85.3452, 91.6284, 97.9115, 129.3274, 160.7434]"
       --set "cfd.control.sensor_order=[0, 1, 2, 3, 4]")
    # --set cfd.output.reference=...: the uncontrolled run (finished before) whose reduction summary.json reports
    # The paper's setting (1536 x 65, dt = 0.025, 60 pi + 8 pi fringe, t = 0..2000: 80 000 steps each),
    # with the sensor series of the whole run (Figs. 13, 16) and wall profiles at t = 500, 1000, 1500, 2000.
    echo "== 4b. cfd: single inlet mode (Figs. 12-13), uncontrolled and with the H-infinity controller, 1536 x 65, t = 0..2000"
    cfd_start cfd_single_uncontrolled 0 "$here/examples/cfd_single_mode.toml" "${P[@]}"
    cfd_start cfd_single_hinf 0 "$here/examples/cfd_controller.toml" "${K[@]}" "${P[@]}"
    cfd_wait
    echo "== 4c. cfd: five-mode wave packet (Figs. 14-16), uncontrolled and with the H-infinity controller, 1536 x 65, t = 0..2000"
    cfd_start cfd_packet_uncontrolled 0 "$here/examples/cfd_packet.toml" "${P[@]}"
    cfd_start cfd_packet_hinf 0 "$here/examples/cfd_packet.toml" --set 'cfd.control.type="statespace"' "${K[@]}" "${P[@]}"
    cfd_wait
    # The proportional law (33) in the working sign (k = -0.005, blowing where the shear is high) over the
    # 8 pi of the actuators, sharp window, zero net flux (with its net flux this sign is unstable at every
    # gain: README, nonlinear solver), 1536 x 65, t = 0..2000 (Fig. 17), side by side with the shortened runs
    # of 4d (768 x 49, t = 0..600), which run one after the other.
    echo "== 4d. cfd: proportional law (Fig. 17, 1536 x 65, t = 0..2000); shortened runs (768 x 49, t = 0..600)"
    cfd_start cfd_single_proportional 0 "$here/examples/cfd_proportional.toml" "${P[@]}"
    short=(--set cfd.grid.nx=768 --set cfd.grid.ny=49 --set cfd.t_end=600 --set "cfd.output.wall_times=[300.0,600.0]"
           --set "cfd.output.field_times=[600.0]" --set cfd.output.checkpoint_every=0.0)
    (
      set -e
      cfd_pids=(); cfd_names=(); cfd_want=()
      # the shortened single-mode reference, the panel-based proportional variant, and eq. (33) as printed
      # (sign and net flux as in the paper, sharp window [9 pi, 17 pi]) below and above its stability
      # threshold k* ~ 0.0012 (README): k = 0.001 runs to the end, k = 0.005 diverges (exit status 4)
      cfd_start cfd_short768_uncontrolled 0 "$here/examples/cfd_single_mode.toml" "${short[@]}" "${P[@]}"; cfd_wait
      cfd_start cfd_short768_panelgain 0 "$here/examples/cfd_panel_proportional.toml" "${short[@]}"; cfd_wait
      for k in 0.001 0.005; do
        want=$([ $k = 0.001 ] && echo 0 || echo 4)
        cfd_start "cfd_short768_printedlaw_k$k" "$want" "$here/examples/cfd_proportional_printed.toml" "${short[@]}" "${P[@]}" \
          --set cfd.control.k=$k; cfd_wait
      done
      # the upstream disturbing pair at x = 20 (Section III-C: its length/spacing and frequency varied),
      # amplitude 1e-4, no inlet mode, uncontrolled and with the H-infinity controller:
      #   pairA: panels pi/2 long, pi apart (eq. (20)), omega = 0.22 (the most amplified frequency)
      #   pairB: the same pair at omega = 0.18 and pairC at omega = 0.26 (near the neutral frequencies)
      #   pairD: panels pi/4 long, pi/2 apart (shorter waves), omega = 0.22
      #   pairE: panels pi long, 2 pi apart, omega = 0.22
      #   pairL: the pair of pairA driven at amplitude 2e-3, so hard that the shear perturbation exceeds
      #          25 % of the mean (near the outflow the wall shear nearly vanishes: a real nonlinear event,
      #          so cfd.divergence.max_shear is raised to 10)
      pair=(--set "cfd.inflow.amplitude=[0.0]" --set cfd.disturbance_pair.enabled=true)
      for c in "pairA 0.22 1.5707963267948966 3.141592653589793 1e-4" "pairB 0.18 1.5707963267948966 3.141592653589793 1e-4" \
               "pairC 0.26 1.5707963267948966 3.141592653589793 1e-4" "pairD 0.22 0.7853981633974483 1.5707963267948966 1e-4" \
               "pairE 0.22 3.141592653589793 6.283185307179586 1e-4" "pairL 0.22 1.5707963267948966 3.141592653589793 2e-3"; do
        set -- $c
        geo=(--set cfd.disturbance_pair.omega=$2 --set cfd.disturbance_pair.panel_length=$3 --set cfd.disturbance_pair.spacing=$4
             --set cfd.disturbance_pair.x0=$(/usr/bin/python3 -c "print(20 + $3)") --set cfd.disturbance_pair.amplitude=$5
             --set cfd.divergence.max_shear=10.0)
        cfd_start "cfd_$1_uncontrolled" 0 "$here/examples/cfd_single_mode.toml" "${short[@]}" "${pair[@]}" "${geo[@]}" "${P[@]}"; cfd_wait
        cfd_start "cfd_$1_hinf" 0 "$here/examples/cfd_controller.toml" "${short[@]}" "${pair[@]}" "${geo[@]}" "${K[@]}" "${P[@]}" \
          --set "cfd.output.reference=\"$out/cfd_$1_uncontrolled\""; cfd_wait
        cfd_start "cfd_$1_hinfdown" 0 "$here/examples/cfd_controller.toml" "${short[@]}" "${pair[@]}" "${geo[@]}" "${Kd[@]}" "${P[@]}" \
          --set "cfd.output.reference=\"$out/cfd_$1_uncontrolled\""; cfd_wait
      done
    ) &
    shortened=$!
    cfd_wait
    wait $shortened
    # ---- 4e. the reduced controllers and the off-design Reynolds numbers (shortened setting, 768 x 49,
    # t = 0..600): the full-order controller, the 32- and 24-state reductions of the primary method
    # and the smallest order with gamma < 1 (when it is neither) against cfd_short768_uncontrolled;
    # the full-order controller (designed at Re = 1e4) at Re = 8000 and 12000 against the
    # uncontrolled flow at the same Re. Two at a time, one thread each.
    echo "== 4e. cfd: reduced controllers; the controller of Re = 1e4 at Re = 8000 and 12000 (768 x 49, t = 0..600)"
    cfd_start cfd_short768_hinf 0 "$here/examples/cfd_controller.toml" "${short[@]}" "${K[@]}" "${P[@]}" --set "cfd.output.reference=\"$out/cfd_short768_uncontrolled\""
    cfd_start cfd_short768_hinf_reduced24 0 "$here/examples/cfd_controller.toml" "${short[@]}" "${P[@]}" --set "cfd.output.reference=\"$out/cfd_short768_uncontrolled\"" \
      --set "cfd.control.file=\"$out/design/controller_24.mat\""
    cfd_wait
    smallest=$(ls "$out"/design/controller_*_smallest_*.mat 2>/dev/null | head -1 || true)
    n=$(basename "${smallest:-x_0}" .mat); n=${n##*_}
    cfd_start cfd_short768_hinf_reduced32 0 "$here/examples/cfd_controller.toml" "${short[@]}" "${P[@]}" --set "cfd.output.reference=\"$out/cfd_short768_uncontrolled\"" \
      --set "cfd.control.file=\"$out/design/controller_32.mat\""
    if [ -n "$smallest" ] && [ "$n" != 32 ] && [ "$n" != 24 ]; then
      cfd_start "cfd_short768_hinf_reduced$n" 0 "$here/examples/cfd_controller.toml" "${short[@]}" "${P[@]}" --set "cfd.output.reference=\"$out/cfd_short768_uncontrolled\"" \
        --set "cfd.control.file=\"$smallest\""
      cfd_wait
    fi
    # the downstream objective's controller, single inlet mode and wave packet (shortened setting)
    cfd_start cfd_short768_hinfdown 0 "$here/examples/cfd_controller.toml" "${short[@]}" "${Kd[@]}" "${P[@]}" \
      --set "cfd.output.reference=\"$out/cfd_short768_uncontrolled\""
    cfd_start cfd_short768packet_uncontrolled 0 "$here/examples/cfd_packet.toml" "${short[@]}" "${P[@]}"
    cfd_wait
    for c in hinf hinfdown; do
      kf=$([ $c = hinf ] && echo design || echo design_downstream)
      cfd_start "cfd_short768packet_$c" 0 "$here/examples/cfd_packet.toml" "${short[@]}" "${P[@]}" --set 'cfd.control.type="statespace"' \
        --set "cfd.control.file=\"$out/$kf/controller.mat\"" --set "cfd.output.reference=\"$out/cfd_short768packet_uncontrolled\""
    done
    cfd_wait
    cfd_start cfd_re8000_uncontrolled 0 "$here/examples/cfd_single_mode.toml" "${short[@]}" "${P[@]}" --set cfd.re=8000.0
    cfd_wait
    cfd_start cfd_re8000_hinf 0 "$here/examples/cfd_controller.toml" "${short[@]}" "${K[@]}" "${P[@]}" --set cfd.re=8000.0 \
      --set "cfd.output.reference=\"$out/cfd_re8000_uncontrolled\""
    cfd_start cfd_re12000_uncontrolled 0 "$here/examples/cfd_single_mode.toml" "${short[@]}" "${P[@]}" --set cfd.re=12000.0
    cfd_wait
    cfd_start cfd_re12000_hinf 0 "$here/examples/cfd_controller.toml" "${short[@]}" "${K[@]}" "${P[@]}" --set cfd.re=12000.0 \
      --set "cfd.output.reference=\"$out/cfd_re12000_uncontrolled\""
    cfd_wait
    # ---- 4f. cascaded blocks (examples/cfd_cascade.toml): the design's controller in one block and in
    # three blocks 40 pi apart along a 150 pi channel (1792 x 49, the shortened spacing, t = 0..1600), inlet
    # amplitude 1e-6 (linear everywhere) and 1e-4 (about 30 % of the mean shear near the outflow
    # uncontrolled), against the uncontrolled channel with the same probes.
    echo "== 4f. cfd: cascaded control blocks along a 150 pi channel (1792 x 49, t = 0..1600)"
    C=(--set cfd.output.field_times=[] --set cfd.output.checkpoint_every=0.0 "${K[@]}")
    for a in 1e-6 1e-4; do
      A=(--set "cfd.inflow.amplitude=[$a]")
      cfd_start "cfd_cascade_a${a}_uncontrolled" 0 "$here/examples/cfd_cascade.toml" "${C[@]}" "${A[@]}" \
        --set 'cfd.control.type="none"' --set 'cfd.blocks.shifts=[]'
      cfd_wait
      cfd_start "cfd_cascade_a${a}_block1" 0 "$here/examples/cfd_cascade.toml" "${C[@]}" "${A[@]}" --set 'cfd.blocks.shifts=[]' \
        --set "cfd.output.reference=\"$out/cfd_cascade_a${a}_uncontrolled\""
      cfd_start "cfd_cascade_a${a}_blocks3" 0 "$here/examples/cfd_cascade.toml" "${C[@]}" "${A[@]}" \
        --set "cfd.output.reference=\"$out/cfd_cascade_a${a}_uncontrolled\""
      cfd_wait
    done
    # the wave packet of Figs. 14-16 (five modes, alpha_r = 0.8 .. 1.2) at 1e-6 each, through the same blocks
    W=(--set 'cfd.inflow.alpha_r=[0.8, 0.9, 1.0, 1.1, 1.2]' --set 'cfd.inflow.amplitude=[1e-6]'
       --set 'cfd.inflow.phase=[0.0, 0.0, 0.0, 0.0, 0.0]')
    cfd_start cfd_cascade_packet_uncontrolled 0 "$here/examples/cfd_cascade.toml" "${C[@]}" "${W[@]}" \
      --set 'cfd.control.type="none"' --set 'cfd.blocks.shifts=[]'
    cfd_wait
    cfd_start cfd_cascade_packet_block1 0 "$here/examples/cfd_cascade.toml" "${C[@]}" "${W[@]}" --set 'cfd.blocks.shifts=[]' \
      --set "cfd.output.reference=\"$out/cfd_cascade_packet_uncontrolled\""
    cfd_start cfd_cascade_packet_blocks3 0 "$here/examples/cfd_cascade.toml" "${C[@]}" "${W[@]}" \
      --set "cfd.output.reference=\"$out/cfd_cascade_packet_uncontrolled\""
    cfd_wait
  fi
fi
echo "== 5. report: figures and summary"
"$hf" report "$out"
echo "results in $out (summary: $out/summary.md; page: $out/index.html)"
