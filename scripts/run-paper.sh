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
fi
echo "== 5. report: figures and summary"
"$hf" report "$out"
echo "results in $out (summary: $out/summary.md)"
