#!/usr/bin/env bash
# bench_reynolds_tradeoff — one controller for Re in [8000, 12000]: what a certificate over the
# interval costs at the design point.
#
# Four designs of the paper configuration (Re = 1e4), each analysed at Re = 8000, 9000, 11000,
# 12000 (design.robustness.analyse_re):
#   nominal    the default design (the model set covers the data at Re = 1e4 only);
#   distre     + the disturbance models F(s) of Re = 8000 and 12000 as further disturbance inputs;
#   cover9_11  the model set (22) must also cover the data at Re = 9000 and 11000 (Theorem 1 on all);
#   cover8_12  ... at Re = 8000 and 12000.
# Prints per design: gamma, rho*, c, the linear downstream reduction at omega = 0.22 at each Re,
# the Theorem-1 ratio of the data at each Re against the finished model set (<= 1: covered, so
# gamma < 1 certifies robust stability there), the certified interval; writes
# OUT/reynolds_tradeoff.png (reduction at Re = 1e4 against the worst over [8000, 12000]).
# Usage: bench/bench_reynolds_tradeoff.sh HINFLOW OUT   (about 4 designs x 2-3 min on 2 cores;
#        finished designs in OUT are reused)
set -euo pipefail
HF=$1
OUT=$2
SRC=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$OUT"
A='design.robustness.analyse_re=[8000.0,9000.0,11000.0,12000.0]'
d() {
  local name=$1; shift
  [ -f "$OUT/$name/design.json" ] || OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 "$HF" -q design "$SRC/examples/paper.toml" \
    --no-figures --out "$OUT/$name" --set "$A" "$@" > "$OUT/$name.log" 2>&1
}
d nominal & d distre --set 'design.robustness.disturbance_re=[8000.0,12000.0]' & wait
d cover9_11 --set 'design.robustness.cover_re=[9000.0,11000.0]' & d cover8_12 --set 'design.robustness.cover_re=[8000.0,12000.0]' & wait
/usr/bin/python3 "$SRC/src/hinflow/report/plots/plot_reynolds_tradeoff.py" "$OUT" nominal distre cover9_11 cover8_12
