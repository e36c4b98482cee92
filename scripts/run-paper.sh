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
cmake --build "$build" -j"$(nproc)" --target hinflow
hf="$build/hinflow"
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
  "$hf" design "$cfg" --out "$out/design"
fi
if "$hf" --help | grep -q ' simulate' && [ -f "$here/examples/cfd_short.toml" ]; then
  echo "== 4. cfd: short nonlinear simulation"
  "$hf" simulate "$here/examples/cfd_short.toml" --out "$out/cfd_short"
  if [ -f "$out/design/controller.mat" ]; then
    # Fig. 12 on a shortened, coarser run (768 x 49, t = 0..600; the paper's t = 2000 at
    # 1536 x 65 is examples/cfd_controller.toml as it stands): the single inlet mode without
    # control and with the full-order H-infinity controller of step 3 in the loop, side by side.
    echo "== 4b. cfd: single inlet mode, uncontrolled and with the H-infinity controller (2 runs, ~2 min)"
    short=(--set cfd.grid.nx=768 --set cfd.grid.ny=49 --set cfd.t_end=600 --set "cfd.output.wall_times=[300.0,600.0]"
           --set "cfd.output.field_times=[600.0]" --set cfd.threads=1)
    OMP_NUM_THREADS=1 "$hf" -q simulate "$here/examples/cfd_single_mode.toml" --out "$out/cfd_single_uncontrolled" "${short[@]}" &
    OMP_NUM_THREADS=1 "$hf" -q simulate "$here/examples/cfd_controller.toml" --out "$out/cfd_single_hinf" "${short[@]}" \
      --set "cfd.control.file=\"$out/design/controller.mat\""
    wait
    echo "== 4c. cfd: the five-mode wave packet (Figs. 14–16), uncontrolled and with the H-infinity controller"
    OMP_NUM_THREADS=1 "$hf" -q simulate "$here/examples/cfd_packet.toml" --out "$out/cfd_packet_uncontrolled" "${short[@]}" &
    OMP_NUM_THREADS=1 "$hf" -q simulate "$here/examples/cfd_packet.toml" --out "$out/cfd_packet_hinf" "${short[@]}" \
      --set 'cfd.control.type="statespace"' --set "cfd.control.file=\"$out/design/controller.mat\""
    wait
    # The proportional law (33) on the same single-mode case (Fig. 17; k = -0.005, the stabilising
    # sign, see src/hinflow/cfd/actuation.hpp) and the panel-based proportional variant (a sensor at
    # the centre of each pair's first panel); then the upstream panel pair at x = 20 driven at
    # omega = 0.22 so hard that the uncontrolled shear perturbation exceeds 25 % of the mean
    # (amplitude 2e-3), without and with the H-infinity controller.
    echo "== 4d. cfd: proportional laws (Fig. 17); large-amplitude upstream pair, uncontrolled and H-infinity (4 runs)"
    OMP_NUM_THREADS=1 "$hf" -q simulate "$here/examples/cfd_proportional.toml" --out "$out/cfd_single_proportional" "${short[@]}" &
    OMP_NUM_THREADS=1 "$hf" -q simulate "$here/examples/cfd_panel_proportional.toml" --out "$out/cfd_single_panelgain" "${short[@]}"
    wait
    # Near the outflow the uncontrolled wave then brings the total wall shear close to zero
    # (max |tau'| = 2.05 at t = 507, bounded afterwards): a real nonlinear event, not a numerical
    # blow-up, so the divergence threshold (default: the mean shear 2) is raised for these runs.
    pair=(--set "cfd.inflow.amplitude=[0.0]" --set cfd.disturbance_pair.enabled=true --set cfd.disturbance_pair.amplitude=2e-3
          --set cfd.divergence.max_shear=10.0)
    OMP_NUM_THREADS=1 "$hf" -q simulate "$here/examples/cfd_single_mode.toml" --out "$out/cfd_pair_uncontrolled" "${short[@]}" "${pair[@]}" &
    OMP_NUM_THREADS=1 "$hf" -q simulate "$here/examples/cfd_controller.toml" --out "$out/cfd_pair_hinf" "${short[@]}" "${pair[@]}" \
      --set "cfd.control.file=\"$out/design/controller.mat\""
    wait
  fi
fi
echo "== 5. report: figures and summary"
"$hf" report "$out"
echo "results in $out (summary: $out/summary.md)"
